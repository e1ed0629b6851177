#include <catch2/catch.hpp>
#include <random>
#include <cstring>
#include <cerrno>
#include <sys/mount.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <thread>
#include <unistd.h>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/model/model_file.h"
#include "core/model/trainer.h"
#include "tests/test_paths.h"
#include "tests/core/trainer_fixtures.h"

using namespace saae;
using namespace std::chrono_literals;

namespace {

using test::synthetic_windows;
using test::tiny_options;
using test::tiny_setup;
using Setup = test::TinySetup;

template <class F>
bool wait_until(F done, std::chrono::milliseconds limit = 20s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

bool all_finite(const SaaeModel& m) {
  for (const auto* v : {&m.enc, &m.dec, &m.disc})
    for (float f : *v)
      if (!std::isfinite(f)) return false;
  return true;
}

}  // namespace

TEST_CASE("trainer start, pause, resume and stop leave a consistent trainer", "[trainer]") {
  Setup s = tiny_setup(ModelKind::saae);
  Trainer t(s.model, s.train, s.val, tiny_options(100000));
  CHECK(t.state() == TrainerState::idle);
  t.start();
  REQUIRE(wait_until([&] { return t.step() >= 5; }));
  t.pause();
  REQUIRE(wait_until([&] { return t.state() == TrainerState::paused; }));
  const long paused_at = t.step();
  std::this_thread::sleep_for(50ms);
  CHECK(t.step() == paused_at);  // no step while paused
  auto snap = t.latest();
  CHECK(snap->state == TrainerState::paused);
  CHECK(snap->step == paused_at);
  CHECK(static_cast<long>(snap->history.steps.size()) == paused_at);

  t.set_lr(5e-4f);
  t.resume();
  REQUIRE(wait_until([&] { return t.step() >= paused_at + 5; }));
  t.stop();
  t.join();
  CHECK(t.state() == TrainerState::stopped);
  snap = t.latest();
  CHECK(snap->state == TrainerState::stopped);
  CHECK(snap->step == t.step());
  CHECK(static_cast<long>(snap->history.steps.size()) == snap->step);
  for (std::size_t i = 0; i < snap->history.steps.size(); ++i)
    CHECK(snap->history.steps[i].step == static_cast<long>(i) + 1);
  CHECK(snap->lr == 5e-4f);
  CHECK(snap->model.enc.size() == encoder_size(s.model.config));
  // The weights moved from their initial values, and the result holds them.
  CHECK(snap->model.enc != s.model.enc);
  const ModelBundle b = t.result();
  CHECK(b.model.enc == snap->model.enc);
  CHECK(b.training.steps == snap->step);
  REQUIRE(b.pca);
  CHECK(b.pca->axes.rows() == s.model.config.Z);
}

TEST_CASE("trainer snapshots are readable concurrently while it trains", "[trainer]") {
  Setup s = tiny_setup(ModelKind::csaae);
  Trainer t(s.model, s.train, s.val, tiny_options(30));
  std::atomic<bool> done{false};
  std::atomic<int> reads{0}, bad{0};
  // Two readers hammer latest() as a UI would, each checking that what it
  // sees is internally consistent and never goes backwards.
  auto reader = [&] {
    long last = -1;
    while (!done) {
      auto snap = t.latest();
      if (static_cast<long>(snap->history.steps.size()) != snap->step) ++bad;
      if (snap->step < last) ++bad;
      if (snap->model.dec.size() != decoder_size(s.model.config)) ++bad;
      if (!snap->history.epochs.empty() && snap->history.epochs.back().step > snap->step) ++bad;
      last = snap->step;
      ++reads;
    }
  };
  std::thread r1(reader), r2(reader);
  t.start();
  t.join();
  done = true;
  r1.join();
  r2.join();
  CHECK(bad == 0);
  CHECK(reads > 10);
  auto snap = t.latest();
  CHECK(snap->state == TrainerState::finished);
  CHECK(snap->epoch == 30);
  CHECK(snap->step == 30 * (40 / s.model.config.B));
  CHECK(snap->history.epochs.size() == 30);
  CHECK(snap->history.epochs.back().val_L_rec > 0);
  // Training on a learnable signal lowers the reconstruction loss.
  CHECK(snap->history.epochs.back().L_rec < snap->history.epochs.front().L_rec);
}

TEST_CASE("trainer runs are deterministic given a seed and one thread", "[trainer]") {
  auto run = [](std::uint64_t seed) {
    Setup s = tiny_setup(ModelKind::saae);
    TrainerOptions o = tiny_options(3);
    o.seed = seed;
    Trainer t(s.model, s.train, s.val, o);
    t.start();
    t.join();
    return t.latest()->history;
  };
  const LossHistory a = run(9), b = run(9), c = run(10);
  REQUIRE(a.steps.size() == b.steps.size());
  REQUIRE(a.steps.size() == c.steps.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    CHECK(a.steps[i].L_rec == b.steps[i].L_rec);
    CHECK(a.steps[i].L_D == b.steps[i].L_D);
    CHECK(a.steps[i].L_G == b.steps[i].L_G);
    differs = differs || a.steps[i].L_rec != c.steps[i].L_rec || a.steps[i].L_D != c.steps[i].L_D;
  }
  CHECK(a.epochs.back().val_L_rec == b.epochs.back().val_L_rec);
  CHECK(differs);  // another seed shuffles and samples differently
}

TEST_CASE("trainer discards a NaN step, restores the weights and halves the lr", "[trainer]") {
  Setup s = tiny_setup(ModelKind::saae);
  TrainerOptions o = tiny_options(4);
  bool injected = false;
  o.batch_hook = [&](long step, std::vector<float>& x) {
    if (step == 7 && !injected) {
      injected = true;
      x[5] = std::numeric_limits<float>::quiet_NaN();
    }
  };
  // The clean run with the same seed gives the reference for the steps
  // before the injection.
  TrainerOptions clean_o = tiny_options(4);
  Trainer clean(s.model, s.train, s.val, clean_o);
  clean.start();
  clean.join();
  Trainer t(s.model, s.train, s.val, o);
  t.start();
  t.join();
  auto snap = t.latest();
  CHECK(injected);
  CHECK(snap->state == TrainerState::finished);
  CHECK(snap->nan_recoveries == 1);
  CHECK(snap->lr == Approx(0.5e-3f));
  CHECK_THAT(snap->events.front(), Catch::Contains("non-finite loss at step 8"));
  CHECK_THAT(snap->events.front(), Catch::Contains("halved"));
  // One step of the 4 epochs was discarded.
  const long per_epoch = 40 / s.model.config.B;
  CHECK(snap->step == 4 * per_epoch - 1);
  CHECK(all_finite(snap->model));
  const auto& h = snap->history.steps;
  const auto& ref = clean.latest()->history.steps;
  for (int i = 0; i < 7; ++i) CHECK(h[i].L_rec == ref[i].L_rec);
  for (const auto& rec : h.to_vector()) CHECK(std::isfinite(rec.L_rec));
  CHECK(all_finite(t.result().model));
}

TEST_CASE("trainer reports a failed save, keeps training and leaves the old file intact",
          "[trainer]") {
  Setup s = tiny_setup(ModelKind::seq2seq);
  const auto scratch = test::scratch_dir("trainer_save_failure");
  // A read-only place. Root ignores permissions, so as root the folder is a
  // small tmpfs remounted read-only after the first save (EROFS); otherwise
  // the folder's write permission is taken away (EACCES).
  const auto dir = scratch / "models";
  ::umount2(dir.c_str(), MNT_DETACH);  // a crashed earlier run may have left it mounted
  std::filesystem::create_directories(dir);
  const bool root = ::geteuid() == 0;
  if (root && ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=4m") != 0)
    SAAE_SKIP("cannot mount a tmpfs here: " << std::strerror(errno));
  struct Unmount {
    std::string dir;
    bool on;
    ~Unmount() {
      if (on) ::umount2(dir.c_str(), MNT_DETACH);
    }
  } unmount{dir.string(), root};
  const std::string path = (dir / "model.safetensors").string();
  TrainerOptions o = tiny_options(2);
  o.save_path = path;
  {
    Trainer first(s.model, s.train, s.val, o);
    first.start();
    first.join();
    REQUIRE(first.latest()->save_failures == 0);
    REQUIRE(first.latest()->saved);
  }
  const std::string previous = read_file(path);
  REQUIRE(load_model_file(path).gaussian);  // Seq2Seq files carry their Gaussian

  if (root) {
    REQUIRE(::mount("tmpfs", dir.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=4m") == 0);
  } else {
    std::filesystem::permissions(dir, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  }
  o.epochs = 3;
  o.save_every = 1;
  Trainer second(s.model, s.train, s.val, o);
  second.start();
  second.join();
  auto snap = second.latest();
  if (!root) std::filesystem::permissions(dir, std::filesystem::perms::owner_all);
  CHECK(snap->state == TrainerState::finished);
  CHECK(snap->epoch == 3);              // training went on after the failures
  CHECK(snap->save_failures == 3);      // epochs 1 and 2, and the final save
  CHECK(!snap->saved);
  CHECK_THAT(snap->message, Catch::Contains("save failed"));
  CHECK_THAT(snap->message, Catch::Contains(path));
  CHECK(read_file(path) == previous);   // the previous model is intact
}

TEST_CASE("trainer stopped at random moments, saves included, leaves a loadable model and no temporary file",
          "[trainer][faults]") {
  Setup s = tiny_setup(ModelKind::csaae);
  const auto dir = test::scratch_dir("trainer_stop_during_save");
  const std::string path = (dir / "model.safetensors").string();
  TrainerOptions o = tiny_options(100000);
  o.save_path = path;
  o.save_every = 1;  // an epoch is a few steps: a good share of the time is spent saving
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> delay_us(0, 40000);
  for (int run = 0; run < 12; ++run) {
    Trainer t(s.model, s.train, s.val, o);
    t.start();
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    t.stop();
    t.join();
    const auto snap = t.latest();
    INFO("run " << run << ": " << snap->message);
    CHECK(snap->state == TrainerState::stopped);
    CHECK(snap->saved);
    CHECK_THAT(snap->message, Catch::Contains("stopped at step") && Catch::Contains("saved " + path));
    const ModelBundle b = load_model_file(path);
    CHECK(b.training.steps == snap->step);  // the file holds the model the trainer stopped with
    for (const auto& e : std::filesystem::directory_iterator(dir))
      CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
  }
}

TEST_CASE("trainer fits the Seq2Seq Gaussian, ordered PCA axes of the codes and the detail noise",
          "[trainer]") {
  Setup s = tiny_setup(ModelKind::seq2seq);
  Trainer t(s.model, s.train, s.val, tiny_options(2));
  t.start();
  t.join();
  const ModelBundle b = t.result();
  REQUIRE(b.gaussian);
  REQUIRE(b.pca);
  // The detail the decoder leaves out, fitted for the file's labels.
  REQUIRE(b.detail);
  CHECK(detail_noise_valid(*b.detail));
  CHECK(b.detail->A == 3);
  CHECK(b.detail->E == 2);
  CHECK(b.detail->D == b.model.config.D);
  const std::vector<float> codes = encode_windows(b.model, s.train);
  const int Z = b.model.config.Z, N = s.train.count();
  Eigen::VectorXf mean = Eigen::VectorXf::Zero(Z);
  for (int i = 0; i < N; ++i) mean += Eigen::Map<const Eigen::VectorXf>(codes.data() + i * Z, Z);
  mean /= static_cast<float>(N);
  CHECK((b.gaussian->mean - mean).norm() < 1e-4f);
  CHECK((b.pca->mean - mean).norm() < 1e-4f);
  const Eigen::MatrixXf gram = b.pca->axes * b.pca->axes.transpose();
  CHECK((gram - Eigen::MatrixXf::Identity(Z, Z)).norm() < 1e-4f);
  for (int k = 1; k < Z; ++k) CHECK(b.pca->var(k - 1) >= b.pca->var(k));
  // The variance along the first axis is the variance of the projections.
  double v = 0;
  for (int i = 0; i < N; ++i) {
    const float p = b.pca->axes.row(0).dot(Eigen::Map<const Eigen::VectorXf>(codes.data() + i * Z, Z) - mean);
    v += p * p;
  }
  CHECK(v / (N - 1) == Approx(b.pca->var(0)).epsilon(1e-3));
}

TEST_CASE("trainer refuses data that does not fit the model", "[trainer]") {
  Setup s = tiny_setup(ModelKind::csaae);
  WindowSet wrong = synthetic_windows(10, s.model.config.T, 11, 3, 2, 0);
  CHECK_THROWS_WITH(Trainer(s.model, wrong, s.val, tiny_options(1)), Catch::Contains("the model wants"));
  WindowSet bad_label = s.train;
  bad_label.emotion[4] = 7;
  CHECK_THROWS_WITH(Trainer(s.model, bad_label, s.val, tiny_options(1)),
                    Catch::Contains("outside the model's classes"));
  CHECK_THROWS_WITH(Trainer(s.model, WindowSet{}, s.val, tiny_options(1)),
                    Catch::Contains("no training windows"));
}

TEST_CASE("loss history CSV has one row per step and per epoch", "[trainer]") {
  LossHistory h;
  for (const StepRecord& r : std::vector<StepRecord>{{1, 1, 0.5f, 1.0f, 0.7f, 0.5f},
                                                    {2, 1, 0.25f, 1.1f, 0.6f, 0.75f},
                                                    {3, 2, 0.125f, 1.2f, 0.5f, 1.0f}})
    h.steps.push_back(r);
  h.epochs = {{1, 2, 0.375f, 1.05f, 0.65f, 0.625f, 0.4f}, {2, 3, 0.125f, 1.2f, 0.5f, 1.0f, 0.3f}};
  CHECK(loss_history_csv(h) ==
        "kind,epoch,step,L_rec,L_D,L_G,disc_acc,val_L_rec\n"
        "step,1,1,0.5,1,0.699999988,0.5,\n"
        "step,1,2,0.25,1.10000002,0.600000024,0.75,\n"
        "epoch,1,2,0.375,1.04999995,0.649999976,0.625,0.400000006\n"
        "step,2,3,0.125,1.20000005,0.5,1,\n"
        "epoch,2,3,0.125,1.20000005,0.5,1,0.300000012\n");
}
