#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/motion/kinematics.h"
#include "core/eval/metrics.h"

using namespace saae;

namespace {
Eigen::MatrixXf gaussian_rows(int n, int d, unsigned seed, float mean, float sd) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> nd(mean, sd);
  Eigen::MatrixXf m(n, d);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) m(i, j) = nd(rng);
  return m;
}

// A two-joint "leg": a hip that moves and a toe 10 units below it.
Skeleton leg() {
  Skeleton s;
  s.joints.push_back({"Hips", -1, {0, 10, 0}, {Channel::Xposition, Channel::Yposition, Channel::Zposition}});
  s.joints.push_back({"Toe_L", 0, {0, -10, 0}, {}});
  return s;
}
}  // namespace

TEST_CASE("Frechet distance of Gaussians has the closed form", "[metrics]") {
  // Isotropic N(0, 1) against N(m, s^2) in d dims: d*m^2 + d*(1 + s^2 - 2s).
  const auto a = gaussian_rows(20000, 4, 1, 0.0f, 1.0f);
  const auto b = gaussian_rows(20000, 4, 2, 0.5f, 2.0f);
  CHECK(frechet_distance(a, b) == Approx(4 * 0.25 + 4 * (1 + 4 - 4)).epsilon(0.05));
  CHECK(frechet_distance(a, a) == Approx(0).margin(1e-6));
}

TEST_CASE("Diversity and multimodality measure spread", "[metrics]") {
  const auto narrow = gaussian_rows(300, 8, 3, 0, 0.1f), wide = gaussian_rows(300, 8, 4, 0, 1.0f);
  CHECK(diversity(wide, 200, 0) > 5 * diversity(narrow, 200, 0));
  // Two labels far apart, each tight: multimodality small, diversity large.
  Eigen::MatrixXf two(200, 8);
  std::vector<int> labels(200);
  two.topRows(100) = gaussian_rows(100, 8, 5, 0, 0.1f);
  two.bottomRows(100) = gaussian_rows(100, 8, 6, 10, 0.1f);
  for (int i = 0; i < 200; ++i) labels[i] = i < 100 ? 0 : 1;
  CHECK(multimodality(two, labels, 20, 0) < 1.0);
  CHECK(diversity(two, 200, 0) > 5.0);
}

TEST_CASE("Foot skating is zero for a planted foot and grows when it slides", "[metrics]") {
  Motion m = make_rest_motion(leg(), 30, 1 / 30.f);
  CHECK(plausibility(m).foot_skating == Approx(0).margin(1e-9));
  CHECK(plausibility(m).contact_fraction == Approx(1.0));
  for (int f = 0; f < 30; ++f) m.translation(f, 0) = {f * 1.0f, 10, 0};  // 30 units/s slide
  const Plausibility p = plausibility(m);
  CHECK(p.foot_skating == Approx(30.0).epsilon(1e-3));
  CHECK(p.jerk == Approx(0).margin(1e-3));  // constant velocity has no jerk
  // Lift the foot well above the contact height: no contact, no skating.
  for (int f = 0; f < 30; ++f) m.translation(f, 0) = {f * 1.0f, 10.0f + (f % 2) * 5.0f, 0};
  CHECK(plausibility(m).jerk > 1000);
}
