// tests/render/test_motions.h: clips built in code for the render tests, so
// they depend on no file: a 21-joint humanoid (rest pose and a sine-wave walk,
// at any unit scale) and a 40-joint snake.
#pragma once

#include <cmath>
#include <string>

#include "core/motion/kinematics.h"
#include "core/motion/motion.h"

namespace saae::test {

inline Skeleton humanoid_skeleton(float unit) {
  const std::vector<Channel> root{Channel::Xposition, Channel::Yposition, Channel::Zposition,
                                  Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  const std::vector<Channel> rot{Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  Skeleton s;
  auto add = [&](const std::string& name, int parent, Eigen::Vector3f offset, bool end = false,
                 Eigen::Vector3f end_site = Eigen::Vector3f::Zero()) {
    Joint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset * unit;
    j.channels = parent < 0 ? root : rot;
    j.has_end_site = end;
    j.end_site = end_site * unit;
    s.joints.push_back(j);
    return s.joint_count() - 1;
  };
  const int hips = add("Hips", -1, {0, 0.95f, 0});
  const int spine = add("Spine", hips, {0, 0.10f, 0});
  const int chest = add("Chest", spine, {0, 0.16f, 0});
  const int neck = add("Neck", chest, {0, 0.20f, 0});
  add("Head", neck, {0, 0.09f, 0.01f}, true, {0, 0.14f, 0});
  for (int side = 0; side < 2; ++side) {
    const float sx = side == 0 ? 1.0f : -1.0f;
    const std::string p = side == 0 ? "Left" : "Right";
    const int collar = add(p + "Shoulder", chest, {0.05f * sx, 0.16f, 0});
    const int upper = add(p + "Arm", collar, {0.13f * sx, 0, 0});
    const int fore = add(p + "ForeArm", upper, {0, -0.27f, 0});
    add(p + "Hand", fore, {0, -0.25f, 0}, true, {0, -0.08f, 0});
  }
  for (int side = 0; side < 2; ++side) {
    const float sx = side == 0 ? 1.0f : -1.0f;
    const std::string p = side == 0 ? "Left" : "Right";
    const int up = add(p + "UpLeg", hips, {0.09f * sx, -0.05f, 0});
    const int leg = add(p + "Leg", up, {0, -0.42f, 0});
    const int foot = add(p + "Foot", leg, {0, -0.42f, 0});
    add(p + "Toe", foot, {0, -0.05f, 0.12f}, true, {0, 0, 0.05f});
  }
  return s;
}

inline Eigen::Quaternionf zxy(float z, float x, float y) { return euler_to_quat({z, x, y}, {2, 0, 1}); }

// A walk along +Z at 1.2 units/s (times `unit`), one stride cycle per second.
inline Motion humanoid_walk(float unit, int frames) {
  Motion m = make_rest_motion(humanoid_skeleton(unit), frames, 1.0f / 30.0f);
  const Skeleton& s = m.skeleton;
  const float pi = 3.14159265f;
  for (int f = 0; f < frames; ++f) {
    const float t = f * m.frame_time;
    const float ph = 2.0f * pi * t;
    m.translation(f, 0) = Eigen::Vector3f(0, 0.95f + 0.025f * std::cos(2 * ph), 1.2f * t) * unit;
    m.rotation(f, 0) = zxy(3.0f * std::sin(ph), 4.0f, 6.0f * std::sin(ph));
    m.rotation(f, s.find("Chest")) = zxy(0, 3, -8.0f * std::sin(ph));
    for (int side = 0; side < 2; ++side) {
      const std::string p = side == 0 ? "Left" : "Right";
      const float sgn = side == 0 ? 1.0f : -1.0f;
      const float sw = std::sin(ph) * sgn;  // > 0: this leg swings forwards
      const float lift = std::max(0.0f, std::cos(ph) * sgn);
      m.rotation(f, s.find(p + "UpLeg")) = zxy(0, -28.0f * sw - 8.0f * lift, 0);
      m.rotation(f, s.find(p + "Leg")) = zxy(0, 8.0f + 50.0f * lift, 0);
      m.rotation(f, s.find(p + "Foot")) = zxy(0, -10.0f * lift + 8.0f * sw, 0);
      m.rotation(f, s.find(p + "Arm")) = zxy(-sgn * 8.0f, 22.0f * sw, 0);
      m.rotation(f, s.find(p + "ForeArm")) = zxy(0, -20.0f - 10.0f * std::max(0.0f, -sw), 0);
    }
  }
  return m;
}

// A 40-joint snake, `length` long, lying along +Z and undulating sideways.
inline Motion snake(float length, int frames, int joints = 40) {
  Skeleton s;
  const float seg = length / float(joints - 1);
  for (int j = 0; j < joints; ++j) {
    Joint jt;
    jt.name = "seg" + std::to_string(j);
    jt.parent = j - 1;
    jt.offset = j == 0 ? Eigen::Vector3f(0, 0.02f * length, 0) : Eigen::Vector3f(0, 0, seg);
    jt.channels = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
    if (j == 0)
      jt.channels.insert(jt.channels.begin(), {Channel::Xposition, Channel::Yposition, Channel::Zposition});
    s.joints.push_back(jt);
  }
  s.joints.back().has_end_site = true;
  s.joints.back().end_site = Eigen::Vector3f(0, 0, seg);
  Motion m = make_rest_motion(s, frames, 1.0f / 30.0f);
  for (int f = 0; f < frames; ++f) {
    const float t = f * m.frame_time;
    for (int j = 1; j < joints; ++j)
      m.rotation(f, j) = zxy(0, j < 6 ? -3.0f : 0.0f, 14.0f * std::sin(6.2832f * t - 0.35f * j));
  }
  return m;
}

}  // namespace saae::test
