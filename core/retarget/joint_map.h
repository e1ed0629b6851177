// core/retarget/joint_map.h: which joint of one skeleton drives which joint
// of another.
//
// Retargeting needs to know that Bandai's `UpperLeg_L`, Mixamo's
// `mixamorig:LeftUpLeg`, Unreal's `thigh_l`, Daz's `lThigh` and CesiumMan's
// `leg_joint_L_1` are one bone. A rig is first read as a body: the hips
// (where the legs branch off), two legs, the spine up to the head, and two
// arms, found from the hierarchy and the rest pose alone (the legs are the
// two mirrored branches that hang lowest; the spine ends in the joint
// highest above them; the arms are the two largest branches off it). The
// names then say which joint of a chain is which bone (case, namespaces
// such as `mixamorig:`, side markers Left/L/.l/_l and a leading l as in
// `lThigh`, and synonyms: thigh/upleg/upperleg, calf/shin/leg/lowerleg,
// foot/ankle, toe/ball, upperarm/arm/shldr, forearm/lowerarm, hand/wrist,
// pelvis/hip/hips, spine/abdomen/chest). Where a chain's names say nothing,
// or contradict one another, its joints are placed by geometry: the knee at
// half the leg's height, the ankle near the ground. Sides come from the
// names, else from the rest pose (left is up x forward, forward the way the
// toes point).
//
// Two skeletons are matched role by role: each body role (hips, spine_1..,
// chest, neck, head, clavicle, upper arm, forearm, hand, thigh, calf, foot,
// toe per side, and fingers by name where both rigs have them) present on
// both sides makes one pair. Spines of different lengths are matched end to
// end (first with first, chest with chest) and in proportion between. Twist
// and helper joints are left out. The map is kept as JSON so that a user
// can correct one and reuse it:
//
//   {"format": "saae-joint-map", "version": 1,
//    "pairs": [{"role": "thigh.l", "source": "UpperLeg_L", "target": "thigh.l"}, ...]}
//
//   1. The body of one rig: find_body.
//   2. The map between two rigs: JointMap, match_joints.
//   3. The map's file: to_json, parse_joint_map, load/save.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <string_view>
#include <vector>

#include "core/motion/skeleton.h"

namespace saae {

// 1. The body of one rig ----------------------------------------------------------

// One side's limbs; -1 where the rig has no such joint.
struct BodySide {
  int clavicle = -1, upper_arm = -1, forearm = -1, hand = -1;
  int thigh = -1, calf = -1, foot = -1, toe = -1;
};

struct Body {
  int hips = -1;
  std::vector<int>
      spine;  // from above the hips up to the chest (the joint the arms hang from), in order
  int neck = -1, head = -1;
  BodySide left, right;
  // The rest pose's frame: unit up (from the feet to the hips), left and
  // forward (left x up), in the rig's own world.
  Eigen::Vector3f up = Eigen::Vector3f::UnitY();
  Eigen::Vector3f left_axis = Eigen::Vector3f::UnitX();
  Eigen::Vector3f forward = Eigen::Vector3f::UnitZ();
  float leg_length =
      0;  // thigh to ankle plus ankle to ground, averaged over the legs, in the rig's units
  float floor = 0;                 // the lowest foot joint's height along `up` at rest
  std::vector<std::string> notes;  // how each part was found, where names did not say
};

// Reads the body of a skeleton in the given rest pose (local rotations per
// joint; identity for a BVH). Throws saae::Error (naming `what`, e.g. the
// file) when no hips with two legs can be found.
Body find_body(const Skeleton& skeleton, const std::vector<Eigen::Quaternionf>& rest_rotations,
               const std::string& what);

// The side (+1 left, -1 right, 0 none) and bone role a joint's name gives,
// e.g. "mixamorig:LeftUpLeg" -> (+1, "thigh"), "lThigh" -> (+1, "thigh"),
// "spine_02" -> (0, "spine"); role "" where the name says nothing; fingers
// as "thumb1".."pinky3", twist and end joints as "twist" and "end".
struct NameRole {
  int side = 0;
  std::string role;
};
NameRole role_of_name(const std::string& name);

// 2. The map between two rigs --------------------------------------------------------

struct JointPair {
  std::string role;  // e.g. "thigh.l", "spine_2", "thumb1.r"
  int source = -1, target = -1;
};

struct JointMap {
  std::vector<JointPair> pairs;
  // The target joint driven by source joint j, or -1; and the reverse.
  int target_of(int source) const;
  int source_of(int target) const;
};

// The automatic map from source to target.
JointMap match_joints(const Skeleton& source, const Body& source_body, const Skeleton& target,
                      const Body& target_body);

// 3. The map's file -----------------------------------------------------------------

std::string joint_map_json(const JointMap& map, const Skeleton& source, const Skeleton& target);
// Parses a map file's text: every name must be a joint of its skeleton and
// no target joint may be driven twice; errors name `file` and the entry.
JointMap parse_joint_map(std::string_view text, const std::string& file, const Skeleton& source,
                         const Skeleton& target);
JointMap load_joint_map(const std::string& path, const Skeleton& source, const Skeleton& target);
void save_joint_map(const std::string& path, const JointMap& map, const Skeleton& source,
                    const Skeleton& target);

}  // namespace saae
