// core/motion/foot_lock.h: pins generated feet to the ground while they stand.
//
// A clip out of the model slides its feet: the stance foot drifts while it
// should stay planted. foot_lock finds each foot's contacts
// (core/motion/foot_contacts.h), holds the foot still during each, and bends
// the leg to it with an analytic two-bone IK that keeps the knee pointing
// where it pointed, as MotionBuilder's feet stabilisation, DeepMotion's foot
// locking and the IK foot locking of Daniel Holden's Motion-Matching demo do.
// The IK lives here rather than in its own header since it serves this pass
// alone, and core/motion has room for only so many files.
//
//   1. two_bone_ik: the analytic hip-knee-ankle solve.
//   2. foot_lock: the pass over a clip, its options and statistics.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/motion/foot_contacts.h"
#include "core/motion/motion.h"

namespace saae {

// 1. Two-bone IK ---------------------------------------------------------------

// The answer of two_bone_ik. Both rotations are world-space deltas that
// pre-multiply the joints' world rotations: new_world(hip) = hip *
// old_world(hip) and new_world(knee) = knee * old_world(knee); the knee's
// delta already includes the hip's, so the shin need not be composed by hand.
struct TwoBoneIk {
  Eigen::Quaternionf hip = Eigen::Quaternionf::Identity();
  Eigen::Quaternionf knee = Eigen::Quaternionf::Identity();
  Eigen::Vector3f knee_position = Eigen::Vector3f::Zero();   // where the knee ends up
  Eigen::Vector3f ankle_position = Eigen::Vector3f::Zero();  // where the ankle ends up
  bool reached = false;  // whether the ankle is on the target (within float rounding)
};

// Turns the hip and the knee (world positions hip, knee, ankle) so that the
// ankle reaches `target`, the bone lengths are kept, and the knee bends
// towards `pole` in the plane of the hip, the target and the pole (pass the
// current bend direction to keep the knee where it was). A target out of
// reach gives a straight leg pointing at it; one too close (nearer the hip
// than the two bones' length difference) the most folded leg. A pole along
// the hip-target line, zero-length bones or a target on the hip give a
// valid, if arbitrary, answer: never NaN.
TwoBoneIk two_bone_ik(const Eigen::Vector3f& hip, const Eigen::Vector3f& knee,
                      const Eigen::Vector3f& ankle, const Eigen::Vector3f& target,
                      const Eigen::Vector3f& pole);

// 2. Foot lock -------------------------------------------------------------------

struct FootLockOptions {
  // How contacts are found; they are judged on each leg's toe (its foot end
  // joint), and `contacts.ground` is also the floor no foot may go under.
  ContactOptions contacts;
  // Length of the blend into and out of each lock, in seconds (5 frames at
  // 30 fps); shortened to half of the gap when two contacts are closer, so
  // blends never overlap.
  float blend_seconds = 0.15f;
  // Whether the ankle and the toe are kept above the ground on every frame,
  // in contact or not.
  bool keep_above_ground = true;
};

struct FootLockStats {
  int legs = 0;           // legs found and locked
  int contacts = 0;       // contact runs locked, over all legs
  int locked_frames = 0;  // leg-frames fully locked (in a contact)
  int lifted_frames = 0;  // leg-frames whose foot was under the ground and raised to it
  int unreachable = 0;    // leg-frames whose target was out of the leg's reach
};

// The clip with its feet locked. For each leg (find_legs) and contact run,
// the foot holds one world position (the ankle's mean over the run, raised
// so neither ankle nor toe is under the ground) and one world orientation
// (the ankle's at the run's middle frame, so the toe stays put too). Around
// the run, over blend_seconds, the correction that the lock made on its
// first (last) frame fades in (out) with quintic smootherstep weights, on
// top of the raw foot's own motion (offset lerped, turn slerped): nothing
// pops, and a foot that did not slide is left where it was. The hip and
// knee are solved with two_bone_ik keeping the knee's bend direction, and
// the ankle's local rotation is set so that the foot's world rotation is the
// target one. Only the local rotations of hips, knees and ankles change: the
// skeleton, translations, root, upper body and toes' local rotations are
// kept, and a frame with nothing to do is left bit for bit. The world is Y
// up. Without legs (or frames) the input comes back unchanged.
//
// The slide a lock removes is made up in the swing, so the jerk rises over
// the sliding input's: on a test walk sliding 30% of its speed, to that of
// the same walk without any slide (1.6x the input's).
Motion foot_lock(const Motion& in, const FootLockOptions& options = {},
                 FootLockStats* stats = nullptr);

}  // namespace saae
