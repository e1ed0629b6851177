// tests/render/palette_pixels.h: which character a rendered pixel belongs to,
// told by its hue, so a test can find each colour of the palette in an image
// whatever the lighting does to its brightness.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "render/image.h"

namespace saae::test {

// Hue in degrees [0, 360) of an RGB colour; saturation and value in [0, 1].
inline void hsv(float r, float g, float b, float& h, float& s, float& v) {
  const float mx = std::max({r, g, b}), mn = std::min({r, g, b}), d = mx - mn;
  v = mx;
  s = mx > 0 ? d / mx : 0;
  if (d <= 0) {
    h = 0;
    return;
  }
  if (mx == r)
    h = 60 * std::fmod((g - b) / d + 6, 6.0f);
  else if (mx == g)
    h = 60 * ((b - r) / d + 2);
  else
    h = 60 * ((r - g) / d + 4);
}

// The index of the palette colour (linear RGB, as Actor::color) whose hue,
// after the renderer's gamma of 2, is within `tolerance` degrees of the
// pixel's; -1 for grey, dark or other pixels (sky, ground, shadows).
inline int palette_class(const std::uint8_t* p, const std::vector<glm::vec3>& palette,
                         float tolerance = 12) {
  float h, s, v;
  hsv(p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f, h, s, v);
  if (s < 0.4f || v < 0.15f) return -1;
  int best = -1;
  float best_d = tolerance;
  for (std::size_t i = 0; i < palette.size(); ++i) {
    float ph, ps, pv;
    hsv(std::sqrt(palette[i].r), std::sqrt(palette[i].g), std::sqrt(palette[i].b), ph, ps, pv);
    float d = std::abs(h - ph);
    d = std::min(d, 360 - d);
    if (d <= best_d) best_d = d, best = static_cast<int>(i);
  }
  return best;
}

// Per palette colour: how many pixels show it, and the columns they span
// (the 2nd and 98th percentiles, so a stray pixel does not widen it).
struct ColourSpan {
  long count = 0;
  int x_lo = -1, x_hi = -1;
  double x_mean = 0;
};

inline std::vector<ColourSpan> colour_spans(const Image& img, const std::vector<glm::vec3>& palette,
                                            float tolerance = 12) {
  std::vector<std::vector<int>> xs(palette.size());
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (const int c = palette_class(img.pixel(x, y), palette, tolerance); c >= 0)
        xs[c].push_back(x);
  std::vector<ColourSpan> out(palette.size());
  for (std::size_t i = 0; i < palette.size(); ++i) {
    std::vector<int>& v = xs[i];
    ColourSpan& s = out[i];
    s.count = static_cast<long>(v.size());
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    s.x_lo = v[v.size() * 2 / 100];
    s.x_hi = v[v.size() * 98 / 100];
    double sum = 0;
    for (int x : v) sum += x;
    s.x_mean = sum / static_cast<double>(v.size());
  }
  return out;
}

}  // namespace saae::test
