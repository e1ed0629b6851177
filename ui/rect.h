// ui/rect.h: a rectangle in display pixels (x, y its top-left corner, y
// down), shared by the layout, the damage tracker and the App.
#pragma once

namespace saae::ui {

struct Rect {
  float x = 0, y = 0, w = 0, h = 0;
  float right() const { return x + w; }
  float bottom() const { return y + h; }
};

}  // namespace saae::ui
