// ui/panels/flow.h: rows of controls that wrap instead of running past the
// window's edge, and the widths of the usual controls to wrap by.
#pragma once

namespace saae::ui {

// Continues the row with an item `width` pixels wide when it fits before
// the window's right edge; otherwise the item starts the next row.
void flow(float width);
// The widths of a checkbox, a radio button, a button and a small button
// with a label, at the current font and style.
float checkbox_width(const char* label);
float button_width(const char* label);
float small_button_width(const char* label);
// The width of a labelled control whose frame is `frame` wide.
float labelled_width(float frame, const char* label);

}  // namespace saae::ui
