// tests/core/retarget/retarget_fixtures.h: rigs with a known answer for the
// retargeting tests: the demo skeleton renamed, its rest pose turned from a
// T to an A, its bones scaled and its root moved, as a Character whose rest
// is the A-pose.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <string>

#include "core/character/character.h"
#include "core/data/demo_corpus.h"
#include "core/motion/kinematics.h"

namespace saae::test {

// The demo rig's names as Mixamo spells them.
inline std::string mixamo_name(const std::string& demo) {
  static const std::map<std::string, std::string> names = {
      {"Hips", "Hips"},           {"Spine", "Spine"},
      {"Chest", "Spine1"},        {"Neck", "Neck"},
      {"Head", "Head"},           {"Shoulder_L", "LeftShoulder"},
      {"UpperArm_L", "LeftArm"},  {"LowerArm_L", "LeftForeArm"},
      {"Hand_L", "LeftHand"},     {"Shoulder_R", "RightShoulder"},
      {"UpperArm_R", "RightArm"}, {"LowerArm_R", "RightForeArm"},
      {"Hand_R", "RightHand"},    {"UpperLeg_L", "LeftUpLeg"},
      {"LowerLeg_L", "LeftLeg"},  {"Foot_L", "LeftFoot"},
      {"Toes_L", "LeftToeBase"},  {"UpperLeg_R", "RightUpLeg"},
      {"LowerLeg_R", "RightLeg"}, {"Foot_R", "RightFoot"},
      {"Toes_R", "RightToeBase"}};
  const auto it = names.find(demo);
  return it == names.end() ? demo : "mixamorig:" + it->second;
}

struct KnownRig {
  float scale = 0.8f;                                         // every bone
  Eigen::Vector3f root_shift{10, 0, -4};                      // the rest root, moved
  float a_pose_degrees = 30;                                  // upper arms turned down at rest
  Eigen::Quaternionf world = Eigen::Quaternionf::Identity();  // the whole rig turned (e.g. to Z up)
};

// The demo skeleton changed as `k` says, as a character (no mesh). Its rest
// rotations hold the A-pose, so its rest differs from the demo's T.
inline Character known_character(const Skeleton& demo, const KnownRig& k) {
  Character c;
  c.path = "known-rig";
  c.name = "known-rig";
  c.skeleton = demo;
  const int J = demo.joint_count();
  c.rest_rotations.assign(J, Eigen::Quaternionf::Identity());
  for (int j = 0; j < J; ++j) {
    Joint& jt = c.skeleton.joints[j];
    jt.name = mixamo_name(jt.name);
    jt.offset *= k.scale;
    jt.end_site *= k.scale;
    if (jt.parent < 0) {
      jt.offset = k.world * (jt.offset + k.root_shift);
      c.rest_rotations[j] = k.world;
    }
    // Upper arms down by the A-pose's angle: about the forward axis (+Z),
    // left arm (+X) clockwise seen from the front.
    const std::string& n = demo.joints[j].name;
    if (n == "UpperArm_L")
      c.rest_rotations[j] = Eigen::Quaternionf(
          Eigen::AngleAxisf(-k.a_pose_degrees * float(M_PI) / 180, Eigen::Vector3f::UnitZ()));
    if (n == "UpperArm_R")
      c.rest_rotations[j] = Eigen::Quaternionf(
          Eigen::AngleAxisf(k.a_pose_degrees * float(M_PI) / 180, Eigen::Vector3f::UnitZ()));
  }
  c.joint_nodes.assign(J, -1);
  Motion rest = rest_motion(c);
  std::vector<Eigen::Vector3f> pos;
  std::vector<Eigen::Quaternionf> rot;
  forward_kinematics(rest, 0, pos, &rot);
  for (int j = 0; j < J; ++j) {
    Eigen::Matrix4f w = Eigen::Matrix4f::Identity();
    w.block<3, 3>(0, 0) = rot[j].toRotationMatrix();
    w.block<3, 1>(0, 3) = pos[j];
    c.inverse_bind.push_back(w.inverse());
  }
  return c;
}

}  // namespace saae::test
