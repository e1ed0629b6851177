// The layout's arithmetic (ui/layout.h) over the window sizes and UI scales
// a user meets: nothing overlaps, everything lies inside the window, the 3D
// view keeps half of it, and the marks inside the view stay clear of the
// Compare window's place.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>
#include <string>

#include "ui/layout.h"

using namespace saae;
using ui::Arrangement;
using ui::Panel;
using ui::Rect;

namespace {

std::string str(const Rect& r) {
  std::ostringstream s;
  s << "{" << r.x << ", " << r.y << ", " << r.w << " x " << r.h << "}";
  return s.str();
}

constexpr Panel kAll[] = {Panel::Data,   Panel::Training, Panel::Generate, Panel::LatentMap,
                          Panel::Export, Panel::Sequence, Panel::Timeline};

// Every rule of the layout for one window size and scale.
void check_layout(float w, float h, float scale, const ui::Layout& l) {
  INFO(w << "x" << h << " at " << scale << ", " << ui::arrangement_name(l.arrangement));
  const Rect screen{0, 0, w, h}, below_menu{0, l.menu_height, w, h - l.menu_height};
  CHECK(l.menu_height == ui::font_pixels(scale) + 2 * std::floor(3 * scale));
  // Each panel is in exactly one slot.
  for (Panel p : kAll) {
    int slots = 0;
    for (const ui::Slot& s : l.slots)
      slots += static_cast<int>(std::count(s.panels.begin(), s.panels.end(), p));
    CHECK(slots == 1);
  }
  for (std::size_t i = 0; i < l.slots.size(); ++i) {
    const Rect& a = l.slots[i].rect;
    INFO(l.slots[i].title << " " << str(a));
    CHECK(a.w >= 1);
    CHECK(a.h >= 1);
    CHECK(ui::contains(below_menu, a));
    CHECK_FALSE(ui::intersects(a, l.viewport));
    // Whole pixels, so ImGui puts each window exactly where it is asked.
    CHECK(a.x == std::round(a.x));
    CHECK(a.w == std::round(a.w));
    CHECK(a.y == std::round(a.y));
    CHECK(a.h == std::round(a.h));
    for (std::size_t j = i + 1; j < l.slots.size(); ++j) {
      INFO("and " << l.slots[j].title << " " << str(l.slots[j].rect));
      CHECK_FALSE(ui::intersects(a, l.slots[j].rect));
    }
  }
  INFO("viewport " << str(l.viewport));
  CHECK(ui::contains(below_menu, l.viewport));
  CHECK(l.viewport.w * l.viewport.h >= 0.5f * w * h);
  // The panels and the view tile the window below the menu bar.
  float area = l.viewport.w * l.viewport.h;
  for (const ui::Slot& s : l.slots) area += s.rect.w * s.rect.h;
  CHECK(area == Approx(screen.w * (screen.h - l.menu_height)));
  // The caption, the legend, the controls line and the Compare window's
  // place are inside the view, and the Compare window covers none of them.
  for (const Rect* r : {&l.caption, &l.legend, &l.help, &l.compare}) {
    INFO(str(*r));
    CHECK(ui::contains(l.viewport, *r));
  }
  CHECK_FALSE(ui::intersects(l.compare, l.caption));
  CHECK_FALSE(ui::intersects(l.compare, l.help));
  CHECK_FALSE(ui::intersects(l.compare, l.legend));
  CHECK(l.caption.h >= 2 * ui::font_pixels(scale));
  CHECK(l.help.h >= ui::font_pixels(scale));
}

}  // namespace

TEST_CASE("the layout fits every window from 1024x700 to 3840x2160 at every UI scale",
          "[ui][layout]") {
  const float sizes[][2] = {{1024, 700},  {1024, 768},  {1280, 720},  {1280, 800},  {1366, 768},
                            {1440, 900},  {1600, 900},  {1920, 1080}, {1920, 1200}, {2560, 1080},
                            {2560, 1440}, {3440, 1440}, {3840, 2160}};
  for (const auto& s : sizes)
    for (float scale : {0.75f, 1.0f, 1.25f, 1.5f, 2.0f}) {
      const ui::Layout l = ui::studio_layout(s[0], s[1], scale);
      CHECK(l.scale == scale);
      check_layout(s[0], s[1], scale, l);
    }
  // A window being dragged smaller or larger passes through every size.
  for (float w = 640; w <= 3840; w += 97)
    for (float h = 480; h <= 2160; h += 89) check_layout(w, h, 1.0f, ui::studio_layout(w, h, 1.0f));
}

TEST_CASE("the layout's arrangement follows the window's width", "[ui][layout]") {
  // A small laptop: one column, the Sequence a tab beside Data, Training and
  // Export, so that the view keeps half the window.
  const ui::Layout small = ui::studio_layout(1024, 700, 1);
  CHECK(small.arrangement == Arrangement::Compact);
  CHECK(small.slot_of(Panel::Sequence) == small.slot_of(Panel::Data));
  CHECK(small.slot_of(Panel::Data)->panels.size() == 4);
  // The usual laptop and a full HD screen: one column, the Sequence under the view.
  for (const auto& s :
       {std::pair(1366.0f, 768.0f), std::pair(1280.0f, 800.0f), std::pair(1920.0f, 1080.0f)}) {
    const ui::Layout l = ui::studio_layout(s.first, s.second, 1);
    INFO(s.first << "x" << s.second);
    CHECK(l.arrangement == Arrangement::Column);
    CHECK(l.rect_of(Panel::Sequence).w == l.viewport.w);
    CHECK(l.rect_of(Panel::Sequence).bottom() == l.rect_of(Panel::Timeline).y);
    CHECK(l.rect_of(Panel::Generate).x == l.viewport.right());
  }
  // A large screen: two columns, each panel a window of its own.
  const ui::Layout wide = ui::studio_layout(2560, 1440, 1);
  CHECK(wide.arrangement == Arrangement::Wide);
  CHECK(wide.slots.size() == 7);
  CHECK(wide.rect_of(Panel::Data).right() == wide.viewport.x);
  CHECK(wide.rect_of(Panel::Generate).x == wide.viewport.right());
  // The columns keep their minimum widths (330 and 340 logical pixels).
  CHECK(small.rect_of(Panel::Generate).w >= 330);
  CHECK(wide.rect_of(Panel::Data).w >= 340);
  // A 4K screen at scale 2 is a full HD one with everything twice as large.
  const ui::Layout uhd = ui::studio_layout(3840, 2160, 2), hd = ui::studio_layout(1920, 1080, 1);
  CHECK(uhd.arrangement == hd.arrangement);
  REQUIRE(uhd.slots.size() == hd.slots.size());
  for (std::size_t i = 0; i < hd.slots.size(); ++i) {
    INFO(hd.slots[i].title);
    CHECK(uhd.slots[i].rect.x == Approx(2 * hd.slots[i].rect.x).margin(2));
    CHECK(uhd.slots[i].rect.w == Approx(2 * hd.slots[i].rect.w).margin(2));
    CHECK(uhd.slots[i].rect.h == Approx(2 * hd.slots[i].rect.h).margin(2));
  }
  // At scale 1 the same 4K screen has room for two columns.
  CHECK(ui::studio_layout(3840, 2160, 1).arrangement == Arrangement::Wide);
}

TEST_CASE("a kept arrangement is laid out at any size, the fitting one when asked",
          "[ui][layout]") {
  // The user's arrangement (here two columns) is kept through a resize; its
  // rectangles still follow the window.
  const ui::Layout kept = ui::studio_layout(1920, 1200, 1, Arrangement::Wide);
  CHECK(kept.arrangement == Arrangement::Wide);
  CHECK(kept.viewport.w > 0);
  CHECK(ui::fitting_arrangement(1920, 1200, 1) != Arrangement::Wide);
  const ui::Layout narrow = ui::studio_layout(1100, 800, 1, Arrangement::Column);
  CHECK(narrow.arrangement == Arrangement::Column);
  CHECK(narrow.rect_of(Panel::Generate).right() == 1100);
  // Growing the window moves the column with its right edge.
  CHECK(ui::studio_layout(1600, 800, 1, Arrangement::Column).rect_of(Panel::Generate).right() ==
        1600);
  CHECK(std::string(ui::panel_title(Panel::LatentMap)) == "Latent map");
}
