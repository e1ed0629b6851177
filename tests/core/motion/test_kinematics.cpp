#include <catch2/catch.hpp>

#include "core/motion/kinematics.h"

using namespace saae;

namespace {
Skeleton chain() {
  Skeleton s;
  s.joints.push_back({"root", -1, {0, 0, 0}, {Channel::Xposition, Channel::Yposition,
                                             Channel::Zposition, Channel::Zrotation,
                                             Channel::Xrotation, Channel::Yrotation}});
  s.joints.push_back({"a", 0, {0, 10, 0}, {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation}});
  s.joints.push_back({"b", 1, {0, 5, 0}, {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation}});
  return s;
}
}  // namespace

TEST_CASE("forward kinematics composes parent rotations", "[kinematics]") {
  Motion m = make_rest_motion(chain(), 1, 1 / 30.f);
  m.translation(0, 0) = {1, 2, 3};
  // Rotate joint a by 90 degrees about Z: its child points along -X.
  m.rotation(0, 1) = euler_to_quat({90, 0, 0}, {2, 0, 1});
  std::vector<Eigen::Vector3f> pos;
  forward_kinematics(m, 0, pos);
  CHECK((pos[0] - Eigen::Vector3f(1, 2, 3)).norm() < 1e-5f);
  CHECK((pos[1] - Eigen::Vector3f(1, 12, 3)).norm() < 1e-5f);
  CHECK((pos[2] - Eigen::Vector3f(-4, 12, 3)).norm() < 1e-4f);
}

TEST_CASE("Euler angles round-trip through quaternions in all six orders", "[kinematics]") {
  const std::array<std::array<int, 3>, 6> orders{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                                  {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  const std::array<std::array<float, 3>, 4> angles{{{10, 20, 30}, {-170, 45, 80},
                                                    {5, -89, 120}, {0, 0, 0}}};
  for (const auto& o : orders) {
    for (const auto& a : angles) {
      const Eigen::Quaternionf q = euler_to_quat(a, o);
      const Eigen::Quaternionf back = euler_to_quat(quat_to_euler(q, o), o);
      CHECK(std::abs(std::abs(q.dot(back)) - 1.0f) < 1e-6f);
    }
  }
  // Small rotations come back as the same small angles, not an equivalent triple.
  const auto e = quat_to_euler(euler_to_quat({10, 20, 30}, {2, 0, 1}), {2, 0, 1});
  CHECK(e[0] == Approx(10).margin(1e-3));
  CHECK(e[1] == Approx(20).margin(1e-3));
  CHECK(e[2] == Approx(30).margin(1e-3));
}
