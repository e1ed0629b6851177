// Undo and redo of the Generate panel's and the map's changes, and files
// dropped on the window.
#include <imgui.h>
#include <imgui_internal.h>

#include <catch2/catch.hpp>
#include <filesystem>

#include "app/studio/studio_app.h"
#include "core/base/atomic_file.h"
#include "core/data/dataset.h"
#include "core/data/demo_corpus.h"
#include "core/formats/bvh.h"
#include "core/formats/gltf.h"
#include "tests/test_paths.h"
#include "tests/ui/studio_fixtures.h"
#include "tests/ui/ui_harness.h"
#include "ui/panels.h"

using namespace saae;
namespace fs = std::filesystem;

namespace {

bool same(const std::vector<float>& a, const std::vector<float>& b) {
  return a == b && !a.empty();
}

}  // namespace

TEST_CASE("undo and redo restore labels, latent code and randomise, one step per change",
          "[ui][app][undo]") {
  auto o = test::headless("app-undo");
  o.model = test::write_model(o.config_dir, 4, true);
  app::App app(o);
  test::frames(app, 1);
  CHECK_FALSE(app.view.edit.can_undo);
  const std::vector<float> z0 = app.view.gen.z;
  const Motion m0 = app.generated;
  // A label change (which moves z to the new labels' centre).
  app.apply(ui::cmd::SetLabels{1, 2, 2, 0});
  test::frames(app, 1);
  const std::vector<float> z1 = app.view.gen.z;
  REQUIRE_FALSE(same(z0, z1));
  CHECK(app.view.edit.can_undo);
  CHECK(app.view.edit.undo_what == "labels");
  // A latent code change.
  std::vector<float> z2 = z1;
  z2[0] += 0.75f;
  app.apply(ui::cmd::SetZ{z2});
  app.apply(ui::cmd::Randomise{9});
  const std::vector<float> z3 = app.view.gen.z;
  test::frames(app, 1);
  app.apply(ui::cmd::Undo{});  // the randomise
  CHECK(same(app.view.gen.z, z2));
  CHECK(app.view.edit.can_redo);
  CHECK(app.view.edit.redo_what == "randomise");
  app.apply(ui::cmd::Undo{});  // the code change
  CHECK(same(app.view.gen.z, z1));
  app.apply(ui::cmd::Undo{});  // the labels
  CHECK(same(app.view.gen.z, z0));
  CHECK(app.view.gen.activity == 0);
  CHECK(app.view.gen.emotion_a == 0);
  CHECK_FALSE(app.view.edit.can_undo);
  test::frames(app, 1);
  CHECK(test::motion_difference(app.generated, m0) == 0.0);  // the same clip again
  app.apply(ui::cmd::Redo{});
  CHECK(app.view.gen.activity == 1);
  CHECK(app.view.gen.emotion_a == 2);
  CHECK(same(app.view.gen.z, z1));
  app.apply(ui::cmd::Redo{});
  app.apply(ui::cmd::Redo{});
  CHECK(same(app.view.gen.z, z3));
  CHECK_FALSE(app.view.edit.can_redo);
  // A new change after an undo drops what could be redone.
  app.apply(ui::cmd::Undo{});
  app.apply(ui::cmd::ResetZ{});
  CHECK_FALSE(app.view.edit.can_redo);
  // Commands that continue a drag are one step with its first.
  std::vector<float> a = app.view.gen.z, b = a, c = a;
  const std::vector<float> before = a;
  a[1] += 0.1f;
  b[1] += 0.2f;
  c[1] += 0.3f;
  app.apply(ui::cmd::SetZ{a, false});
  app.apply(ui::cmd::SetZ{b, true});
  app.apply(ui::cmd::SetZ{c, true});
  app.apply(ui::cmd::Undo{});
  CHECK(same(app.view.gen.z, before));
  app.apply(ui::cmd::Redo{});
  CHECK(same(app.view.gen.z, c));
  // The history is bounded.
  for (int i = 0; i < 300; ++i) app.apply(ui::cmd::Randomise{static_cast<std::uint64_t>(i)});
  CHECK(app.undo_past.size() == app::App::kUndoLimit);
}

TEST_CASE("a slider drag in the Generate panel emits one fresh step and then merges",
          "[ui][undo]") {
  test::ImGuiHarness h;
  ui::StudioView v;
  v.model.loaded = true;
  v.model.latent = 4;
  v.model.pc_mean = {0, 0, 0, 0};
  v.model.pc_axes = {{1, 0, 0, 0}, {0, 1, 0, 0}};
  v.model.pc_sd = {1, 1};
  v.gen.z = {0, 0, 0, 0};
  ui::UiState u;
  std::vector<ui::Command> cmds;
  auto panel = [&] { ui::generate_panel(v, u, cmds); };
  h.mouse(-10, -10, false);
  h.frame(panel);
  // The first principal-axis slider, inside the "sliders" child window.
  ImGuiWindow* child = nullptr;
  for (ImGuiWindow* w : ImGui::GetCurrentContext()->Windows)
    if (std::string(w->Name).find("/sliders") != std::string::npos) child = w;
  REQUIRE(child);
  const float x = child->Pos.x + child->WindowPadding.x + 30;
  const float y = child->Pos.y + child->WindowPadding.y + ImGui::GetFrameHeight() * 0.5f;
  std::vector<bool> merges;
  float pressed = 0;  // z[0] where the press put it
  auto step = [&](float mx, bool down) {
    cmds.clear();
    h.mouse(mx, y, down);
    h.frame(panel);
    for (const ui::Command& c : cmds)
      if (const auto* s = std::get_if<ui::cmd::SetZ>(&c)) {
        if (merges.empty()) pressed = s->z[0];
        merges.push_back(s->merge);
        v.gen.z = s->z;  // as the App would
      }
  };
  step(x, false);
  step(x, true);
  for (int i = 1; i <= 5; ++i) step(x + 12.0f * i, true);
  step(x + 60, false);
  REQUIRE(merges.size() >= 3);
  CHECK_FALSE(merges.front());
  for (std::size_t i = 1; i < merges.size(); ++i) CHECK(merges[i]);
  CHECK(v.gen.z[0] > pressed + 0.5f);  // it moved right, along axis 1 only
  CHECK(v.gen.z[1] == Approx(0).margin(1e-6));
}

TEST_CASE("a drag of the map point in studio frames is one undo step, and Ctrl+Z undoes it",
          "[ui][app][undo]") {
  auto o = test::headless("app-undo-drag");
  o.model = test::write_model(o.config_dir, 4);
  app::App app(o);
  REQUIRE(app.view.model.map.size() == app.dataset->clips.size());
  test::frames(app, 2);
  const std::vector<float> z0 = app.view.gen.z;
  const ui::Layout l = ui::studio_layout(1280, 800, 1);
  const ui::Rect map = l.rect_of(ui::Panel::LatentMap);
  const float x = map.x + map.w * 0.4f, y = map.y + map.h * 0.6f;
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = ImVec2(x, y);
  io.MouseDown[0] = false;
  test::frames(app, 1);
  io.MouseDown[0] = true;
  test::frames(app, 1);
  for (int i = 1; i <= 6; ++i) {
    io.MousePos = ImVec2(x + 8.0f * i, y - 5.0f * i);
    test::frames(app, 1);
  }
  io.MouseDown[0] = false;
  test::frames(app, 1);
  const std::vector<float> z1 = app.view.gen.z;
  REQUIRE_FALSE(same(z0, z1));
  CHECK(app.undo_past.size() == 1);  // six frames of dragging, one step
  // Ctrl+Z, with the mouse away from every window.
  io.MousePos = ImVec2(l.viewport.x + 50, l.viewport.y + 50);
  io.KeyCtrl = true;
  io.KeysDown['Z'] = true;
  test::frames(app, 1);
  io.KeysDown['Z'] = false;
  test::frames(app, 1);
  CHECK(same(app.view.gen.z, z0));
  // Ctrl+Shift+Z redoes it.
  io.KeyShift = true;
  io.KeysDown['Z'] = true;
  test::frames(app, 1);
  io.KeysDown['Z'] = false;
  io.KeyShift = io.KeyCtrl = false;
  test::frames(app, 1);
  CHECK(same(app.view.gen.z, z1));
}

TEST_CASE("dropped files open as a clip, a dataset or a model, and a bad one loses nothing",
          "[ui][app][drop]") {
  auto o = test::headless("app-drop");
  const fs::path dir = o.config_dir;
  const std::vector<LabelledMotion> demo = demo_motions();
  const Motion& walk = demo.at(0).motion;
  save_bvh((dir / "walk.bvh").string(), walk);
  save_gltf((dir / "walk.glb").string(), walk);
  std::string damaged = read_file((dir / "walk.bvh").string());
  damaged.resize(damaged.size() / 3);  // cut in the middle of the motion
  write_file_atomic((dir / "damaged.bvh").string(), damaged);
  write_file_atomic((dir / "bad.safetensors").string(), "not a model");
  write_file_atomic((dir / "notes.txt").string(), "hello");
  // A dataset folder, ACTIVITY/EMOTION/*.bvh.
  for (int i = 0; i < 4; ++i) {
    const LabelledMotion& m = demo.at(static_cast<std::size_t>(i) * 20);
    const fs::path f =
        dir / "ds" / ("act" + std::to_string(i % 2)) / ("emo" + std::to_string(i / 2));
    fs::create_directories(f);
    save_bvh((f / (m.name + ".bvh")).string(), m.motion);
  }
  const std::string model = test::write_model(o.config_dir, 5);
  app::App app(o);
  app.apply(ui::cmd::SelectClip{3});
  test::frames(app, 1);

  app.apply(ui::cmd::DropFiles{{(dir / "walk.bvh").string()}});
  CHECK(app.view.data.error.empty());
  CHECK(app.view.play.title.find("walk.bvh") != std::string::npos);
  CHECK(app.view.play.frames == walk.frames);
  CHECK(app.generated.joint_count() == walk.joint_count());
  test::frames(app, 5);
  CHECK(app.view.play.frame > 0);  // it plays

  // A damaged file: its error in the Data panel, the clip plays on.
  app.apply(ui::cmd::DropFiles{{(dir / "damaged.bvh").string()}});
  CHECK(app.view.data.error.find("damaged.bvh") != std::string::npos);
  CHECK(app.view.play.title.find("walk.bvh") != std::string::npos);
  CHECK(app.view.play.frames == walk.frames);
  CHECK(app.view.data.clips.size() == 108);  // the dataset is still open

  app.apply(ui::cmd::DropFiles{{(dir / "walk.glb").string()}});
  CHECK(app.view.data.error.empty());
  CHECK(app.view.play.title.find("walk.glb") != std::string::npos);
  CHECK(app.view.play.frames == walk.frames);

  // Models: a bad one first (nothing to lose yet), then a good one, then the bad again.
  app.apply(ui::cmd::DropFiles{{(dir / "bad.safetensors").string()}});
  CHECK(app.view.training.error.find("bad.safetensors") != std::string::npos);
  CHECK_FALSE(app.bundle);
  app.apply(ui::cmd::DropFiles{{model}});
  CHECK(app.view.training.error.empty());
  REQUIRE(app.bundle);
  const int latent = app.bundle->model.config.Z;
  app.apply(ui::cmd::DropFiles{{(dir / "bad.safetensors").string()}});
  CHECK_FALSE(app.view.training.error.empty());
  REQUIRE(app.bundle);
  CHECK(app.bundle->model.config.Z == latent);
  CHECK(app.view.training.model_path == model);

  // Anything else: said so, nothing changes.
  app.apply(ui::cmd::DropFiles{{(dir / "notes.txt").string()}});
  CHECK(app.view.data.error.find(".bvh") != std::string::npos);
  CHECK(app.view.data.clips.size() == 108);

  // A folder opens as a dataset, read in the background.
  app.apply(ui::cmd::DropFiles{{(dir / "ds").string()}});
  CHECK_FALSE(app.view.data.loading.empty());
  app.wait_for_dataset();
  CHECK(app.view.data.error.empty());
  CHECK(app.view.data.clips.size() == 4);
  CHECK(app.view.data.activities.size() == 2);
}
