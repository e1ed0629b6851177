#include "ui/latent_math.h"

#include <algorithm>
#include <cstddef>

namespace saae::ui {

std::vector<float> project_on_axes(const std::vector<float>& z, const std::vector<float>& mean,
                                   const std::vector<std::vector<float>>& axes) {
  std::vector<float> out(axes.size(), 0.0f);
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const auto& a = axes[k];
    double s = 0;
    for (std::size_t i = 0; i < z.size() && i < a.size(); ++i)
      s += (z[i] - (i < mean.size() ? mean[i] : 0.0f)) * double(a[i]);
    out[k] = static_cast<float>(s);
  }
  return out;
}

std::vector<float> move_along_axes(const std::vector<float>& z, const std::vector<std::vector<float>>& axes,
                                   const std::vector<float>& delta) {
  std::vector<float> out = z;
  for (std::size_t k = 0; k < axes.size() && k < delta.size(); ++k)
    for (std::size_t i = 0; i < out.size() && i < axes[k].size(); ++i) out[i] += delta[k] * axes[k][i];
  return out;
}

std::vector<float> set_axis_coordinate(const std::vector<float>& z, const std::vector<float>& mean,
                                       const std::vector<std::vector<float>>& axes, int k, float value) {
  if (k < 0 || k >= static_cast<int>(axes.size())) return z;
  const float now = project_on_axes(z, mean, {axes[k]})[0];
  std::vector<float> delta(k + 1, 0.0f);
  delta[k] = value - now;
  return move_along_axes(z, axes, delta);
}

Box bounding_box(const std::vector<float>& xs, const std::vector<float>& ys, float margin_fraction) {
  Box b;
  if (xs.empty() || ys.empty()) return b;
  b.x0 = *std::min_element(xs.begin(), xs.end());
  b.x1 = *std::max_element(xs.begin(), xs.end());
  b.y0 = *std::min_element(ys.begin(), ys.end());
  b.y1 = *std::max_element(ys.begin(), ys.end());
  // A single point (or a line) still gets a box one unit wide.
  const float w = std::max(b.x1 - b.x0, 1e-3f), h = std::max(b.y1 - b.y0, 1e-3f);
  const float mx = std::max(w * margin_fraction, 0.5f * (w < 1e-2f)), my = std::max(h * margin_fraction, 0.5f * (h < 1e-2f));
  b.x0 -= mx;
  b.x1 += mx;
  b.y0 -= my;
  b.y1 += my;
  return b;
}

}  // namespace saae::ui
