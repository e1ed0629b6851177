// The studio as a person sees it at the window sizes people have: headless
// frames of the default session (the demo corpus and a model), the windows'
// rectangles read back from ImGui, and the screenshots kept as goldens.
#include <imgui.h>
#include <imgui_internal.h>

#include <catch2/catch.hpp>
#include <cfloat>
#include <sstream>
#include <string>
#include <vector>

#include "app/studio/studio_app.h"
#include "app/studio/studio_settings.h"
#include "tests/render/golden.h"
#include "tests/ui/studio_fixtures.h"
#include "ui/layout.h"

using namespace saae;

namespace {

struct ShownWindow {
  std::string name;
  ui::Rect rect;
};

// The windows ImGui drew last frame: the menu bar, the panels and the
// Compare window (their child windows lie inside them).
std::vector<ShownWindow> shown_windows() {
  std::vector<ShownWindow> out;
  for (ImGuiWindow* w : ImGui::GetCurrentContext()->Windows)
    if (w->Active && !w->Hidden && !(w->Flags & ImGuiWindowFlags_ChildWindow))
      out.push_back({w->Name, {w->Pos.x, w->Pos.y, w->Size.x, w->Size.y}});
  return out;
}

std::string str(const ui::Rect& r) {
  std::ostringstream s;
  s << "{" << r.x << ", " << r.y << ", " << r.w << " x " << r.h << "}";
  return s.str();
}

// No two windows overlap, each lies inside the screen, and none covers the
// caption, the legend or the controls line of the 3D view.
void check_windows(const app::App& app, int w, int h) {
  const std::vector<ShownWindow> windows = shown_windows();
  const ui::Layout l =
      ui::studio_layout(static_cast<float>(w), static_cast<float>(h), app.ui.layout.scale);
  CHECK(app.ui.layout.caption.w == l.caption.w);
  CHECK(windows.size() >= 6);  // the menu bar, at least four panels, Compare
  const ui::Rect screen{0, 0, static_cast<float>(w), static_cast<float>(h)};
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const ShownWindow& a = windows[i];
    INFO(a.name << " " << str(a.rect));
    CHECK(ui::contains(screen, a.rect));
    CHECK_FALSE(ui::intersects(a.rect, l.caption));
    CHECK_FALSE(ui::intersects(a.rect, l.legend));
    CHECK_FALSE(ui::intersects(a.rect, l.help));
    for (std::size_t j = i + 1; j < windows.size(); ++j) {
      INFO("and " << windows[j].name << " " << str(windows[j].rect));
      CHECK_FALSE(ui::intersects(a.rect, windows[j].rect));
    }
  }
}

ImGuiWindow* window_named(const char* name) {
  ImGuiWindow* w = ImGui::FindWindowByName(name);
  REQUIRE(w);
  return w;
}

// Where a window is, as a layout rectangle.
ui::Rect rect_of(const char* name) {
  const ImGuiWindow* w = window_named(name);
  return {w->Pos.x, w->Pos.y, w->Size.x, w->Size.y};
}

// The default session at w x h, settled: the first frame's tick has set the
// status line's figure, which is then fixed so that the image repeats.
void settle(app::App& app) {
  ImGui::GetIO().MousePos = ImVec2(-FLT_MAX, -FLT_MAX);
  ImGui::GetIO().MouseDown[0] = false;
  test::frames(app, 1);
  app.view.frame_ms = 0;
  test::frames(app, 2);
}

// Dark pixels (text on the light sky) inside r of an RGBA screenshot.
int ink_in(const std::vector<unsigned char>& rgba, int width, const ui::Rect& r) {
  int n = 0;
  for (int y = static_cast<int>(r.y); y < static_cast<int>(r.bottom()); ++y)
    for (int x = static_cast<int>(r.x); x < static_cast<int>(r.right()); ++x) {
      const unsigned char* p = &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
      n += p[0] + p[1] + p[2] < 3 * 90;
    }
  return n;
}

// The screen rectangle of the tab named `name` in any tab bar drawn.
ui::Rect tab_rect(const char* name) {
  ImGuiContext& g = *ImGui::GetCurrentContext();
  for (int i = 0; i < g.TabBars.GetBufSize(); ++i) {
    ImGuiTabBar* bar = g.TabBars.GetByIndex(i);
    for (const ImGuiTabItem& tab : bar->Tabs)
      if (std::string(bar->GetTabName(&tab)) == name)
        return {bar->BarRect.Min.x + tab.Offset, bar->BarRect.Min.y, tab.Width,
                bar->BarRect.GetHeight()};
  }
  FAIL("no tab named " << name);
  return {};
}

}  // namespace

TEST_CASE(
    "the default session fits 1024x700, 1366x768, 1920x1080 and 2560x1440, as its goldens show",
    "[ui][app][golden][layout]") {
  const int sizes[][2] = {{1024, 700}, {1366, 768}, {1920, 1080}, {2560, 1440}};
  for (const auto& s : sizes) {
    const std::string name = "studio_" + std::to_string(s[0]) + "x" + std::to_string(s[1]);
    INFO(name);
    auto o = test::headless("fit-" + name);
    o.width = s[0];
    o.height = s[1];
    o.model = test::write_model(o.config_dir, 4);
    app::App app(o);
    REQUIRE(app.bundle);
    settle(app);
    REQUIRE(app.view.play.has_motion);
    check_windows(app, s[0], s[1]);
    // The 3D view keeps at least half of the window.
    const ui::Rect& v = app.ui.layout.viewport;
    CHECK(v.w * v.h >= 0.5 * s[0] * s[1]);
    int w = 0, h = 0;
    const std::vector<unsigned char> rgba = app.screenshot_rgba(w, h);
    REQUIRE(w == s[0]);
    REQUIRE(h == s[1]);
    // The caption is drawn, in its rectangle, where nothing covers it.
    CHECK(ink_in(rgba, w, app.ui.layout.caption) > 100);
    Image img(w, h);
    img.rgba = rgba;
    test::check_golden(img, name);
  }
}

TEST_CASE("the Compare window, on and grown, covers neither the caption nor the controls line",
          "[ui][app][layout]") {
  for (const auto& s : {std::pair(1024, 700), std::pair(1366, 768)}) {
    auto o = test::headless("fit-compare");
    o.width = s.first;
    o.height = s.second;
    o.model = test::write_model(o.config_dir, 4);
    app::App app(o);
    app.apply(ui::cmd::SelectClip{0});
    ui::CompareSettings c;
    c.on = true;
    c.trails = true;
    app.apply(ui::cmd::SetCompare{c});
    settle(app);
    REQUIRE(app.view.compare.cast.size() >= 2);
    // Its toggles are shown: the window is several lines tall now.
    CHECK(rect_of("Compare").h > 5 * ImGui::GetFrameHeight());
    check_windows(app, s.first, s.second);
  }
}

TEST_CASE(
    "the panels follow the window until the user moves one, and Reset layout places them again",
    "[ui][app][layout]") {
  auto o = test::headless("fit-follow");
  o.width = 1366;
  o.height = 768;
  o.model = test::write_model(o.config_dir, 4);
  app::App app(o);
  settle(app);
  const ui::Layout at1366 = ui::studio_layout(1366, 768, 1);
  const ui::Rect g0 = rect_of("Generate");
  CHECK(g0.x == at1366.rect_of(ui::Panel::Generate).x);
  CHECK(g0.h == at1366.rect_of(ui::Panel::Generate).h);
  CHECK_FALSE(app.ui.layout.arranged);

  // The window is made smaller: the panels are placed again for it.
  app.options.width = 1024;
  app.options.height = 700;
  settle(app);
  const ui::Layout at1024 = ui::studio_layout(1024, 700, 1);
  REQUIRE(at1024.arrangement == ui::Arrangement::Compact);
  const ui::Rect g1 = rect_of("Generate");
  CHECK(g1.x == at1024.rect_of(ui::Panel::Generate).x);
  CHECK(g1.w == at1024.rect_of(ui::Panel::Generate).w);
  CHECK(window_named("Data, Training, Sequence, Export")->Active);
  CHECK_FALSE(window_named("Sequence")->Active);
  check_windows(app, 1024, 700);

  // The user drags the Generate window by its title bar.
  ImGuiIO& io = ImGui::GetIO();
  const ImVec2 grab(g1.x + 90, g1.y + 6);
  io.MousePos = grab;
  test::frames(app, 1);
  io.MouseDown[0] = true;
  test::frames(app, 1);
  io.MousePos = ImVec2(grab.x - 300, grab.y + 80);
  test::frames(app, 2);
  io.MouseDown[0] = false;
  test::frames(app, 1);
  const ui::Rect moved = rect_of("Generate");
  CHECK(moved.x == g1.x - 300);
  CHECK(moved.y == g1.y + 80);
  CHECK(app.ui.layout.arranged);

  // A resize keeps the user's arrangement.
  app.options.width = 1366;
  app.options.height = 768;
  settle(app);
  CHECK(rect_of("Generate").x == moved.x);
  CHECK(rect_of("Generate").y == moved.y);
  CHECK(app.ui.layout.arrangement == static_cast<int>(ui::Arrangement::Compact));

  // View > Reset layout: placed from the window's size again, and followed.
  app.ui.reset_layout = true;
  settle(app);
  CHECK_FALSE(app.ui.layout.arranged);
  CHECK(rect_of("Generate").x == at1366.rect_of(ui::Panel::Generate).x);
  CHECK(rect_of("Generate").y == at1366.rect_of(ui::Panel::Generate).y);
  CHECK(window_named("Sequence")->Active);
  check_windows(app, 1366, 768);
}

TEST_CASE("View > UI size rebuilds the fonts at the new size and lays the panels out for it",
          "[ui][app][layout]") {
  auto o = test::headless("fit-scale");
  o.width = 1920;
  o.height = 1080;
  o.model = test::write_model(o.config_dir, 4);
  app::App app(o);
  settle(app);
  CHECK(ImGui::GetFontSize() == 13);
  const int atlas_h = app.imgui->font_h;
  app.ui.layout.ui_size = 1.5f;
  settle(app);
  CHECK(app.ui.layout.scale == 1.5f);
  CHECK(app.imgui->scale == 1.5f);
  // The atlas itself holds 20 px glyphs (a FontGlobalScale would keep 13).
  REQUIRE(ImGui::GetIO().Fonts->Fonts.Size == 1);
  CHECK(ImGui::GetIO().Fonts->Fonts[0]->FontSize == 20);
  CHECK(ImGui::GetIO().FontGlobalScale == 1);
  CHECK(app.imgui->font_h > atlas_h);
  CHECK(ImGui::GetStyle().WindowPadding.x == 12);
  const ui::Layout l = ui::studio_layout(1920, 1080, 1.5f);
  CHECK(rect_of("Generate").x == l.rect_of(ui::Panel::Generate).x);
  CHECK(rect_of("Generate").w == l.rect_of(ui::Panel::Generate).w);
  check_windows(app, 1920, 1080);
  // An impossible size from a settings file is brought into range.
  app.ui.layout.ui_size = 40;
  settle(app);
  CHECK(app.ui.layout.ui_size == 2.0f);
  CHECK(app.imgui->scale == 2.0f);
}

TEST_CASE("the UI size and the user's arrangement are kept in the settings", "[ui][app][layout]") {
  const std::string dir = test::scratch_dir("fit-settings").string();
  app::StudioSettings s;
  s.ui.layout.ui_size = 1.25f;
  s.ui.layout.arranged = true;
  s.ui.layout.arrangement = static_cast<int>(ui::Arrangement::Wide);
  app::save_settings(dir, s);
  std::string warning;
  const app::StudioSettings back = app::load_settings(dir, warning);
  CHECK(warning.empty());
  CHECK(back.ui.layout.ui_size == 1.25f);
  CHECK(back.ui.layout.arranged);
  CHECK(back.ui.layout.arrangement == static_cast<int>(ui::Arrangement::Wide));
  // Defaults: the panels follow the window at the monitor's own scale.
  CHECK(app::StudioSettings{}.ui.layout.ui_size == 1.0f);
  CHECK_FALSE(app::StudioSettings{}.ui.layout.arranged);
}

TEST_CASE(
    "at 1024x700 the Sequence is a tab whose table scrolls sideways instead of squeezing its "
    "columns",
    "[ui][app][layout]") {
  auto o = test::headless("fit-sequence-tab");
  o.width = 1024;
  o.height = 700;
  o.model = test::write_model(o.config_dir, 4);
  app::App app(o);
  for (int i = 0; i < 3; ++i) app.apply(ui::cmd::AddSegment{2.0f, -1});
  settle(app);
  // A click on the tab shows the sequence's rows.
  const ui::Rect tab = tab_rect("Sequence");
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = ImVec2(tab.x + tab.w * 0.5f, tab.y + tab.h * 0.5f);
  test::frames(app, 1);
  io.MouseDown[0] = true;
  test::frames(app, 1);
  io.MouseDown[0] = false;
  settle(app);
  // The table's own window, inside the tab's child: wider inside than shown.
  const ImGuiWindow* table = nullptr;
  for (ImGuiWindow* w : ImGui::GetCurrentContext()->Windows)
    if (w->Active && std::string(w->Name).find("segments") != std::string::npos) table = w;
  REQUIRE(table);
  CHECK(table->ScrollMax.x > 0);
  CHECK(table->ContentSize.x >= 600);
  check_windows(app, 1024, 700);
  int w = 0, h = 0;
  const std::vector<unsigned char> rgba = app.screenshot_rgba(w, h);
  Image img(w, h);
  img.rgba = rgba;
  write_png((test::scratch_dir("fit-sequence-tab") / "sequence-tab.png").string(), img);
}

TEST_CASE("a sequence of one segment is named in the singular, of two in the plural",
          "[ui][app][sequence]") {
  auto o = test::headless("fit-plural");
  o.model = test::write_model(o.config_dir, 4);
  app::App app(o);
  app.apply(ui::cmd::AddSegment{2.0f, -1});
  app.apply(ui::cmd::PlaySequence{true});
  test::frames(app, 1);
  CHECK(app.view.play.title.find("sequence of 1 segment") != std::string::npos);
  CHECK(app.view.play.title.find("segments") == std::string::npos);
  app.apply(ui::cmd::AddSegment{2.0f, -1});
  test::frames(app, 1);
  CHECK(app.view.play.title.find("sequence of 2 segments") != std::string::npos);
}
