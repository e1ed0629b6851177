// core/data/features.h: per-frame feature vectors of a motion, and back.
//
// A frame x_t (dimension D = 6 J + 4) is what the model sees, as defined in
// ../shared/design/saae-model.md:
//
//   [ rot6d(joint 0) .. rot6d(joint J-1) | vx vz | height | yaw_velocity ]
//     6 J floats, joint order              2      1        1
//
// rot6d is the first two columns of the rotation matrix (Zhou et al. 2019),
// column 0 then column 1. Every joint contributes its LOCAL rotation, except
// the trajectory joint, whose WORLD rotation with its heading (yaw about +Y)
// removed is stored instead, so that the features do not depend on where the
// actor faces. The trajectory block follows: the trajectory joint's planar
// velocity (world x, z per frame, rotated into its own heading frame), its
// world height, and the change of its heading per frame in radians, wrapped
// to (-pi, pi].
//
// The trajectory joint is the first joint (in skeleton order) whose local
// translation varies over the frames, or joint 0 if none does. This matters
// for Bandai Namco files, whose joint_Root stays at the origin while its
// child Hips carries the motion. Joints above the trajectory joint keep their
// local rotations; their translations are constant and are kept in a
// FeatureRig with every other joint's constant translation, so that the
// inverse can recompose the world transform of the trajectory joint's parent.
//
// Heading: yaw of the trajectory joint's local +Z axis projected on the ground
// plane, theta = atan2(z.x, z.z) for z = R_world * (0,0,1). For the usual
// mocap rigs (Bandai's Hips, the demo corpus, CMU) local +Z is the facing
// direction and stays nearly horizontal. When it is within about 6 degrees of
// vertical (projected length < 0.1) the heading is taken from the local +X
// axis instead, theta = atan2(-x.z, x.x), which is then nearly horizontal;
// both formulas agree for a pure yaw rotation.
//
// Velocities are backward differences: frame t holds p_t - p_{t-1} and
// theta_t - theta_{t-1}; frame 0 repeats frame 1 (zero for a one-frame clip),
// so frame t depends only on frames <= t. The inverse integrates them from a
// TrajectoryStart (the first frame's ground position and heading), so that
// features_to_motion(motion_to_features(m), rig, trajectory_start(m)) rebuilds
// m's joint world positions: the round-trip tests hold it to 1e-4 of the
// skeleton's height (about 0.02 cm on a 170 cm actor).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <vector>

#include "core/motion/motion.h"

namespace saae {

// (frames, D) features, row-major so that frames t..t+T-1 of a clip are one
// contiguous block of T*D floats (a window is a pointer, not a copy).
using FeatureMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Where each block sits in a feature vector.
struct FeatureLayout {
  int joints = 0;            // J
  int dim = 0;               // D = 6 J + 4
  int trajectory_joint = 0;  // the joint whose motion the trajectory block describes
  int rotation_offset = 0;   // 6 J rotation floats start here; joint j at rotation_offset + 6 j
  int velocity_offset = 0;   // vx, vz (heading frame, units per frame)
  int height_offset = 0;     // world Y of the trajectory joint
  int yaw_velocity_offset = 0;  // radians per frame, in (-pi, pi]
  int rotation(int joint) const { return rotation_offset + 6 * joint; }
};

FeatureLayout make_feature_layout(int joints, int trajectory_joint);

// Everything features_to_motion needs besides the features: the skeleton,
// the layout, and each joint's constant local translation (for the
// trajectory joint, only its value on the first frame, unused by the inverse).
struct FeatureRig {
  Skeleton skeleton;
  FeatureLayout layout;
  std::vector<Eigen::Vector3f> translations;  // (J) local translations
  float frame_time = 1.0f / 30.0f;
  // The height of the floor the clips stand on: the median over a
  // dataset's clips of the height each stands at (standing_height in
  // core/motion/foot_contacts.h). Unset for a skeleton without legs, and in
  // model files older than it.
  std::optional<float> floor;
};

// Where the trajectory starts on the ground: world x, z of the trajectory
// joint on frame 0 and its heading (radians). Default: origin, heading 0.
struct TrajectoryStart {
  float x = 0.0f;
  float z = 0.0f;
  float heading = 0.0f;
};

// The first joint whose translation changes by more than `tolerance` (in
// the motion's units) between frame 0 and any other frame; 0 if none does.
int find_trajectory_joint(const Motion& motion, float tolerance = 1e-3f);

// Per-joint flags: does the joint's translation vary over the frames? Used
// by datasets to choose one trajectory joint for all clips.
std::vector<bool> varying_translations(const Motion& motion, float tolerance = 1e-3f);

// Heading (yaw about +Y, radians in (-pi, pi]) of a world rotation, as
// described above.
float heading_of(const Eigen::Quaternionf& world_rotation);

// 6-D rotation representation and its inverse (Gram-Schmidt on the two
// columns, third column = cross product), valid for any non-degenerate input.
std::array<float, 6> rotation_to_6d(const Eigen::Quaternionf& q);
Eigen::Quaternionf rotation_from_6d(const float* six);

// The rig of a motion: its skeleton, the layout for `trajectory_joint`, and
// the translations of frame 0.
FeatureRig make_feature_rig(const Motion& motion, int trajectory_joint);

// (motion.frames, 6 J + 4) features with the given trajectory joint.
FeatureMatrix motion_to_features(const Motion& motion, int trajectory_joint);

TrajectoryStart trajectory_start(const Motion& motion, int trajectory_joint);

// Rebuild a motion from (frames, D) features. `features` points at
// frames * rig.layout.dim floats (row-major); the ground trajectory is
// integrated from `start`. Throws saae::Error if the rig does not match D.
Motion features_to_motion(const float* features, int frames, const FeatureRig& rig,
                          const TrajectoryStart& start = {});
Motion features_to_motion(const FeatureMatrix& features, const FeatureRig& rig,
                          const TrajectoryStart& start = {});

}  // namespace saae
