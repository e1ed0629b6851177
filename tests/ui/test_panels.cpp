#include <imgui.h>
#include <imgui_internal.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <variant>

#include "ui/damage.h"
#include "ui/latent_math.h"
#include "ui/panels/loss_plot.h"
#include "ui/panels.h"
#include "ui/soft_raster.h"
#include "tests/ui/ui_harness.h"

using namespace saae;

namespace {

// A model view with a 4-D latent space whose first two principal axes are
// the unit vectors along z0 and z1 (and a third along z2), codes spread on a
// grid so the map has a known box.
ui::StudioView latent_view() {
  ui::StudioView v;
  v.data.loaded = true;
  v.data.activities = {"walk", "run"};
  v.data.emotions = {"happy", "sad"};
  v.data.clips = {{"walk_happy", 0, 0, 60}, {"run_sad", 1, 1, 60}};
  v.model.loaded = true;
  v.model.latent = 4;
  v.model.activities = v.data.activities;
  v.model.emotions = v.data.emotions;
  v.model.pc_mean = {0, 0, 0, 0};
  v.model.pc_axes = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  v.model.pc_sd = {1, 1, 1};
  for (int i = 0; i < 9; ++i) v.model.map.push_back({float(i % 3) - 1, float(i / 3) - 1, i % 2, (i / 2) % 2, i % 2});
  v.gen.z = {0, 0, 0.5f, -0.25f};
  return v;
}

template <class T>
const T* last_of(const std::vector<ui::Command>& cmds) {
  for (auto it = cmds.rbegin(); it != cmds.rend(); ++it)
    if (const T* c = std::get_if<T>(&*it)) return c;
  return nullptr;
}

}  // namespace

TEST_CASE("dragging the latent map point moves z along the two map axes only", "[ui]") {
  test::ImGuiHarness h;
  ui::StudioView v = latent_view();
  ui::UiState u;
  std::vector<ui::Command> cmds;
  auto panel = [&] { ui::latent_map_panel(v, u, cmds); };
  // The map fills the window below the colour toggle; its centre is z=(0,0).
  // Hover, press, then drag 60 pixels right and 40 up with the button held.
  const float cx = 165, cy = 230;
  h.mouse(cx, cy, false);
  h.frame(panel);
  h.mouse(cx, cy, true);
  h.frame(panel);
  cmds.clear();
  h.mouse(cx + 60, cy - 40, true);
  h.frame(panel);
  const auto* set = last_of<ui::cmd::SetZ>(cmds);
  REQUIRE(set != nullptr);
  REQUIRE(set->z.size() == 4);
  // Right is +axis 0 and up is +axis 1 on the map, so both grew from where the
  // press put them; z2 and z3, off the map, are untouched.
  const auto before = ui::project_on_axes(v.gen.z, v.model.pc_mean, {v.model.pc_axes[0], v.model.pc_axes[1]});
  v.gen.z = set->z;  // what the App does with the command
  const auto after = ui::project_on_axes(v.gen.z, v.model.pc_mean, {v.model.pc_axes[0], v.model.pc_axes[1]});
  CHECK(after[0] > before[0] + 0.1f);
  CHECK(after[1] > before[1] + 0.1f);
  CHECK(set->z[2] == Approx(0.5f));
  CHECK(set->z[3] == Approx(-0.25f));
  // Releasing the button ends the drag: no more codes.
  cmds.clear();
  h.mouse(cx + 90, cy - 40, false);
  h.frame(panel);
  CHECK(last_of<ui::cmd::SetZ>(cmds) == nullptr);
}

TEST_CASE("shortcut keys emit play, step, randomise, save and export commands", "[ui]") {
  test::ImGuiHarness h;
  ui::StudioView v = latent_view();
  v.play.has_motion = true;
  v.play.playing = true;
  v.play.frames = 10;
  ui::UiState u;
  u.seed = 7;
  std::vector<ui::Command> cmds;
  auto press = [&](int code, bool ctrl) {
    cmds.clear();
    ImGui::GetIO().KeyCtrl = ctrl;
    h.key(code, true);
    h.raw_frame([&] { ui::shortcuts(v, u, cmds); });
    h.key(code, false);
    h.raw_frame([&] {});
    ImGui::GetIO().KeyCtrl = false;
  };
  press(ui::key::Space, false);
  REQUIRE(last_of<ui::cmd::Play>(cmds));
  CHECK(last_of<ui::cmd::Play>(cmds)->playing == false);
  press(ui::key::Left, false);
  REQUIRE(last_of<ui::cmd::StepFrames>(cmds));
  CHECK(last_of<ui::cmd::StepFrames>(cmds)->delta == -1);
  press(ui::key::R, false);
  REQUIRE(last_of<ui::cmd::Randomise>(cmds));
  CHECK(last_of<ui::cmd::Randomise>(cmds)->seed == 7);
  CHECK(u.seed == 8);  // the next R samples something else
  press(ui::key::S, true);
  REQUIRE(last_of<ui::cmd::SaveModel>(cmds));
  CHECK(last_of<ui::cmd::SaveModel>(cmds)->path == u.model_path);
  CHECK(last_of<ui::cmd::Randomise>(cmds) == nullptr);
  press(ui::key::E, true);
  REQUIRE(last_of<ui::cmd::ExportBvh>(cmds));
  CHECK(last_of<ui::cmd::ExportBvh>(cmds)->path == u.export_path);
}

TEST_CASE("the whole studio frame runs headless at several sizes without emitting commands", "[ui]") {
  for (ImVec2 size : {ImVec2(1280, 800), ImVec2(800, 600), ImVec2(1920, 1080)}) {
    test::ImGuiHarness h(size.x, size.y);
    ui::StudioView v = latent_view();
    v.play.has_motion = true;
    v.play.frames = 30;
    v.training.train_curves = {{"reconstruction", {1, 2, 3}, {1.0f, 0.5f, 0.25f}}};
    ui::UiState u;
    std::vector<ui::Command> cmds;
    h.mouse(-1, -1, false);
    for (int i = 0; i < 3; ++i) h.raw_frame([&] { ui::studio_frame(v, u, cmds); });
    CHECK(cmds.empty());
    // Every slot of the layout is a window where the layout puts it, inside
    // the display.
    const ui::Layout l = ui::studio_layout(size.x, size.y, 1);
    for (const ui::Slot& slot : l.slots) {
      INFO(slot.title);
      const ImGuiWindow* w = ImGui::FindWindowByName(slot.title.c_str());
      REQUIRE(w);
      CHECK(w->Active);
      CHECK(w->Pos.x == slot.rect.x);
      CHECK(w->Pos.y == slot.rect.y);
      CHECK(w->Size.x == slot.rect.w);
      CHECK(w->Size.y == slot.rect.h);
      CHECK(w->Pos.x >= 0);
      CHECK(w->Pos.y >= 0);
      CHECK(w->Pos.x + w->Size.x <= size.x + 0.5f);
      CHECK(w->Pos.y + w->Size.y <= size.y + 0.5f);
    }
  }
}

TEST_CASE("the loss plot's range skips non-positive values on a log scale", "[ui]") {
  ui::LossSeries a{"rec", {0, 10, 20}, {1.0f, 0.0f, 0.01f}};
  ui::LossSeries b{"disc", {5, 15}, {100.0f, NAN}};
  const auto lin = ui::plot_range({&a, &b}, false);
  CHECK_FALSE(lin.empty);
  CHECK(lin.x0 == 0);
  CHECK(lin.x1 == 20);
  CHECK(lin.y0 < 0.0f);   // 0 is plotted, with a margin
  CHECK(lin.y1 > 100.0f);
  const auto lg = ui::plot_range({&a, &b}, true);
  CHECK(lg.y0 < -2.0f);  // log10(0.01), with a margin
  CHECK(lg.y0 > -2.5f);
  CHECK(lg.y1 > 2.0f);
  CHECK(lg.y1 < 2.5f);
  float y = 0;
  CHECK(ui::value_at(a, 12, y));
  CHECK(y == 0.0f);
  CHECK(ui::value_at(a, 25, y));
  CHECK(y == Approx(0.01f));
  CHECK_FALSE(ui::value_at(b, 2, y));
  CHECK(ui::plot_range({}, true).empty);
}

TEST_CASE("moving z to an axis coordinate changes only that coordinate", "[ui]") {
  const std::vector<float> mean{1, 2, 0};
  const float s = std::sqrt(0.5f);
  const std::vector<std::vector<float>> axes{{s, s, 0}, {-s, s, 0}, {0, 0, 1}};
  const std::vector<float> z{0.5f, -1, 3};
  const auto before = ui::project_on_axes(z, mean, axes);
  const auto moved = ui::set_axis_coordinate(z, mean, axes, 1, 2.5f);
  const auto after = ui::project_on_axes(moved, mean, axes);
  CHECK(after[1] == Approx(2.5f));
  CHECK(after[0] == Approx(before[0]).margin(1e-5));
  CHECK(after[2] == Approx(before[2]).margin(1e-5));
  CHECK(ui::set_axis_coordinate(z, mean, axes, 5, 1.0f) == z);
  const auto box = ui::bounding_box({1, 3}, {2, 2}, 0.1f);
  CHECK(box.x0 < 1);
  CHECK(box.x1 > 3);
  CHECK(box.y1 - box.y0 > 0.1f);  // a flat set still gets a box
}

TEST_CASE("damage tracking repaints only the window whose drawing changed", "[ui]") {
  test::ImGuiHarness h(800, 600);
  h.mouse(-1, -1, false);
  int counter = 0;
  auto frame = [&] {
    h.raw_frame([&] {
      ImGui::SetNextWindowPos(ImVec2(10, 10));
      ImGui::SetNextWindowSize(ImVec2(200, 100));
      ImGui::Begin("still");
      ImGui::TextUnformatted("unchanging");
      ImGui::End();
      ImGui::SetNextWindowPos(ImVec2(400, 300));
      ImGui::SetNextWindowSize(ImVec2(150, 80));
      ImGui::Begin("ticking");
      ImGui::Text("count %d", counter);
      ImGui::End();
    });
  };
  ui::DamageTracker t;
  frame();  // ImGui settles new windows over their first frames
  frame();
  frame();
  auto first = ui::damaged_rects(t, *ImGui::GetDrawData(), 800, 600);
  REQUIRE(first.size() == 1);
  CHECK(first[0].w == 800);  // everything on the first frame
  frame();
  CHECK(ui::damaged_rects(t, *ImGui::GetDrawData(), 800, 600).empty());
  ++counter;
  frame();
  const auto d = ui::damaged_rects(t, *ImGui::GetDrawData(), 800, 600);
  REQUIRE(d.size() == 1);
  CHECK(d[0].x >= 397);  // the ticking window's box, not the still one
  CHECK(d[0].y >= 297);
  CHECK(d[0].x + d[0].w <= 553);
  CHECK(d[0].y + d[0].h <= 383);
  std::vector<ui::Rect> rects;
  ui::add_rect(rects, {0, 0, 10, 10});
  ui::add_rect(rects, {20, 0, 10, 10});
  ui::add_rect(rects, {5, 5, 20, 2});  // bridges both
  REQUIRE(rects.size() == 1);
  CHECK(rects[0].w == 30);

  // A tall panel and a wide strip that touch at a corner (the Training panel
  // and the timeline) must not become their bounding box, which would repaint
  // the 3D view between them; what is kept covers both and overlaps nowhere.
  std::vector<ui::Rect> split;
  const ui::Rect panel{0, 361, 347, 439}, strip{345, 734, 565, 66};
  ui::add_rect(split, panel);
  ui::add_rect(split, strip);
  float covered = 0;
  for (std::size_t i = 0; i < split.size(); ++i) {
    covered += split[i].w * split[i].h;
    for (std::size_t j = i + 1; j < split.size(); ++j) CHECK_FALSE(ui::overlaps(split[i], split[j]));
  }
  const float overlap = 2.0f * 66.0f;
  CHECK(covered == Approx(panel.w * panel.h + strip.w * strip.h - overlap));
  for (float x : {1.0f, 346.0f, 600.0f, 909.0f})
    for (float y : {362.0f, 735.0f, 799.0f}) {
      const bool inside = (x < 347 && y >= 361) || (x >= 345 && y >= 734);
      bool hit = false;
      for (const ui::Rect& r : split) hit = hit || (x >= r.x && x < r.x + r.w && y >= r.y && y < r.y + r.h);
      CHECK(hit == inside);
    }
}

TEST_CASE("the latent map draws its axes inside its own rectangle, and none off the codes' box",
          "[ui]") {
  // The map's background and its axes' colours in a software-rasterised
  // frame: the axes' pixels lie inside the background's box, and there are
  // none when the codes' origin is off the map.
  auto pixels_of = [](const ui::RgbaImage& img, int r, int g, int b, ui::Rect& box) {
    int n = 0;
    float x0 = 1e9f, y0 = 1e9f, x1 = -1, y1 = -1;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const unsigned char* p = &img.pixels[(static_cast<std::size_t>(y) * img.width + x) * 4];
        if (p[0] != r || p[1] != g || p[2] != b) continue;
        ++n;
        x0 = std::min(x0, float(x));
        y0 = std::min(y0, float(y));
        x1 = std::max(x1, float(x + 1));
        y1 = std::max(y1, float(y + 1));
      }
    box = {x0, y0, x1 - x0, y1 - y0};
    return n;
  };
  for (const float shift : {0.0f, 5.0f}) {
    INFO("codes shifted by " << shift);
    test::ImGuiHarness h(600, 500);
    ui::StudioView v = latent_view();
    for (ui::MapPoint& p : v.model.map) {
      p.x += shift;
      p.y += shift;
    }
    ui::UiState u;
    std::vector<ui::Command> cmds;
    h.mouse(-1, -1, false);
    // Above the map's window, another panel (as Generate is above it).
    for (int i = 0; i < 2; ++i)
      h.frame([&] { ui::latent_map_panel(v, u, cmds); }, ImVec2(100, 200), ImVec2(400, 260));
    ui::RgbaImage img{600, 500, std::vector<unsigned char>(600 * 500 * 4, 0)};
    ui::rasterise(*ImGui::GetDrawData(), ui::RgbaImage{}, ImGui::GetIO().Fonts->TexID, img);
    ui::Rect map, axes;
    REQUIRE(pixels_of(img, 25, 27, 32, map) > 1000);
    CHECK(map.y > 200);
    CHECK(map.bottom() <= 460);
    const int axis_pixels = pixels_of(img, 55, 57, 65, axes);
    if (shift == 0) {
      CHECK(axis_pixels > 200);
      CHECK(ui::contains(map, axes));
    } else {
      CHECK(axis_pixels == 0);
    }
  }
}
