// core/motion/kinematics.h: forward kinematics and Euler-angle conversions.
//
// World transforms are composed parent-first: world_rot[j] = world_rot[p] *
// local_rot[j] and world_pos[j] = world_pos[p] + world_rot[p] * local_t[j].
// BVH Euler angles are in degrees and compose in channel order, intrinsic:
// "Zrotation Xrotation Yrotation" means R = Rz * Rx * Ry.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "core/motion/motion.h"

namespace saae {

// World positions (and optionally rotations) of every joint at frame f.
void forward_kinematics(const Motion& motion, int frame, std::vector<Eigen::Vector3f>& world_pos,
                        std::vector<Eigen::Quaternionf>* world_rot = nullptr);

// World positions of every joint on every frame, frame-major (frames * joints).
std::vector<Eigen::Vector3f> world_positions(const Motion& motion);

// World position of each joint's End Site at frame f (only joints that have
// one; others get their own position), given FK results of that frame.
Eigen::Vector3f end_site_position(const Motion& motion, int joint,
                                  const std::vector<Eigen::Vector3f>& world_pos,
                                  const std::vector<Eigen::Quaternionf>& world_rot);

// Quaternion from three Euler angles in degrees applied in `order` (axis
// indices 0=X, 1=Y, 2=Z, as listed in the channels), and back. The inverse
// returns angles in degrees such that euler_to_quat(quat_to_euler(q)) == +-q.
Eigen::Quaternionf euler_to_quat(const std::array<float, 3>& degrees, const std::array<int, 3>& order);
std::array<float, 3> quat_to_euler(const Eigen::Quaternionf& q, const std::array<int, 3>& order);

// Bounding box of all joint positions over all frames.
void motion_bounds(const Motion& motion, Eigen::Vector3f& lo, Eigen::Vector3f& hi);

}  // namespace saae
