// Training checkpoints: a run stopped part-way and resumed from its
// checkpoint ends at the very weights of a run never stopped, a checkpoint of
// another run is refused saying what differs, a damaged one names its file,
// and a folder that cannot be written leaves the last good checkpoint and
// training going on.
#include <sys/mount.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/model/checkpoint/checkpoint.h"
#include "core/model/trainer.h"
#include "tests/core/trainer_fixtures.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {

namespace fs = std::filesystem;

// A run whose every stateful part matters: a cosine schedule, a warming
// adversary, a discarded non-finite step at step 4 (so a halved rate), six
// epochs of five steps.
TrainerOptions resumable_options() {
  TrainerOptions o = test::tiny_options(6);
  o.lr_schedule = LrSchedule::cosine;
  o.adversarial_lr_start = 0.1f;
  o.adversarial_lr_ratio = 0.5f;
  o.adversarial_ramp_steps = 20;
  o.run_identity = {{"--data", "synthetic"}, {"--seed", "3"}};
  return o;
}

// Sets a NaN into the batch of step 4, once.
std::function<void(long, std::vector<float>&)> nan_at_step_4(std::shared_ptr<bool> done) {
  return [done](long step, std::vector<float>& x) {
    if (step == 4 && !*done) {
      *done = true;
      x[3] = std::numeric_limits<float>::quiet_NaN();
    }
  };
}

bool same_bits(const AlignedVector<float>& a, const AlignedVector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

void check_same_model(const ModelBundle& a, const ModelBundle& b) {
  CHECK(same_bits(a.model.enc, b.model.enc));
  CHECK(same_bits(a.model.dec, b.model.dec));
  CHECK(same_bits(a.model.disc, b.model.disc));
  CHECK(a.training.steps == b.training.steps);
  CHECK(a.training.epochs == b.training.epochs);
  CHECK(a.training.lr == b.training.lr);
  REQUIRE(a.pca);
  REQUIRE(b.pca);
  CHECK(a.pca->var == b.pca->var);
}

}  // namespace

TEST_CASE("a training run resumed from its checkpoint ends bit for bit at the unbroken run's model",
          "[trainer][checkpoint]") {
  const test::TinySetup s = test::tiny_setup(ModelKind::csaae);
  const auto dir = test::scratch_dir("checkpoint_resume");
  const std::string periodic = (dir / "periodic.ckpt").string(),
                    copied = (dir / "copied.ckpt").string(),
                    stopped = (dir / "stopped.ckpt").string();

  // The unbroken run, checkpointing every 7 steps; the checkpoint of step 21
  // is copied aside while it goes on, as a crash after it would leave it.
  TrainerOptions o = resumable_options();
  o.checkpoint_path = periodic;
  o.checkpoint_steps = 7;
  auto nan_done = std::make_shared<bool>(false);
  auto inject = nan_at_step_4(nan_done);
  o.batch_hook = [&](long step, std::vector<float>& x) {
    inject(step, x);
    if (step == 22) fs::copy_file(periodic, copied, fs::copy_options::overwrite_existing);
  };
  Trainer unbroken(s.model, s.train, s.val, o);
  unbroken.start();
  unbroken.join();
  const auto done = unbroken.latest();
  REQUIRE(done->state == TrainerState::finished);
  REQUIRE(done->nan_recoveries == 1);
  CHECK(done->checkpoint_step == 28);
  CHECK_FALSE(fs::exists(periodic));  // a finished run leaves no checkpoint
  const ModelBundle reference = unbroken.result();

  SECTION("from a periodic checkpoint") {
    const TrainerCheckpoint c = load_checkpoint(copied);
    CHECK(c.step == 21);
    CHECK(c.nan_recoveries == 1);
    CHECK(c.history.steps.size() == 21);
    TrainerOptions r = resumable_options();
    r.resume = std::make_shared<TrainerCheckpoint>(c);
    Trainer resumed(s.model, s.train, s.val, r);
    CHECK(resumed.latest()->resumed_from == 21);
    resumed.start();
    resumed.join();
    const auto snap = resumed.latest();
    REQUIRE(snap->state == TrainerState::finished);
    CHECK_THAT(snap->events.back(), Catch::Contains("resumed from step 21"));
    check_same_model(resumed.result(), reference);
    // The whole loss history, the steps before the checkpoint included.
    REQUIRE(snap->history.steps.size() == done->history.steps.size());
    for (std::size_t i = 0; i < snap->history.steps.size(); ++i) {
      CHECK(snap->history.steps[i].L_rec == done->history.steps[i].L_rec);
      CHECK(snap->history.steps[i].L_D == done->history.steps[i].L_D);
    }
    REQUIRE(snap->history.epochs.size() == done->history.epochs.size());
    for (std::size_t i = 0; i < snap->history.epochs.size(); ++i)
      CHECK(snap->history.epochs[i].L_rec == done->history.epochs[i].L_rec);
  }

  SECTION(
      "from the checkpoint of a stop in the middle of an epoch, after a changed learning rate") {
    // Stopped after step 13 (epoch 3's fourth step, as one of the first
    // epochs' steps was discarded); set_lr moved the schedule's peak first.
    TrainerOptions first_o = resumable_options();
    first_o.checkpoint_path = stopped;
    Trainer* self = nullptr;
    auto nan2 = nan_at_step_4(std::make_shared<bool>(false));
    first_o.batch_hook = [&](long step, std::vector<float>& x) {
      nan2(step, x);
      if (step == 9) self->set_lr(2e-3f);
      if (step == 12) self->stop();
    };
    Trainer first(s.model, s.train, s.val, first_o);
    self = &first;
    first.start();
    first.join();
    REQUIRE(first.latest()->state == TrainerState::stopped);
    REQUIRE(first.latest()->checkpoint_step == 13);
    const TrainerCheckpoint c = load_checkpoint(stopped);
    CHECK(c.step == 13);
    CHECK(c.position > 0);  // within an epoch
    CHECK(c.base_lr == 2e-3f);

    // The reference for this one: the same set_lr at the same step, unbroken.
    TrainerOptions ref_o = resumable_options();
    Trainer* ref_self = nullptr;
    auto nan3 = nan_at_step_4(std::make_shared<bool>(false));
    ref_o.batch_hook = [&](long step, std::vector<float>& x) {
      nan3(step, x);
      if (step == 9) ref_self->set_lr(2e-3f);
    };
    Trainer ref(s.model, s.train, s.val, ref_o);
    ref_self = &ref;
    ref.start();
    ref.join();

    TrainerOptions r = resumable_options();
    r.resume = std::make_shared<TrainerCheckpoint>(c);
    Trainer resumed(s.model, s.train, s.val, r);
    resumed.start();
    resumed.join();
    REQUIRE(resumed.latest()->state == TrainerState::finished);
    check_same_model(resumed.result(), ref.result());
    // And not the model of the run without the set_lr: the test can fail.
    CHECK_FALSE(same_bits(resumed.result().model.dec, reference.model.dec));
  }
}

TEST_CASE("a checkpoint of another run is refused, saying which option differs",
          "[trainer][checkpoint]") {
  const test::TinySetup s = test::tiny_setup(ModelKind::csaae);
  const auto dir = test::scratch_dir("checkpoint_mismatch");
  const std::string path = (dir / "run.ckpt").string();
  TrainerOptions o = resumable_options();
  o.checkpoint_path = path;
  Trainer* self = nullptr;
  o.batch_hook = [&](long step, std::vector<float>&) {
    if (step == 3) self->stop();
  };
  Trainer first(s.model, s.train, s.val, o);
  self = &first;
  first.start();
  first.join();
  const auto c = std::make_shared<TrainerCheckpoint>(load_checkpoint(path));
  TrainerOptions r = resumable_options();
  r.checkpoint_path = path;
  r.resume = c;

  SECTION("another seed") {
    r.run_identity[1].second = "4";
    CHECK_THROWS_WITH(
        Trainer(s.model, s.train, s.val, r),
        Catch::Contains(path) && Catch::Contains("--seed is 4 here, 3 in the checkpoint"));
  }
  SECTION("an option the checkpoint's run did not have") {
    r.run_identity.emplace_back("--fps", "24");
    CHECK_THROWS_WITH(Trainer(s.model, s.train, s.val, r),
                      Catch::Contains("--fps is 24 here, (not given)"));
  }
  SECTION("another model") {
    const SaaeModel wider = make_model(model_preset("tiny", ModelKind::csaae, 12, 3, 2), 5);
    SaaeModel other = make_model(
        [] {
          ModelConfig cfg = model_preset("tiny", ModelKind::csaae, 12, 3, 2);
          cfg.H = 40;
          return cfg;
        }(),
        5);
    CHECK_NOTHROW(Trainer(wider, s.train, s.val, r));
    CHECK_THROWS_WITH(Trainer(other, s.train, s.val, r),
                      Catch::Contains("the model's configuration") && Catch::Contains("\"H\":40"));
  }
  SECTION("other data") {
    const WindowSet other = test::synthetic_windows(40, s.model.config.T, 12, 3, 2, 2);
    CHECK_THROWS_WITH(Trainer(s.model, other, s.val, r),
                      Catch::Contains("the training data differ"));
  }
}

TEST_CASE("a damaged or foreign checkpoint is refused with its file named",
          "[trainer][checkpoint]") {
  const test::TinySetup s = test::tiny_setup(ModelKind::saae);
  const auto dir = test::scratch_dir("checkpoint_damaged");
  const std::string path = (dir / "run.ckpt").string();
  TrainerOptions o = resumable_options();
  o.checkpoint_path = path;
  Trainer* self = nullptr;
  o.batch_hook = [&](long step, std::vector<float>&) {
    if (step == 6) self->stop();
  };
  Trainer first(s.model, s.train, s.val, o);
  self = &first;
  first.start();
  first.join();
  const std::string good = read_file(path);
  REQUIRE_NOTHROW(parse_checkpoint(good, path));

  std::string flipped = good;
  flipped[flipped.size() - 9] ^= 0x10;  // a bit of Adam's moments or the weights
  CHECK_THROWS_WITH(parse_checkpoint(flipped, path), Catch::Contains(path));
  CHECK_THROWS_WITH(parse_checkpoint(good.substr(0, good.size() / 2), path), Catch::Contains(path));
  CHECK_THROWS_WITH(load_checkpoint((dir / "absent.ckpt").string()),
                    Catch::Contains("absent.ckpt"));
  // A model file is not a checkpoint.
  ModelBundle b = o.file_template;
  b.model = s.model;
  const std::string model_path = (dir / "model.safetensors").string();
  save_model_file(model_path, b);
  CHECK_THROWS_WITH(
      load_checkpoint(model_path),
      Catch::Contains(model_path) && Catch::Contains("not a usable training checkpoint"));
}

TEST_CASE(
    "a checkpoint that cannot be written is reported, training goes on and the last one stays",
    "[trainer][checkpoint][faults]") {
  const test::TinySetup s = test::tiny_setup(ModelKind::saae);
  const auto scratch = test::scratch_dir("checkpoint_read_only");
  // As in the failed-save test: root ignores permissions, so as root the
  // folder is a small tmpfs remounted read-only (EROFS); otherwise its write
  // permission is taken away (EACCES).
  const auto dir = scratch / "runs";
  ::umount2(dir.c_str(), MNT_DETACH);
  fs::create_directories(dir);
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
  const std::string path = (dir / "run.ckpt").string();
  TrainerOptions o = resumable_options();
  o.checkpoint_path = path;
  {
    Trainer* self = nullptr;
    o.batch_hook = [&](long step, std::vector<float>&) {
      if (step == 5) self->stop();
    };
    Trainer first(s.model, s.train, s.val, o);
    self = &first;
    first.start();
    first.join();
    REQUIRE(first.latest()->checkpoint_step == 6);
  }
  const std::string previous = read_file(path);

  if (root)
    REQUIRE(::mount("tmpfs", dir.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=4m") == 0);
  else
    fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  o.batch_hook = nullptr;
  o.checkpoint_steps = 10;
  Trainer second(s.model, s.train, s.val, o);
  second.start();
  second.join();
  const auto snap = second.latest();
  if (!root) fs::permissions(dir, fs::perms::owner_all);
  CHECK(snap->state == TrainerState::finished);
  CHECK(snap->step == 30);                // training went on to its end
  CHECK(snap->checkpoint_failures == 2);  // steps 10 and 20
  CHECK(snap->checkpoint_step == -1);
  bool named = false;
  for (const std::string& e : snap->events)
    named = named || (e.find("checkpoint failed, training goes on") != std::string::npos &&
                      e.find(path) != std::string::npos);
  CHECK(named);
  CHECK(read_file(path) == previous);  // the last good checkpoint is intact
  CHECK(load_checkpoint(path).step == 6);
}
