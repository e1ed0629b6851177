// ui/layout.h: where the studio's panels go for a window of a given size and
// UI scale, as plain arithmetic (no ImGui), so that it is tested directly.
//
// The window is a menu bar, the 3D view and panels around it. The panels
// are grouped into slots: a slot is one ImGui window at one rectangle, and a
// slot of several panels shows them as tabs. Three arrangements, the first
// that leaves the 3D view at least half of the window being chosen:
//   Wide     two columns (Data and Training left; Generate, Latent map and
//            Export right), the Sequence and the Timeline under the view;
//   Column   one column on the right (Generate, Latent map, and Data,
//            Training and Export as tabs), the Sequence and the Timeline
//            under the view;
//   Compact  as Column, with the Sequence a fourth tab, the Timeline alone
//            under the view.
// Sizes are worked out in logical pixels (the window's size divided by the
// scale) and multiplied back, so a 4K monitor at scale 2 gets the layout of
// a 1920x1080 one with everything twice as large. Rectangles are whole
// pixels and never overlap; all lie inside the window.
//
// A new panel is a Panel value, a title in panel_title() and a place in one
// of the slot lists of studio_layout() (layout.cpp).
#pragma once

#include <string>
#include <vector>

#include "ui/rect.h"

namespace saae::ui {

enum class Panel : int { Data, Training, Generate, LatentMap, Export, Sequence, Timeline };
const char* panel_title(
    Panel panel);  // the window's (or the tab's) title: "Data", "Latent map", ...

enum class Arrangement : int { Wide = 0, Column = 1, Compact = 2 };
const char* arrangement_name(Arrangement a);  // "wide", "column", "compact"

// One ImGui window of the layout.
struct Slot {
  std::string title;  // the window's title: the panel's, or "Data, Training, Export" for tabs
  std::vector<Panel> panels;  // more than one: shown as tabs, the first selected
  Rect rect;
};

struct Layout {
  Arrangement arrangement = Arrangement::Column;
  float scale = 1;
  float menu_height = 0;  // the main menu bar's, at the top
  std::vector<Slot> slots;
  Rect viewport;  // the 3D view: the window below the menu bar that no slot covers
  // Inside the viewport: the caption (what plays, two lines at most) along
  // its top; the legend of the characters on stage below it, at the left;
  // the line of the view's mouse controls along its bottom; and the Compare
  // window's place at the right, below the caption and above the controls
  // line (compare.h is the most it may grow to).
  Rect caption, legend, help, compare;

  // The slot that shows `panel` (nullptr when none does).
  const Slot* slot_of(Panel panel) const;
  // The rectangle of the slot that shows `panel` (empty when none does).
  Rect rect_of(Panel panel) const;
};

// The font's size in pixels at a UI scale (13 px at 1), which the menu bar's
// and the title bars' heights follow.
float font_pixels(float scale);

// The arrangement studio_layout picks for a window of w x h pixels.
Arrangement fitting_arrangement(float w, float h, float scale);
// The layout for a window of w x h pixels at a UI scale (the monitor's
// content scale times View > UI size), in the arrangement that fits, or in
// the one given (kept when the user has arranged the panels).
Layout studio_layout(float w, float h, float scale);
Layout studio_layout(float w, float h, float scale, Arrangement arrangement);

// True when the two rectangles share more than an edge.
bool intersects(const Rect& a, const Rect& b);
// True when `inner` lies inside `outer` (edges included).
bool contains(const Rect& outer, const Rect& inner);

}  // namespace saae::ui
