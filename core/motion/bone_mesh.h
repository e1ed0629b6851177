// core/motion/bone_mesh.h: a body mesh of one octahedral "bone" per bone of a
// skeleton, rigidly skinned, for exports that viewers should show as a figure.
//
// Each bone (parent joint -> child joint, or joint -> End Site) becomes the
// diamond Blender draws for bones: a point at each end and a square waist a
// fifth of the way along, one tenth of the bone's length wide. Faces have
// their own vertices so flat normals shade crisply. A bone moves with the
// joint it hangs from, so every vertex has one joint at weight 1: this is
// exact for a rigid skeleton and needs no weight painting.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "core/motion/skeleton.h"

namespace saae {

struct BoneMesh {
  std::vector<Eigen::Vector3f> positions;      // bind (rest) pose, in the scaled units
  std::vector<Eigen::Vector3f> normals;        // unit, per face
  std::vector<std::array<std::uint16_t, 4>> joints;  // the driving joint, then zeros
  std::vector<std::array<float, 4>> weights;   // (1, 0, 0, 0)
  std::vector<std::uint32_t> indices;          // triangles, counter-clockwise seen from outside
};

// Rest world positions of every joint (identity rotations, offsets), times `scale`.
std::vector<Eigen::Vector3f> rest_world_positions(const Skeleton& skeleton, float scale);

// The mesh in the rest pose scaled by `scale`; `extent` is the body's size
// in source units (skeleton_extent). Bones shorter than a thousandth of it
// (coincident joints, zero End Sites) are left out, and so is a bone from
// the root longer than half of it: that is a BVH root left on the ground far
// from the hips (the Bandai-Namco clips' joint_Root), no part of the body.
BoneMesh make_bone_mesh(const Skeleton& skeleton, float scale, float extent);

}  // namespace saae
