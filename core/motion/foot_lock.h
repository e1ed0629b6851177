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
#include <optional>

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
// current bend direction to keep the knee where it was). The knee is
// unbent about its own hinge and bent again in the pole's plane, so a knee
// bent the other way (a leg past straight) comes round by a swing of the
// thigh, not a half turn of the leg about its axis; where the pole lies on
// the knee's own side of its plane, the knee turns about its hinge only. A
// target out of reach gives a straight leg pointing at it; one too close
// (nearer the hip than the two bones' length difference) the most folded leg. A pole along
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
  // The standard deviation, in seconds, of the Gaussian that low-passes each
  // leg's hip-to-ankle distance, and with it the knee's bend, before the
  // solve. A generated knee's bend jitters; in the raw clip that jitter
  // moves the ankle, and once the ankle is held or its track smoothed it
  // would move the knee instead, swinging the thigh to make up each flicker
  // (measured, it doubled the knee's jerk). The lift that keeps the feet
  // above the ground is smoothed over the same deviation, so a foot that
  // swings down past the floor meets it without a kink in its speed.
  // 0: the bend is left as it comes, and the lift is frame by frame.
  float bend_smooth_seconds = 0.05f;
  // The standard deviation, in seconds, of the Gaussian that low-passes the
  // direction each knee bends towards, its offset across the hip-ankle line.
  // A generated knee near straight points anywhere, and flips behind the leg
  // as it passes straight; where the lock bends such a leg, the pole decides
  // which way the knee goes. 0: each frame's own offset (and where the leg
  // is straight, the way the toes point).
  float pole_smooth_seconds = 0.1f;
  // How many times the jerk guard may low-pass a leg's correction further
  // (half a frame of sigma more each time) to keep the leg's jerk no higher
  // than the raw leg's; 0: no guard.
  int jerk_guard_steps = 4;
  // The window, in seconds, over which a body must touch the ground somewhere
  // not to be lowered onto it: a body whose feet all stay off the ground for
  // longer (a jump's flight is well under a second) floats, and comes down
  // before its feet are locked. 0: the body is never moved.
  float settle_seconds = 1.0f;
  // How far above the ground a floating body is left, as a fraction of the
  // contacts' entering height (contact_thresholds): where its feet stay e
  // off the ground it comes down by e - k height tanh(e / (k height)) for
  // k = settle_leave, so a small hover is left almost as it is and a float
  // ends within k height of the ground. A standing body's straight legs
  // cannot be stretched down by the IK, so what the settling leaves is what
  // the clip shows: half the height left the stands of a demo model 1.5 to
  // 4 cm up, over the hover metric's contact height (2.2 cm on that body);
  // a quarter brings most of them under it (README's Measured section).
  float settle_leave = 0.25f;
  // A contact longer than glide_seconds is let go once the toe has drifted
  // hold_reach leg lengths from the spot it is held at, and the foot is
  // planted again after a step of step_seconds that lifts it by step_lift
  // leg lengths: without this a foot standing while the body glides would be
  // held until the leg points far behind. The plants of a walk or a run are
  // shorter and never cut. hold_reach 0: every contact is held whole. Such a
  // step shifts a standing body's stance rather than walks, and takes longer
  // than a walk's swing (0.4 s): at 0.4 s the knee's quick bend was the
  // largest acceleration of a slow stand (README's Measured section).
  float glide_seconds = 1.0f;
  float hold_reach = 0.3f;
  float step_seconds = 0.6f;
  float step_lift = 0.03f;
  // Where the floor of the clip's world is (the height the training clips
  // stand at: FeatureRig::floor). When set, the locked clip is moved up or
  // down as a whole, by the joint that carries the body, so that the ground
  // the lock held its feet on, and kept them above, is the floor: the lock's
  // choices, and so its feet's slide and jerk, are those of the clip where
  // it was, and no ankle or toe goes under the floor. A model's clip stands
  // wherever its decoder put the body's height and its legs: the demo's
  // default models stood 4 to 15 cm under their floor, and an exported clip
  // sank into a scene's (README, Measured). Its ground, not the height it
  // stands at (standing_height, a lower quartile), is what comes to the
  // floor: moved by that height, the lowest 5% of its toes' frames were 1 to
  // 4 cm under the floor. Detected against the floor as its ground instead,
  // a dataset-2 model's windows slid 4.80 units/s against 2.97. Unset, or
  // with `contacts.ground` given: the clip stays at its height.
  std::optional<float> floor;
};

struct FootLockStats {
  int legs = 0;           // legs found and locked
  int contacts = 0;       // contact runs locked, over all legs
  int locked_frames = 0;  // leg-frames fully locked (in a contact)
  int lifted_frames = 0;  // leg-frames whose foot was under the ground and raised to it
  int unreachable = 0;    // leg-frames whose target was out of the leg's reach
  int smoothed_legs = 0;  // legs whose correction the jerk guard low-passed further
  int steps = 0;           // steps cut out of gliding contacts (glide_seconds, hold_reach)
  int lowered_frames = 0;  // frames on which the floating body was lowered (settle_seconds)
  float ground = 0;        // the height the feet were held on and kept above (the floor, if set)
};

// The clip with its feet locked. First, where the body floats (no toe comes
// near the ground within settle_seconds around a frame), it is lowered onto
// the ground by moving the joint that carries it (the pelvis, or the joint
// nearest the root above it whose translation moves), smoothly and never so
// far that a foot would go under the ground: a generated clip that crouches
// at a standing height for a few seconds would otherwise stay in the air,
// since the lock only holds feet that are near the ground. Then for each leg
// (find_legs) the toe follows its low-passed track (find_contacts' `smooth`,
// a gentle Gaussian that takes out generated feet's frame-to-frame jitter)
// plus a correction. A contact longer than glide_seconds whose foot drifts
// is cut into several, a step apart (hold_reach), and a foot due to step
// waits while another is in the air of its own step. In each contact the toe
// holds one spot on the ground: where its smooth track is slowest, at the
// ground's height (a generated foot often hovers over the floor as it
// stands). The foot keeps its own turn, so it still rolls from heel to toe
// while the toe stays put. Out of a contact the correction rides a cubic
// Hermite curve whose slope cancels the foot's velocity at the contact's
// end, so the toe's position and velocity are continuous: a swing of up to
// two blends carries the whole horizontal correction from one plant to the
// next, a longer one fades it out over one blend after a contact and in over
// one before the next; the correction down onto the ground fades within a
// blend (or half the swing), so the swing keeps its clearance. The hip and
// knee are solved with two_bone_ik towards the knee's low-passed bend
// direction (pole_smooth_seconds), and the ankle's local rotation is set so
// that the foot's world rotation is the raw one; the leg's bend is low-passed first
// (bend_smooth_seconds), so the knee does not take up the jitter the ankle no longer has. Past the
// settling's move of the body, only the local rotations of
// hips, knees and ankles change: the skeleton, translations, root, upper
// body and toes' local rotations are kept. Every frame's ankle and toe are
// kept above the ground (unless keep_above_ground is off). The world is Y
// up. Without legs (or frames) the input comes back unchanged.
//
// Removing a slide means making it up in the swing, which raises the jerk;
// the low-pass takes out more than that on most generated clips, and where
// it does not, the jerk guard (jerk_guard_steps) low-passes that leg's
// correction further until the leg is no jerkier than it came in (measured
// in README's Measured section).
Motion foot_lock(const Motion& in, const FootLockOptions& options = {},
                 FootLockStats* stats = nullptr);

}  // namespace saae
