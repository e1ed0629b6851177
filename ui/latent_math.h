// ui/latent_math.h: the arithmetic behind the latent sliders and the latent
// map: projecting a code on principal axes and moving it along them.
//
// A code z moves along axis k by adding a multiple of that (unit) axis, so
// the components of z outside the two map axes are left as they were: dragging
// the map point changes only what the map shows. std only.
#pragma once

#include <vector>

namespace saae::ui {

// Coordinate of z along each axis: (z - mean) . axis_k.
std::vector<float> project_on_axes(const std::vector<float>& z, const std::vector<float>& mean,
                                   const std::vector<std::vector<float>>& axes);

// z + delta_k * axis_k for every k with a delta (delta may be shorter than axes).
std::vector<float> move_along_axes(const std::vector<float>& z, const std::vector<std::vector<float>>& axes,
                                   const std::vector<float>& delta);

// z with its coordinate along axis k set to `value` (other coordinates kept).
std::vector<float> set_axis_coordinate(const std::vector<float>& z, const std::vector<float>& mean,
                                       const std::vector<std::vector<float>>& axes, int k, float value);

// An axis-aligned box around a set of 2-D points with a margin, never empty.
struct Box {
  float x0 = -1, y0 = -1, x1 = 1, y1 = 1;
};
Box bounding_box(const std::vector<float>& xs, const std::vector<float>& ys, float margin_fraction);

}  // namespace saae::ui
