// tests/core/gradcheck_util.h: central-difference gradient checks in double.
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "core/model/saae_model.h"

namespace saae::test {

inline std::vector<double> random_vec(std::size_t n, std::mt19937_64& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

// Compares `analytic` with (f(p + eps e_i) - f(p - eps e_i)) / 2 eps for every
// entry i of p (restored afterwards). The error is measured against the
// gradient's own scale: max_i |a_i - n_i| / max(max_i |n_i|, tiny). Returns it.
inline double gradcheck(std::vector<double>& p, const std::vector<double>& analytic,
                        const std::function<double()>& f, double eps = 1e-6) {
  REQUIRE(p.size() == analytic.size());
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double keep = p[i];
    p[i] = keep + eps;
    const double fp = f();
    p[i] = keep - eps;
    const double fm = f();
    p[i] = keep;
    const double num = (fp - fm) / (2 * eps);
    worst = std::max(worst, std::abs(num - analytic[i]));
    scale = std::max(scale, std::abs(num));
  }
  REQUIRE(scale > 1e-8);  // a gradient of zeros would pass trivially
  return worst / scale;
}

// A tiny configuration for the checks: every size different, so a swapped
// dimension cannot go unnoticed.
inline ModelConfig check_config() {
  ModelConfig c;
  c.kind = ModelKind::csaae;
  c.B = 3, c.T = 4, c.D = 5, c.H = 4, c.Z = 3, c.A = 1, c.E = 1, c.disc_width = 6;
  return c;
}

}  // namespace saae::test
