// The Compare panel's commands, and text from the user (titles, file names)
// that must reach the screen as text, never as a printf format.
#include <catch2/catch.hpp>

#include <variant>

#include "tests/ui/ui_harness.h"
#include "ui/panels.h"

using namespace saae;

TEST_CASE("the Compare panel asks for the settings it is given", "[ui][compare]") {
  test::ImGuiHarness h;
  ui::StudioView view;
  ui::UiState ui;
  std::vector<ui::Command> out;
  auto panel = [&] { ui::compare_panel(view, ui, out); };
  h.frame(panel);
  CHECK(out.empty());  // nothing changes by itself
  // Click the first checkbox ("compare characters"), the panel's first item.
  const ImVec2 box = ImVec2(ImGui::GetStyle().WindowPadding.x + 6, ImGui::GetStyle().WindowPadding.y + 26);
  h.mouse(box.x, box.y, false);
  h.frame(panel);
  h.mouse(box.x, box.y, true);
  h.frame(panel);
  h.mouse(box.x, box.y, false);
  h.frame(panel);
  REQUIRE(out.size() == 1);
  const auto* set = std::get_if<ui::cmd::SetCompare>(&out[0]);
  REQUIRE(set);
  CHECK(set->settings.on);
  CHECK(set->settings.show == ui.compare.show);
  CHECK_FALSE(ui.compare.on);  // the App applies it, not the panel
}

TEST_CASE("a title with printf conversions in it is drawn as text", "[ui][timeline]") {
  // The scrub bar once used the title as its format: a blend's "64% neutral"
  // was read as "% n" and aborted the studio (found by the monkey test).
  test::ImGuiHarness h;
  ui::StudioView view;
  view.play.has_motion = true;
  view.play.frames = 60;
  view.play.frame = 3;
  view.play.title = "walk, happy + 64% neutral %s%s%n%n %d";
  ui::UiState ui;
  std::vector<ui::Command> out;
  h.frame([&] { ui::timeline_panel(view, ui, out); }, ImVec2(0, 0), ImVec2(900, 120));
  // With the title as the format this aborts (glibc refuses a %n in writable
  // memory) or reads pointers that were never passed; as text it is drawn.
  CHECK(ImGui::GetDrawData()->TotalVtxCount > 0);
  CHECK(out.empty());
}
