// core/retarget/retarget.h: a motion on one skeleton, played on another.
//
// For each pair of the joint map (core/retarget/joint_map.h), the source
// bone's turn away from its own rest pose, in world space, is carried onto
// the target bone's rest, after the target's rest has been turned to point
// its bones the way the source's rest points them. So a T-pose source
// drives an A-pose target as it should: at the source's rest the target
// stands in the source's T; where the source hangs its arms, the target's
// hang too, not 27 degrees further. Unmapped target joints keep their rest
// (twist, fingers only one rig has, helper bones). The two rigs' worlds are
// related by their rest frames (up, left, forward), so a Z-up rig drives a
// Y-up one, and a rig facing -Z one facing +Z.
//
// The hips' travel is scaled by the ratio of the two rigs' leg lengths, so
// a shorter character takes shorter strides at the same cadence instead of
// sliding, and its height over the floor by the same ratio, measured from
// each rig's floor (the source clip's standing toe height, the target's
// rest toes). Then the target's feet are planted again with the foot lock
// (core/motion/foot_lock.h), and no foot goes under its floor: not its
// joints, and on a character with a mesh not its soles (keep_soles_above).
// Units and up axes stay each file's own.
//
//   1. Options and report.
//   2. retarget.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/character/character.h"
#include "core/motion/foot_lock.h"
#include "core/motion/motion.h"
#include "core/retarget/joint_map.h"

namespace saae {

// 1. Options ---------------------------------------------------------------------

// Where the horizontal travel goes. Keep: on the hips, as the source has it.
// InPlace: off the hips, onto the rig's root joint where it has one above
// the hips (engines' "root motion": the root carries the travel, the hips
// sway about it), else dropped (the clip stays on the spot).
enum class RootMotion { Keep, InPlace };

struct RetargetOptions {
  std::optional<JointMap> map;  // unset: match_joints finds one
  RootMotion root_motion = RootMotion::Keep;
  bool lock_feet = true;     // plant the target's feet again
  bool scale_travel = true;  // scale the hips' travel by the legs' ratio
};

struct RetargetReport {
  JointMap map;
  Body source_body, target_body;
  float travel_scale = 1.0f;  // target leg length / source leg length
  FootLockStats feet;
  bool feet_locked = false;
  int mesh_lifted_frames =
      0;  // frames on which the body was raised to keep the mesh's soles on the floor
};

// A source rig: its skeleton's rest rotations (identity for BVH and for the
// model's own skeleton).
struct RestPose {
  std::vector<Eigen::Quaternionf> rotations;
};
RestPose identity_rest(const Skeleton& skeleton);

// 2. Retargeting ---------------------------------------------------------------------

// The foot lock plants the feet's joints; a mesh's soles reach further (a
// heel under a rolling foot). For a character with a mesh, the body (its
// hips) is raised, smoothly, on the frames where the lowest vertex of a
// foot would go under the floor its soles stand on at rest. Returns the
// frames raised. `body` is find_body's reading of the character.
int keep_soles_above(Motion& motion, const Character& character, const Body& body);

// `source` (a motion on a skeleton standing in `source_rest`) onto
// target.skeleton: a Motion with the target's skeleton and the source's
// frames and rate. Throws saae::Error where either rig has no body
// find_body can read, or the map names joints the skeletons do not have.
Motion retarget(const Motion& source, const RestPose& source_rest, const Character& target,
                const RetargetOptions& options = {}, RetargetReport* report = nullptr);
// The same for a source whose rest pose is its offsets with no rotation
// (BVH, and every clip out of a model).
Motion retarget(const Motion& source, const Character& target, const RetargetOptions& options = {},
                RetargetReport* report = nullptr);

}  // namespace saae
