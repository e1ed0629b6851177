// ui/damage.h: which parts of the screen ImGui's output changed since the
// previous frame.
//
// With software OpenGL (llvmpipe, as under Xvfb) filling the whole window
// with ImGui's blended quads costs tens of milliseconds a frame, most of it
// redrawing panels that did not change. Comparing each draw list with its
// previous version (a hash of its vertices, indices and commands, and its
// place in the draw order) gives the rectangles that need redrawing; the
// window keeps the rest of the last frame. std and ImGui only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ui/panels.h"

struct ImDrawData;

namespace saae::ui {

struct DamageTracker {
  struct Entry {
    std::string owner;     // the window that owns the list ("" for the background/foreground lists)
    std::uint64_t hash = 0;
    Rect box;              // bounding box of its vertices
  };
  std::vector<Entry> previous;
  bool first = true;
};

// The rectangles (display coordinates, merged where they overlap, clipped to
// the display) whose pixels may differ from the previous frame; the whole
// display on the first frame or after a resize. Updates the tracker.
std::vector<Rect> damaged_rects(DamageTracker& tracker, const ImDrawData& draw, float display_w, float display_h);

// Adds r to rects, merging it with any it overlaps.
void add_rect(std::vector<Rect>& rects, Rect r);
bool overlaps(const Rect& a, const Rect& b);

}  // namespace saae::ui
