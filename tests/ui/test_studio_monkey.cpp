// A monkey test: the App driven headless by a long run of random commands
// (labels, sliders, latent map drags, training started, paused and stopped,
// dataset switches, exports, damaged files dropped and opened, undo and redo,
// the Compare view's toggles, random clicks on the panels), checking after
// each that the App still holds together. Run under ASan + UBSan it finds
// what no hand-written test thinks of.
//
// SAAE_MONKEY_COMMANDS sets the number of commands (default 2000, which
// keeps the plain suite quick; the sanitizer run uses 20000) and
// SAAE_MONKEY_SEED the seed (default 1), so a failure can be replayed.
#include <imgui.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <random>
#include <sstream>
#include <thread>

#include "app/studio/studio_app.h"
#include "core/base/atomic_file.h"
#include "core/data/demo_corpus.h"
#include "core/formats/bvh.h"
#include "core/formats/gltf.h"
#include "tests/ui/studio_fixtures.h"
#include "ui/panels.h"

using namespace saae;
namespace fs = std::filesystem;

namespace {

long env_long(const char* name, long fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  return end && *end == 0 && n > 0 ? n : fallback;
}

// The files the monkey opens: good ones, and each kind of damage.
struct MonkeyFiles {
  fs::path dir;
  std::string folder;  // a four-clip dataset folder, ACTIVITY/EMOTION/*.bvh
  std::string clip_bvh, clip_glb;
  std::string model, model_ll;  // random-weight models of the demo's shape
  std::vector<std::string> damaged_bvh, damaged_model, damaged_glb;
  std::string export_dir;
};

MonkeyFiles make_files(const fs::path& dir, std::mt19937_64& rng) {
  MonkeyFiles f;
  f.dir = dir;
  const std::vector<LabelledMotion> demo = demo_motions();
  const Motion& walk = demo.at(0).motion;
  f.clip_bvh = (dir / "walk.bvh").string();
  f.clip_glb = (dir / "walk.glb").string();
  save_bvh(f.clip_bvh, walk);
  save_gltf(f.clip_glb, walk);
  for (int i = 0; i < 4; ++i) {
    const LabelledMotion& m = demo.at(static_cast<std::size_t>(i) * 20);
    const fs::path p =
        dir / "ds" / ("act" + std::to_string(i % 2)) / ("emo" + std::to_string(i / 2));
    fs::create_directories(p);
    save_bvh((p / (m.name + ".bvh")).string(), m.motion);
  }
  f.folder = (dir / "ds").string();
  f.model = test::write_model(dir.string(), 7);
  f.model_ll = test::write_model(dir.string(), 8, true);
  auto put = [&](std::vector<std::string>& list, const std::string& name,
                 const std::string& bytes) {
    const std::string p = (dir / name).string();
    write_file_atomic(p, bytes);
    list.push_back(p);
  };
  auto garbage = [&](std::size_t n) {
    std::string s(n, '\0');
    for (char& c : s) c = static_cast<char>(rng() & 0xff);
    return s;
  };
  // BVH: cut in the hierarchy, in the motion, a frame count that lies, and noise.
  const std::string bvh = read_file(f.clip_bvh);
  put(f.damaged_bvh, "cut-hierarchy.bvh", bvh.substr(0, bvh.find("MOTION") / 2));
  put(f.damaged_bvh, "cut-motion.bvh", bvh.substr(0, bvh.size() / 2));
  std::string lying = bvh;
  if (const auto at = lying.find("Frames:"); at != std::string::npos)
    lying.replace(at, 7, "Frames: 99999999 #");
  put(f.damaged_bvh, "lying-frames.bvh", lying);
  std::string nan_bvh = bvh;
  if (const auto at = nan_bvh.rfind('\n', nan_bvh.size() - 2); at != std::string::npos)
    nan_bvh.insert(at + 1, "nan inf -1e39 x\n");
  put(f.damaged_bvh, "nan.bvh", nan_bvh);
  put(f.damaged_bvh, "noise.bvh", garbage(3000));
  put(f.damaged_bvh, "empty.bvh", "");
  // Model files: truncated, its header length a lie, bytes flipped, noise.
  const std::string model = read_file(f.model);
  put(f.damaged_model, "cut.safetensors", model.substr(0, model.size() / 2));
  put(f.damaged_model, "header-only.safetensors", model.substr(0, 8));
  std::string lie = model;
  for (int i = 0; i < 8; ++i) lie[static_cast<std::size_t>(i)] = static_cast<char>(0xff);
  put(f.damaged_model, "header-lie.safetensors", lie);
  for (int k = 0; k < 3; ++k) {
    std::string flipped = model;
    for (int i = 0; i < 40; ++i)
      flipped[8 + rng() % std::min<std::size_t>(flipped.size() - 8, 4096)] ^=
          static_cast<char>(1 + rng() % 255);
    put(f.damaged_model, "flipped-" + std::to_string(k) + ".safetensors", flipped);
  }
  put(f.damaged_model, "noise.safetensors", garbage(5000));
  // glTF: noise, a glb magic over noise, a truncated good one.
  const std::string glb = read_file(f.clip_glb);
  put(f.damaged_glb, "noise.glb", garbage(4000));
  put(f.damaged_glb, "magic.glb", "glTF" + garbage(400));
  put(f.damaged_glb, "cut.glb", glb.substr(0, glb.size() / 2));
  std::string glb_flipped = glb;
  for (int i = 0; i < 30; ++i)
    glb_flipped[rng() % glb_flipped.size()] ^= static_cast<char>(1 + rng() % 255);
  put(f.damaged_glb, "flipped.glb", glb_flipped);
  put(f.damaged_glb, "noise.gltf",
      "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"children\": [0]}]}");
  f.export_dir = (dir / "exports").string();
  fs::create_directories(f.export_dir);
  return f;
}

ui::TrainSettings tiny_training(std::mt19937_64& rng) {
  ui::TrainSettings s;
  s.kind = static_cast<ui::ModelKind>(rng() % 3);
  s.epochs = 1 + static_cast<int>(rng() % 3);
  s.min_steps = 10 + static_cast<int>(rng() % 30);
  s.batch = 4 + static_cast<int>(rng() % 5);
  s.window = 8 + static_cast<int>(rng() % 9);
  s.hidden = 8 + static_cast<int>(rng() % 9);
  s.latent = 2 + static_cast<int>(rng() % 4);
  s.seed = rng() % 100;
  return s;
}

// What must hold after every command.
void check_invariants(const app::App& app, const std::string& log) {
  INFO("the last commands:\n" << log);
  REQUIRE(app.dataset);  // a dataset always stays open
  REQUIRE(app.view.data.clips.size() == app.dataset->clips.size());
  REQUIRE(app.view.data.selected_clip >= -1);
  REQUIRE(app.view.data.selected_clip < static_cast<int>(app.dataset->clips.size()));
  const ui::GenerateView& g = app.view.gen;
  if (app.bundle) {
    const ModelConfig& cfg = app.bundle->model.config;
    REQUIRE(g.z.size() == static_cast<std::size_t>(cfg.Z));
    REQUIRE(g.activity >= 0);
    REQUIRE(g.activity < std::max(cfg.A, 1));
    REQUIRE(g.emotion_a >= 0);
    REQUIRE(g.emotion_a < std::max(cfg.E, 1));
    REQUIRE(g.emotion_b >= 0);
    REQUIRE(g.emotion_b < std::max(cfg.E, 1));
    REQUIRE(g.emotion_mix >= 0.0f);
    REQUIRE(g.emotion_mix <= 1.0f);
    REQUIRE(app.view.model.latent == cfg.Z);
  }
  const ui::PlaybackView& p = app.view.play;
  if (p.has_motion) {
    REQUIRE(p.frames == app.generated.frames);
    REQUIRE(p.frame >= 0);
    REQUIRE(p.frame < p.frames);
    REQUIRE(p.speed >= 0.1f);
    REQUIRE(p.speed <= 4.0f);
  }
  REQUIRE(app.undo_past.size() <= app::App::kUndoLimit);
  REQUIRE(app.view.edit.can_undo == !app.undo_past.empty());
  REQUIRE(app.view.edit.can_redo == !app.undo_future.empty());
  REQUIRE(app.view.compare.cast.size() == app.compare_cast.size());
  REQUIRE(app.compare_cast.size() <= static_cast<std::size_t>(ui::kCompareRoles));
  if (!app.ui.compare.on) REQUIRE(app.compare_cast.empty());
  for (const auto& c : app.compare_cast) {
    REQUIRE(app.ui.compare.show[static_cast<std::size_t>(c.role)]);
    REQUIRE(c.motion.frames > 0);
  }
  const float v = app.view.exporting.video_progress;
  REQUIRE((v == -1.0f || (v >= 0.0f && v <= 1.0f)));
}

}  // namespace

TEST_CASE("a monkey's random commands leave the studio consistent", "[ui][monkey]") {
  const long count = env_long("SAAE_MONKEY_COMMANDS", 2000);
  const auto seed = static_cast<std::uint64_t>(env_long("SAAE_MONKEY_SEED", 1));
  std::mt19937_64 rng(seed);
  auto o = test::headless("monkey");
  const MonkeyFiles files = make_files(o.config_dir, rng);
  o.model = files.model;
  app::App app(o);
  // Whatever the panels' own buttons write or train stays small and in the
  // scratch folder, whatever the monkey clicks.
  app.ui.model_path = (fs::path(files.export_dir) / "clicked.safetensors").string();
  app.ui.export_path = (fs::path(files.export_dir) / "clicked.bvh").string();
  app.ui.video_path = (fs::path(files.export_dir) / "clicked.gif").string();
  app.ui.export_seconds = 1;
  app.ui.train = tiny_training(rng);
  app.apply(ui::cmd::Browse{files.dir.string()});
  const ui::Rect map =
      ui::studio_layout(static_cast<float>(o.width), static_cast<float>(o.height), 1)
          .rect_of(ui::Panel::LatentMap);

  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<std::uint64_t>(n)); };
  auto uniform = [&](float lo, float hi) {
    return std::uniform_real_distribution<float>(lo, hi)(rng);
  };
  auto any = [&](const std::vector<std::string>& v) {
    return v[static_cast<std::size_t>(pick(static_cast<int>(v.size())))];
  };
  std::deque<std::string> log;
  auto note = [&](const std::string& what) {
    log.push_back(what);
    if (log.size() > 24) log.pop_front();
  };
  auto log_text = [&] {
    std::string s;
    for (const std::string& l : log) s += "  " + l + "\n";
    return s;
  };
  ImGuiIO& io = ImGui::GetIO();
  auto frame = [&](double dt) {
    app.frame(dt);
    io.MouseWheel = 0;
  };
  long training_starts = 0, damaged_opened = 0, exports = 0, drags = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long n = 0; n < count; ++n) {
    const int kind = pick(24);
    std::ostringstream what;
    what << "#" << n << " ";
    try {
      const int clips = static_cast<int>(app.dataset->clips.size());
      const int Z = app.bundle ? app.bundle->model.config.Z : 4;
      switch (kind) {
        case 0: {
          ui::cmd::SetLabels c{pick(9) - 1, pick(9) - 1, pick(9) - 1, uniform(-0.5f, 1.5f),
                               pick(2) == 0};
          what << "SetLabels " << c.activity << " " << c.emotion_a << " " << c.emotion_b << " "
               << c.mix;
          app.apply(c);
          break;
        }
        case 1: {
          std::vector<float> z(static_cast<std::size_t>(pick(5) == 0 ? pick(8) : Z));
          for (float& x : z) x = uniform(-4, 4);
          what << "SetZ of " << z.size();
          app.apply(ui::cmd::SetZ{z, pick(2) == 0});
          break;
        }
        case 2:
          what << "Randomise / ResetZ";
          if (pick(2))
            app.apply(ui::cmd::Randomise{rng()});
          else
            app.apply(ui::cmd::ResetZ{});
          break;
        case 3: {
          // A drag on the latent map, through real frames of mouse input.
          const float x = map.x + map.w * uniform(0.05f, 0.95f);
          const float y = map.y + map.h * uniform(0.15f, 0.95f);
          what << "map drag at " << x << "," << y;
          ++drags;
          io.MousePos = ImVec2(x, y);
          io.MouseDown[0] = false;
          frame(1.0 / 60);
          io.MouseDown[0] = true;
          for (int i = 0, steps = 1 + pick(4); i < steps; ++i) {
            frame(1.0 / 60);
            io.MousePos = ImVec2(x + uniform(-60, 60), y + uniform(-60, 60));
          }
          io.MouseDown[0] = false;
          break;
        }
        case 4: {
          // A click (or a short drag) anywhere: buttons, combos, sliders, the viewport.
          const float x = uniform(0, static_cast<float>(o.width)),
                      y = uniform(0, static_cast<float>(o.height));
          what << "click at " << x << "," << y;
          io.MousePos = ImVec2(x, y);
          io.MouseDown[0] = false;
          frame(1.0 / 60);
          io.MouseDown[0] = true;
          frame(1.0 / 60);
          if (pick(2)) io.MousePos = ImVec2(x + uniform(-40, 40), y + uniform(-20, 20));
          if (pick(4) == 0) io.MouseWheel = uniform(-2, 2);
          frame(1.0 / 60);
          io.MouseDown[0] = false;
          break;
        }
        case 5: {
          const int c = pick(clips + 2) - 1;
          what << "SelectClip " << c;
          app.apply(ui::cmd::SelectClip{c});
          break;
        }
        case 6: {
          const int c = pick(clips + 2) - 1;
          const bool encode = pick(2) == 0;
          what << (encode ? "EncodeClip " : "Restyle ") << c;
          if (encode)
            app.apply(ui::cmd::EncodeClip{c});
          else
            app.apply(ui::cmd::Restyle{c, pick(8) - 1});
          break;
        }
        case 7:
          what << "StoreCode / Interpolate";
          if (pick(2))
            app.apply(ui::cmd::StoreCode{pick(4) - 1});
          else
            app.apply(ui::cmd::Interpolate{uniform(-0.5f, 1.5f), pick(2) == 0});
          break;
        case 8: {
          const int k = pick(5);
          what << "playback " << k;
          if (k == 0) app.apply(ui::cmd::Play{pick(2) == 0});
          if (k == 1) app.apply(ui::cmd::StepFrames{pick(21) - 10});
          if (k == 2) app.apply(ui::cmd::Seek{pick(400) - 50});
          if (k == 3) app.apply(ui::cmd::SetSpeed{uniform(-1, 6)});
          if (k == 4) app.apply(ui::cmd::SetLoop{pick(2) == 0});
          break;
        }
        case 9:
          if (const int k = pick(3); k == 0) {
            what << "SetFootLock";
            app.apply(ui::cmd::SetFootLock{pick(2) == 0});
          } else if (k == 1) {
            what << "SetDetail";
            app.apply(ui::cmd::SetDetail{pick(2) == 0});
          } else {
            what << "SetLoopClip";
            app.apply(ui::cmd::SetLoopClip{pick(2) == 0});
          }
          break;
        case 10: {
          const int k = pick(4);
          what << "training " << k;
          if (k == 0) {
            ++training_starts;
            app.apply(ui::cmd::StartTraining{tiny_training(rng)});
          }
          if (k == 1) app.apply(ui::cmd::PauseTraining{});
          if (k == 2) app.apply(ui::cmd::ResumeTraining{});
          if (k == 3) app.apply(ui::cmd::StopTraining{});
          break;
        }
        case 11: {
          const int k = pick(5);
          what << "dataset " << k;
          if (k == 0) app.apply(ui::cmd::OpenDataset{"demo"});
          if (k == 1) app.apply(ui::cmd::OpenDataset{files.folder});
          if (k == 2) app.apply(ui::cmd::OpenDataset{(files.dir / "no-such-folder").string()});
          if (k == 3) app.apply(ui::cmd::DropFiles{{files.folder}});
          if (k == 4) app.apply(ui::cmd::OpenDataset{files.export_dir});  // a folder without clips
          if (pick(3) == 0) app.wait_for_dataset();
          break;
        }
        case 12: {
          const int k = pick(4);
          what << "model file " << k;
          if (k == 0)
            app.apply(
                ui::cmd::SaveModel{(fs::path(files.export_dir) / "saved.safetensors").string()});
          if (k == 1) app.apply(ui::cmd::LoadModel{pick(2) ? files.model : files.model_ll});
          if (k == 2)
            app.apply(
                ui::cmd::LoadModel{(fs::path(files.export_dir) / "saved.safetensors").string()});
          if (k == 3)
            app.apply(
                ui::cmd::SaveModel{(files.dir / "no-such-folder" / "m.safetensors").string()});
          break;
        }
        case 13: {
          const int k = pick(5);
          what << "export " << k;
          ++exports;
          const std::string base =
              (fs::path(files.export_dir) / ("out" + std::to_string(pick(3)))).string();
          if (k == 0)
            app.apply(
                ui::cmd::ExportBvh{base + ".bvh", pick(3) == 0 ? 0 : pick(90), uniform(-5, 60)});
          if (k == 1)
            app.apply(
                ui::cmd::ExportGltf{base + ".glb", pick(3) == 0 ? 0 : pick(90), uniform(-5, 60)});
          if (k == 2)
            app.apply(ui::cmd::ExportVideo{base + ".gif", uniform(0, 0.4f), uniform(0, 12)});
          if (k == 3) app.apply(ui::cmd::CancelVideo{});
          if (k == 4)
            app.apply(
                ui::cmd::ExportBvh{(files.dir / "no-such-folder" / "x.bvh").string(), 10, 30});
          break;
        }
        case 14:
        case 15: {
          // A damaged file, dropped or opened; its error names it, nothing is lost.
          const int k = pick(3);
          const std::string path = any(k == 0   ? files.damaged_bvh
                                       : k == 1 ? files.damaged_model
                                                : files.damaged_glb);
          const bool drop = pick(2) == 0;
          what << (drop ? "drop " : "open ") << path;
          ++damaged_opened;
          const bool had_model = app.bundle.has_value();
          const std::size_t clips_before = app.view.data.clips.size();
          if (k == 1) {
            if (drop)
              app.apply(ui::cmd::DropFiles{{path}});
            else
              app.apply(ui::cmd::LoadModel{path});
            INFO(what.str() << "\n" << log_text());
            CHECK(app.view.training.error.find(fs::path(path).filename().string()) !=
                  std::string::npos);
            CHECK(app.bundle.has_value() == had_model);
          } else {
            if (drop)
              app.apply(ui::cmd::DropFiles{{path}});
            else
              app.apply(ui::cmd::OpenClip{path});
            INFO(what.str() << "\n" << log_text() << "\nerror: " << app.view.data.error);
            CHECK(app.view.data.error.find(fs::path(path).filename().string()) !=
                  std::string::npos);
          }
          CHECK(app.view.data.clips.size() == clips_before);
          break;
        }
        case 16: {
          const int k = pick(3);
          what << "good file " << k;
          if (k == 0) app.apply(ui::cmd::DropFiles{{files.clip_bvh}});
          if (k == 1) app.apply(ui::cmd::OpenClip{files.clip_glb});
          if (k == 2) app.apply(ui::cmd::DropFiles{{files.clip_bvh, files.model_ll}});
          break;
        }
        case 17:
        case 18:
          what << (kind == 17 ? "Undo" : "Redo");
          if (kind == 17)
            app.apply(ui::cmd::Undo{});
          else
            app.apply(ui::cmd::Redo{});
          break;
        case 19: {
          ui::CompareSettings s;
          s.on = pick(4) != 0;
          for (bool& b : s.show) b = pick(3) != 0;
          s.overlaid = pick(2) == 0;
          s.contacts = pick(2) == 0;
          s.trails = pick(2) == 0;
          s.trail_frames = pick(300) - 20;
          what << "SetCompare on=" << s.on << " overlaid=" << s.overlaid;
          app.apply(ui::cmd::SetCompare{s});
          break;
        }
        case 20:
          what << "restyle emotion / camera";
          app.ui.restyle_emotion = pick(8) - 1;
          app.ui.camera.zoom = uniform(0.2f, 3.0f);
          app.ui.camera.yaw_deg = uniform(-720, 720);
          break;
        case 21:
          what << "Browse";
          app.apply(
              ui::cmd::Browse{pick(2) ? files.dir.string() : (files.dir / "nowhere").string()});
          break;
        case 22:
          what << "frames";
          for (int i = 0, k = 1 + pick(5); i < k; ++i) frame(uniform(0, 0.2f));
          break;
        case 23:
          what << "render the view";
          if (pick(8) == 0) app.render_view(96 + pick(64), 64 + pick(64));
          break;
      }
    } catch (const std::exception& e) {
      FAIL("an exception escaped " << what.str() << ": " << e.what() << "\n" << log_text());
    }
    note(what.str());
    frame(uniform(0, 0.05f));
    check_invariants(app, log_text());
  }
  // Let a training still running come to its end or stop, and a video finish.
  app.apply(ui::cmd::StopTraining{});
  for (int i = 0; i < 200 && app.trainer; ++i) {
    frame(1.0 / 60);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  app.wait_for_video();
  app.wait_for_dataset();
  check_invariants(app, log_text());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WARN("monkey: " << count << " commands (seed " << seed << ") in " << seconds
                  << " s: " << training_starts << " training starts, " << damaged_opened
                  << " damaged files, " << exports << " exports, " << drags << " map drags");
  CHECK(damaged_opened > 0);
}
