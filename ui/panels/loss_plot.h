// ui/panels/loss_plot.h: a line plot of loss curves drawn with ImGui's draw lists.
//
// ImGui 1.86 has only PlotLines (one series, no axes); the training panel
// needs several series (train solid, validation faint) on a shared step axis,
// an optional log scale and a hover read-out, so it draws them itself. The
// range arithmetic is split out so tests can check it without drawing.
#pragma once

#include <string>
#include <vector>

#include "ui/studio_state.h"

namespace saae::ui {

struct PlotRange {
  float x0 = 0, x1 = 1;  // step axis
  float y0 = 0, y1 = 1;  // value axis, already log10 when log_scale
  bool empty = true;
};

// The range that holds every finite point of `series`; with log_scale the y
// range is of log10(y) over the positive values only.
PlotRange plot_range(const std::vector<const LossSeries*>& series, bool log_scale);

// The value of a series at step x (the nearest sample at or before x), or
// false when the series has no sample there.
bool value_at(const LossSeries& s, float x, float& y);

// Draws the plot at the cursor, `height` pixels tall and as wide as the
// window's content; hovering shows the values of every series at that step.
void loss_plot(const char* id, const std::vector<LossSeries>& train, const std::vector<LossSeries>& val,
               bool show_val, bool log_scale, float height);

}  // namespace saae::ui
