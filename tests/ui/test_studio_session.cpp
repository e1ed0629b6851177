// The studio's session on disk: a model trained and not saved, the
// sequence and the Export settings come back at the next launch, which says
// what it recovered; a session with nothing unsaved goes at a clean end; a
// damaged one is reported and ignored; and a studio killed (SIGKILL) at
// random moments while it trains, edits and exports always relaunches on
// its last saved edit and its last checkpoint.
#include <imgui.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>

#include "core/base/atomic_file.h"
#include "core/formats/bvh.h"
#include "core/model/checkpoint/checkpoint.h"
#include "tests/ui/studio_fixtures.h"

using namespace saae;

namespace {

namespace fs = std::filesystem;

app::StudioOptions session_options(const std::string& dir) {
  app::StudioOptions o;
  o.headless = true;
  o.data = "demo";
  o.config_dir = dir;
  o.save_settings = true;
  o.checkpoint_seconds = 1;
  return o;
}

ui::TrainSettings small_training() {
  ui::TrainSettings s;
  s.kind = ui::ModelKind::ConditionalSaae;
  s.epochs = 400;  // far more than any test waits for
  s.min_steps = 0;
  s.batch = 8;
  s.window = 16;
  s.hidden = 16;
  s.latent = 4;
  return s;
}

template <class F>
bool run_until(app::App& app, F done, int seconds = 60) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    app.frame(1.0 / 60);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

TEST_CASE(
    "a model trained and not saved comes back at the next launch, with its sequence and settings",
    "[ui][app][session]") {
  const std::string dir = test::scratch_dir("session-recover").string();
  long steps = 0;
  std::vector<ui::SegmentView> sequence;
  {
    app::App app(session_options(dir));
    CHECK(app.recovered.empty());
    app.apply(ui::cmd::StartTraining{small_training()});
    app.wait_for_training_start();
    REQUIRE(app.trainer);
    REQUIRE(run_until(app, [&] { return app.view.training.step >= 30 && app.bundle; }));
    app.apply(ui::cmd::StopTraining{});
    REQUIRE(run_until(app, [&] { return !app.trainer; }));
    REQUIRE(app.bundle);
    REQUIRE(app.bundle_file.empty());
    steps = app.model_steps();
    REQUIRE(steps >= 30);
    app.apply(ui::cmd::AddSegment{1.5f});
    app.apply(ui::cmd::AddSegment{2.5f});
    app.ui.export_path = dir + "/walk-take.bvh";
    app.ui.export_fps = 24;
    sequence = app.view.sequence.segments;
    REQUIRE(sequence.size() == 2);
  }  // closed with the model unsaved: the session stays
  REQUIRE(fs::exists(app::session_dir(dir) + "/session.json"));
  app::App again(session_options(dir));
  INFO(again.recovered);
  CHECK_THAT(again.recovered,
             Catch::StartsWith("Recovered the session of ") &&
                 Catch::Contains("a csaae trained " + std::to_string(steps) + " steps") &&
                 Catch::Contains("not saved to a file") && Catch::Contains("2 segments"));
  REQUIRE(again.bundle);
  CHECK(again.bundle_file.empty());  // still unsaved: Save is what keeps it in a file
  CHECK(again.model_steps() == steps);
  CHECK(again.view.sequence.segments == sequence);
  CHECK(again.ui.export_path == dir + "/walk-take.bvh");
  CHECK(again.ui.export_fps == 24);
  CHECK_FALSE(again.view.training.train_curves.empty());

  // Saved to a file, nothing is left unsaved: a clean end removes the session.
  again.apply(ui::cmd::SaveModel{dir + "/kept.safetensors"});
  REQUIRE(again.bundle_file == dir + "/kept.safetensors");
}

TEST_CASE("a clean end with nothing unsaved leaves no session, and a damaged one is ignored",
          "[ui][app][session]") {
  const std::string dir = test::scratch_dir("session-clean").string();
  { app::App app(session_options(dir)); }
  CHECK_FALSE(fs::exists(app::session_dir(dir) + "/session.json"));
  fs::create_directories(app::session_dir(dir));
  write_file_atomic(app::session_dir(dir) + "/session.json",
                    "{\"format\": \"saae-studio-session\", ");
  std::string warning;
  CHECK_FALSE(app::read_session(dir, warning));
  CHECK_THAT(warning, Catch::Contains("session.json") && Catch::Contains("could not be recovered"));
  app::App app(session_options(dir));  // starts, on the demo corpus
  CHECK(app.recovered.empty());
  CHECK(app.view.data.loaded);
}

TEST_CASE("a run under way at the end is kept, and Resume continues it from its checkpoint",
          "[ui][app][session]") {
  const std::string dir = test::scratch_dir("session-resume").string();
  long stopped_at = 0;
  {
    app::App app(session_options(dir));
    app.apply(ui::cmd::StartTraining{small_training()});
    app.wait_for_training_start();
    REQUIRE(run_until(app, [&] { return app.view.training.step >= 25; }));
  }  // ends while training: the run stops with a checkpoint
  const TrainerCheckpoint c = load_checkpoint(app::session_checkpoint_path(dir));
  stopped_at = c.step;
  CHECK(stopped_at >= 25);
  app::App app(session_options(dir));
  CHECK_THAT(app.recovered, Catch::Contains("its training can go on"));
  CHECK(app.view.training.state == ui::TrainState::Paused);
  app.apply(ui::cmd::ResumeTraining{});
  app.wait_for_training_start();
  INFO(app.view.training.error);
  REQUIRE(app.trainer);
  CHECK(app.trainer->latest()->resumed_from == stopped_at);
  REQUIRE(run_until(app, [&] { return app.view.training.step >= stopped_at + 10; }));
  app.apply(ui::cmd::StopTraining{});
  REQUIRE(run_until(app, [&] { return !app.trainer; }));
  // The loss history goes on from the checkpoint's, not from step 1 again.
  REQUIRE_FALSE(app.view.training.train_curves.empty());
  CHECK(app.view.training.train_curves[0].x.front() == 1.0f);
  CHECK(app.view.training.train_curves[0].x.size() >= static_cast<std::size_t>(stopped_at + 10));
}

TEST_CASE("the statistics say what was recovered and the steps of the model in view",
          "[ui][app][session]") {
  const std::string dir = test::scratch_dir("session-stats").string();
  {
    app::App app(session_options(dir));
    app.apply(ui::cmd::StartTraining{small_training()});
    app.wait_for_training_start();
    REQUIRE(run_until(app, [&] { return app.view.training.step >= 10 && app.bundle; }));
    app.apply(ui::cmd::StopTraining{});
    REQUIRE(run_until(app, [&] { return !app.trainer; }));
  }
  app::StudioOptions o = session_options(dir);
  o.frames = 2;
  o.stats = dir + "/stats.json";
  long steps = 0;
  {
    app::App app(o);
    steps = app.model_steps();
    REQUIRE(app.run() == 0);
  }
  const nlohmann::json j = nlohmann::json::parse(read_file(o.stats));
  CHECK(j.at("model_steps").get<long>() == steps);
  CHECK(steps >= 10);
  CHECK_THAT(j.at("recovered").get<std::string>(), Catch::StartsWith("Recovered the session of"));

  // With nothing to recover, null.
  const std::string fresh = test::scratch_dir("session-stats-fresh").string();
  app::StudioOptions f = session_options(fresh);
  f.frames = 1;
  f.stats = fresh + "/stats.json";
  {
    app::App app(f);
    REQUIRE(app.run() == 0);
  }
  const nlohmann::json k = nlohmann::json::parse(read_file(f.stats));
  CHECK(k.at("recovered").is_null());
  CHECK(k.at("model_steps").get<long>() == 0);
}

TEST_CASE(
    "quitting with a model in no file asks first: Cancel stays, Save keeps it, Discard drops the "
    "session",
    "[ui][app][session][quit]") {
  const std::string dir = test::scratch_dir("session-quit").string();
  auto trained = [&](app::App& app) {
    app.apply(ui::cmd::StartTraining{small_training()});
    app.wait_for_training_start();
    REQUIRE(run_until(app, [&] { return app.view.training.step >= 10 && app.bundle; }));
  };
  SECTION("nothing unsaved: at once") {
    app::App app(session_options(dir));
    app.apply(ui::cmd::Quit{});
    CHECK(app.quit_now);
    CHECK_FALSE(app.view.quit.asking);
  }
  SECTION("Cancel, then Save and quit") {
    {
      app::App app(session_options(dir));
      trained(app);
      app.apply(ui::cmd::Quit{});
      CHECK_FALSE(app.quit_now);
      CHECK(app.view.quit.asking);
      CHECK(app.view.quit.unsaved_model);
      CHECK(app.view.quit.training);
      app.apply(ui::cmd::AnswerQuit{ui::QuitChoice::Cancel, ""});
      CHECK_FALSE(app.quit_now);
      CHECK_FALSE(app.view.quit.asking);
      CHECK(app.trainer);  // training went on
      app.apply(ui::cmd::Quit{});
      // A Save that fails keeps the question open, saying why.
      app.apply(ui::cmd::AnswerQuit{ui::QuitChoice::Save, dir + "/no/such/folder/m.safetensors"});
      CHECK_FALSE(app.quit_now);
      CHECK(app.view.quit.asking);
      CHECK_THAT(app.view.quit.error, Catch::Contains("m.safetensors"));
      app.apply(ui::cmd::AnswerQuit{ui::QuitChoice::Save, dir + "/m.safetensors"});
      CHECK(app.quit_now);
      CHECK(fs::exists(dir + "/m.safetensors"));
    }
    CHECK_FALSE(fs::exists(app::session_dir(dir) + "/session.json"));
  }
  SECTION("Discard and quit") {
    {
      app::App app(session_options(dir));
      trained(app);
      app.apply(ui::cmd::Quit{});
      app.apply(ui::cmd::AnswerQuit{ui::QuitChoice::Discard, ""});
      CHECK(app.quit_now);
    }
    CHECK_FALSE(fs::exists(app::session_dir(dir)));
    app::App again(session_options(dir));
    CHECK(again.recovered.empty());
    CHECK_FALSE(again.bundle);
  }
  SECTION("Keep the run to resume") {
    {
      app::App app(session_options(dir));
      trained(app);
      app.apply(ui::cmd::Quit{});
      app.apply(ui::cmd::AnswerQuit{ui::QuitChoice::KeepRun, ""});
      CHECK(app.quit_now);
    }
    app::App again(session_options(dir));
    CHECK_THAT(again.recovered, Catch::Contains("its training can go on"));
    CHECK(again.bundle);
  }
}

TEST_CASE(
    "Ctrl+Q closes at once with nothing to lose and opens the question with a model in no file",
    "[ui][app][session][quit]") {
  const std::string dir = test::scratch_dir("session-ctrl-q").string();
  app::App app(session_options(dir));
  ImGui::SetCurrentContext(app.imgui->context);
  ImGuiIO& io = ImGui::GetIO();
  auto ctrl_q = [&] {
    io.KeyCtrl = true;
    io.KeysDown['Q'] = true;
    test::frames(app, 1);
    io.KeysDown['Q'] = false;
    io.KeyCtrl = false;
    test::frames(app, 1);
  };
  ctrl_q();
  CHECK(app.quit_now);
  app.quit_now = false;
  app.apply(ui::cmd::StartTraining{small_training()});
  app.wait_for_training_start();
  REQUIRE(run_until(app, [&] { return app.view.training.step >= 5 && app.bundle; }));
  ctrl_q();
  CHECK_FALSE(app.quit_now);
  CHECK(app.view.quit.asking);
  ImGui::SetCurrentContext(app.imgui->context);
  CHECK(ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId | ImGuiPopupFlags_AnyPopupLevel));
}

TEST_CASE(
    "an autosave that cannot be written is shown, the studio goes on and the last session stays",
    "[ui][app][session][faults]") {
  const std::string dir = test::scratch_dir("session-read-only").string();
  const std::string sdir = app::session_dir(dir);
  fs::create_directories(sdir);
  // As in the trainer's fault tests: root ignores permissions, so as root
  // the folder is a small tmpfs remounted read-only (EROFS); otherwise its
  // write permission is taken away (EACCES).
  const bool root = ::geteuid() == 0;
  if (root && ::mount("tmpfs", sdir.c_str(), "tmpfs", 0, "size=16m") != 0)
    SAAE_SKIP("cannot mount a tmpfs here: " << std::strerror(errno));
  struct Restore {
    std::string dir;
    bool root;
    ~Restore() {
      if (root)
        ::umount2(dir.c_str(), MNT_DETACH);
      else
        fs::permissions(dir, fs::perms::owner_all);
    }
  } restore{sdir, root};
  app::App app(session_options(dir));
  app.ui.export_path = dir + "/first.bvh";
  app.frame(1.0);
  app.session->flush();
  REQUIRE(app.session->error().empty());
  const std::string before = read_file(sdir + "/session.json");
  REQUIRE_THAT(before, Catch::Contains("first.bvh"));

  if (root)
    REQUIRE(::mount("tmpfs", sdir.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=16m") == 0);
  else
    fs::permissions(sdir, fs::perms::owner_read | fs::perms::owner_exec);
  app.ui.export_path = dir + "/second.bvh";
  app.frame(1.0);
  app.session->flush();
  CHECK_THAT(app.session->error(), Catch::Contains("autosave failed, the studio goes on") &&
                                       Catch::Contains("session.json"));
  // Shown on the next look, and the studio goes on.
  app.frame(1.0);
  CHECK_THAT(app.view.training.error, Catch::Contains("autosave failed"));
  CHECK(read_file(sdir + "/session.json") == before);
  test::frames(app, 2);
  CHECK(app.view.play.has_motion);
}

namespace {

// One life of the studio in a child process, until the parent kills it: it
// recovers what the last one left (and says so on `out`), resumes or starts
// training, edits the Export settings and the sequence and exports, and
// reports every edit once it is on disk ("saved K") and every checkpoint
// the trainer wrote ("checkpoint S").
[[noreturn]] void studio_life(const std::string& dir, int fd, std::uint64_t seed) {
  auto say = [fd](const std::string& line) {
    const std::string l = line + "\n";
    if (::write(fd, l.data(), l.size()) < 0) ::_exit(3);
  };
  try {
    app::App app(session_options(dir));
    int edit = 0;
    const std::string path = app.ui.export_path;
    const auto k = path.rfind("edit-");
    if (k != std::string::npos) edit = std::atoi(path.c_str() + k + 5);
    say("recovered " + std::to_string(edit) + " " + std::to_string(app.model_steps()) + " " +
        std::to_string(app.resume_checkpoint.empty() ? 0 : 1) + " " + app.recovered);
    if (!app.resume_checkpoint.empty())
      app.apply(ui::cmd::ResumeTraining{});
    else
      app.apply(ui::cmd::StartTraining{small_training()});
    app.wait_for_training_start();
    if (!app.trainer) {
      say("error " + app.view.training.error);
      ::_exit(2);
    }
    std::mt19937_64 rng(seed);
    long reported = -1;
    for (;;) {
      ++edit;
      app.ui.export_path = dir + "/edit-" + std::to_string(edit) + ".bvh";
      if (app.bundle && rng() % 3 == 0) {
        if (app.view.sequence.segments.size() < 6)
          app.apply(ui::cmd::AddSegment{1.0f});
        else
          app.apply(ui::cmd::RemoveSegment{0});
      }
      if (app.bundle && rng() % 4 == 0) app.apply(ui::cmd::ExportBvh{dir + "/export.bvh", 30, 30});
      // A frame of a second's time: the autosave looks, and posts the edit.
      app.frame(1.0);
      app.session->flush();
      if (app.session->error().empty()) say("saved " + std::to_string(edit));
      for (int i = 0; i < 10; ++i) {
        app.frame(1.0 / 60);
        if (const auto snap = app.trainer ? app.trainer->latest() : nullptr;
            snap && snap->checkpoint_step > reported) {
          reported = snap->checkpoint_step;
          say("checkpoint " + std::to_string(reported));
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
  } catch (const std::exception& e) {
    say(std::string("error ") + e.what());
  }
  ::_exit(1);
}

}  // namespace

TEST_CASE(
    "a studio killed at random moments while it trains, edits and exports recovers every time",
    "[ui][app][session][crash]") {
  const std::string dir = test::scratch_dir("session-crash").string();
  const char* env = std::getenv("SAAE_CRASH_RUNS");
  const int runs = env ? std::max(1, std::atoi(env)) : 20;
  std::mt19937_64 rng(41);
  int last_saved = 0;   // the last edit a life reported on disk
  long last_ckpt = -1;  // the step of the last checkpoint a life reported
  long trained = 0;
  long second_life_steps = -1;  // the model's steps the second life found
  for (int run = 0; run < runs; ++run) {
    int pipefd[2];
    REQUIRE(::pipe(pipefd) == 0);
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      ::close(pipefd[0]);
      studio_life(dir, pipefd[1], rng());
    }
    ::close(pipefd[1]);
    FILE* in = ::fdopen(pipefd[0], "r");
    REQUIRE(in);
    // Killed 0.3 to 2.5 s after it said what it recovered: while it
    // trains, autosaves, checkpoints or exports, whichever it is doing.
    char buf[4096];
    std::string first;
    if (std::fgets(buf, sizeof buf, in)) first = buf;
    INFO("run " << run << ": " << first);
    std::uniform_int_distribution<int> ms(300, 2500);
    const int wait = ms(rng);
    std::thread killer([pid, wait] {
      std::this_thread::sleep_for(std::chrono::milliseconds(wait));
      ::kill(pid, SIGKILL);
    });
    std::vector<std::string> lines;
    while (std::fgets(buf, sizeof buf, in)) lines.emplace_back(buf);
    killer.join();
    std::fclose(in);
    int status = 0;
    ::waitpid(pid, &status, 0);
    CHECK(WIFSIGNALED(status));

    // What this life found: the last saved edit at least, and the last
    // checkpoint's run to go on with.
    REQUIRE(first.rfind("recovered ", 0) == 0);
    int edit = 0, resumable = 0;
    long steps = 0;
    REQUIRE(std::sscanf(first.c_str(), "recovered %d %ld %d", &edit, &steps, &resumable) == 3);
    CHECK(edit >= last_saved);
    if (run == 1) second_life_steps = steps;
    if (last_saved > 0) CHECK(first.find("Recovered the session of") != std::string::npos);
    if (last_ckpt >= 0) CHECK(resumable == 1);
    for (const std::string& l : lines) {
      INFO(l);
      CHECK(l.rfind("error", 0) != 0);
      int k = 0;
      long s = 0;
      if (std::sscanf(l.c_str(), "saved %d", &k) == 1) last_saved = k;
      if (std::sscanf(l.c_str(), "checkpoint %ld", &s) == 1) last_ckpt = std::max(last_ckpt, s);
    }
    // The checkpoint on disk is the last one reported, or a later one: the
    // kill lost at most the training since it.
    if (last_ckpt >= 0) {
      const TrainerCheckpoint c = load_checkpoint(app::session_checkpoint_path(dir));
      CHECK(c.step >= last_ckpt);
      trained = c.step;
    }
    // An export is whole or absent.
    if (fs::exists(dir + "/export.bvh")) CHECK_NOTHROW(load_bvh(dir + "/export.bvh"));
  }
  // The run went on across the lives instead of starting again each time
  // (a quick run of one or two short lives may not have checkpointed yet).
  app::App last(session_options(dir));
  if (runs >= 3) {
    CHECK(trained > 0);
    CHECK(last_saved > 0);
    CHECK_THAT(last.ui.export_path, Catch::Contains("edit-"));
    CHECK(!last.resume_checkpoint.empty());
    // The model in view trained on with the resumed run.
    CHECK(last.model_steps() > second_life_steps);
  }
}
