// core/motion/motion.h: a skeleton animated over frames.
//
// A Motion stores, per frame and joint, the joint's local rotation as a unit
// quaternion and its local translation. The translation of a joint without
// position channels is its OFFSET on every frame; a joint with position
// channels (the root, and non-root joints in some exporters) takes the channel
// values instead, as Blender and assimp read them. Arrays are frame-major:
// element (f, j) is at f * joint_count + j.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "core/motion/skeleton.h"

namespace saae {

// The most frame-joint samples (frames * joints) a reader builds a Motion
// of: 2^24, about 470 MB, e.g. an hour at 60 fps of a 70-joint rig. Readers
// check it before they allocate, so that a few bytes claiming billions of
// frames (BVH) or a key at time 1e9 (glTF) are refused instead of
// exhausting memory.
inline constexpr long long kMaxMotionSamples = 1ll << 24;

struct Motion {
  Skeleton skeleton;
  float frame_time = 1.0f / 30.0f;  // seconds per frame
  int frames = 0;
  std::vector<Eigen::Quaternionf> rotations;  // (frames, joints) local rotations
  std::vector<Eigen::Vector3f> translations;  // (frames, joints) local translations

  int joint_count() const { return skeleton.joint_count(); }
  Eigen::Quaternionf& rotation(int f, int j) { return rotations[f * joint_count() + j]; }
  const Eigen::Quaternionf& rotation(int f, int j) const { return rotations[f * joint_count() + j]; }
  Eigen::Vector3f& translation(int f, int j) { return translations[f * joint_count() + j]; }
  const Eigen::Vector3f& translation(int f, int j) const {
    return translations[f * joint_count() + j];
  }
  float fps() const { return frame_time > 0 ? 1.0f / frame_time : 0.0f; }
  float duration() const { return frames * frame_time; }
};

// A motion of `frames` frames in the rest pose (identity rotations, offsets as
// translations).
Motion make_rest_motion(const Skeleton& skeleton, int frames, float frame_time);

// Frames [first, first + count) of `motion`, same skeleton and rate. The
// range must lie inside the motion.
Motion motion_frames(const Motion& motion, int first, int count);

}  // namespace saae
