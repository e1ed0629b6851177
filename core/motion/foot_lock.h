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
  // Length of the blend out of and into each lock, in seconds (9 frames at
  // 30 fps). A swing between two contacts no longer than two blends is
  // blended across whole; a longer one fades out after the first contact
  // and in before the next, and keeps the raw leg between.
  float blend_seconds = 0.3f;
  // Whether the ankle and the toe are kept above the ground on every frame,
  // in contact or not.
  bool keep_above_ground = true;
  // How many times the jerk guard may low-pass a leg's correction further
  // (half a frame of sigma more each time) to keep the leg's jerk no higher
  // than the raw leg's; 0: no guard.
  int jerk_guard_steps = 4;
};

struct FootLockStats {
  int legs = 0;           // legs found and locked
  int contacts = 0;       // contact runs locked, over all legs
  int locked_frames = 0;  // leg-frames fully locked (in a contact)
  int lifted_frames = 0;  // leg-frames whose foot was under the ground and raised to it
  int unreachable = 0;    // leg-frames whose target was out of the leg's reach
  int smoothed_legs = 0;  // legs whose correction the jerk guard low-passed further
};

// The clip with its feet locked. For each leg (find_legs) the toe follows
// its low-passed track (find_contacts' `smooth`, a gentle Gaussian that
// takes out generated feet's frame-to-frame jitter) plus a correction. In
// each contact run the toe holds one spot on the ground: the mean of its
// smooth track over the run, at the ground's height (a generated foot often
// hovers over the floor as it stands). The foot keeps its own turn, so it
// still rolls from heel to toe while the toe stays put. Out of a contact the
// correction rides a cubic Hermite curve whose slope cancels the foot's
// velocity at the contact's end, so the toe's position and velocity are
// continuous: a swing of up to two blends carries the whole horizontal
// correction from one plant to the next, a longer one fades it out over one
// blend after a contact and in over one before the next; the correction
// down onto the ground fades within a blend (or half the swing), so the
// swing keeps its clearance. The hip and knee are solved with two_bone_ik
// keeping the knee's bend direction, and the ankle's local rotation is set
// so that the foot's world rotation is the raw one. Only the local
// rotations of hips, knees and ankles change: the skeleton, translations,
// root, upper body and toes' local rotations are kept. Every frame's ankle
// and toe are kept above the ground (unless keep_above_ground is off). The
// world is Y up. Without legs (or frames) the input comes back unchanged.
//
// Removing a slide means making it up in the swing, which raises the jerk;
// the low-pass takes out more than that on most generated clips, and where
// it does not, the jerk guard (jerk_guard_steps) low-passes that leg's
// correction further until the leg is no jerkier than it came in (measured
// in README's Measured section).
Motion foot_lock(const Motion& in, const FootLockOptions& options = {},
                 FootLockStats* stats = nullptr);

}  // namespace saae
