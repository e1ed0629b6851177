// core/motion/foot_contacts.h: the feet and legs of a skeleton, and the
// frames on which each foot stands on the ground.
//
// Contacts are what a foot-locking pass (core/motion/foot_lock.h) pins down
// and what the foot-skating metric (core/eval/metrics.h) measures, so both
// find the feet with the same rule. The world is Y up, as everywhere in the
// project. Every threshold is a fraction of the skeleton's leg length and
// speeds are in units per second, so the defaults work in centimetres or
// metres, for a child or an adult, and at any frame rate.
#pragma once

#include <optional>
#include <vector>

#include "core/motion/motion.h"

namespace saae {

// Joints used as feet: the leaves whose names have Toe/Foot/Ankle (the ends
// of foot chains, so toes rather than ankles); else the joints named
// Foot/Ankle; else, with no names to go by, the two leaves lowest in the
// rest pose.
std::vector<int> foot_joints(const Skeleton& skeleton);

// One leg as the two-bone IK of a foot lock sees it. The toe is the foot's
// end joint (the one foot_joints returns); on a rig without toes it is the
// ankle itself.
struct Leg {
  int hip = -1;  // the upper leg: the joint the thigh hangs from
  int knee = -1;
  int ankle = -1;
  int toe = -1;  // == ankle when the foot has no joint below the ankle
};

// The legs of the feet of foot_joints, found by walking parents up from each
// foot's end joint: the ankle is the first joint above it named Foot/Ankle
// (the end joint itself when it is named so and not a toe), else its parent;
// the knee is the ankle's parent and the hip the knee's. A leg whose hip
// would be the root, or whose chain runs out of parents, is left out, since
// locking it would move the whole body; so is a second foot on an ankle
// already taken.
std::vector<Leg> find_legs(const Skeleton& skeleton);

// How contacts are decided. Generated feet jitter from frame to frame, so
// each foot's world trajectory is first low-passed (a Gaussian of
// `smooth_seconds`), and height and speed are judged on the smooth track: a
// planted foot that shakes by a few millimetres a frame would otherwise read
// as moving at tens of centimetres a second and its plant break apart. A foot
// enters contact when its height above the ground is under `height` and its
// horizontal speed under `speed`, and leaves it only when one of them exceeds
// exit_factor times its threshold (hysteresis, so a foot at the threshold
// does not flicker). Gaps of at most `max_gap_seconds` between two contacts
// are then filled (a jittery plant is one plant) and contacts shorter than
// `min_seconds` dropped (a foot grazing the ground in a swing is not a step).
// The defaults are fractions of the leg's length (leg_length), so they hold
// in any unit and for any body size, and times are in seconds, so they hold
// at any frame rate.
struct ContactOptions {
  float height = -1;         // skeleton units; <= 0: 4% of the leg's length (3.6 cm on a 90 cm leg)
  float speed = -1;          // units per second; <= 0: one leg length per second
  float exit_factor = 1.5f;  // exit thresholds = enter thresholds * this (>= 1)
  float min_seconds = 0.1f;  // shorter contacts are dropped (3 frames at 30 fps)
  float max_gap_seconds = 0.1f;  // shorter gaps are filled (3 frames at 30 fps)
  float smooth_seconds = 0.05f;  // the low-pass's standard deviation; 0: judge the raw track
  std::optional<float> ground;  // ground height; unset: the lowest smoothed foot height of the clip
};

// The height and horizontal speed under which a foot enters contact, in the
// skeleton's units: options.height and options.speed where they are set,
// else their defaults as fractions of the leg (leg_length below). The
// foot-locking pass reads them too, so the two never disagree on a default.
struct ContactThresholds {
  float height = 0;  // skeleton units
  float speed = 0;   // units per second
};
ContactThresholds contact_thresholds(const ContactOptions& options, const Skeleton& skeleton);

// A contact: frames first..last, inclusive.
struct ContactRun {
  int first = 0;
  int last = 0;
  int length() const { return last - first + 1; }
};

struct FootContacts {
  float ground = 0;                                  // the ground height used
  std::vector<int> feet;                             // the joint judged, per foot
  std::vector<std::vector<Eigen::Vector3f>> smooth;  // per foot, per frame: the low-passed track
  std::vector<std::vector<ContactRun>> runs;         // per foot, in frame order
  std::vector<std::vector<bool>> in_contact;         // per foot, per frame
};

// The rest-pose height of a skeleton (its bounding box along Y).
float rest_height(const Skeleton& skeleton);

// The length of the thigh plus the shin (find_legs), averaged over the legs:
// the length the contact thresholds are fractions of. It is taken from the
// bones' offsets rather than from the rest pose, which not every rig stands
// upright in. A skeleton without legs gives half its rest height, a
// person's leg being about half their height.
float leg_length(const Skeleton& skeleton);

// A trajectory low-passed by a Gaussian of standard deviation `sigma_seconds`
// (truncated at three deviations; past the clip's ends the track continues
// by point reflection, so a foot moving at an end is not pulled back).
// `sigma_seconds` <= 0 or under a third of a frame returns the track as it is.
std::vector<Eigen::Vector3f> smooth_track(const std::vector<Eigen::Vector3f>& track, float fps,
                                          float sigma_seconds);
// The same low-pass of one value per frame.
std::vector<float> smooth_values(const std::vector<float>& values, float fps, float sigma_seconds);

// For each frame, the least of `values` within `half_window` frames either
// side (a running minimum; the window is cut short at the clip's ends).
// Given each frame's lowest foot height above the ground, it tells a body
// that floats from one that jumps: a jump lifts both feet for well under a
// second, so over a window of one second the least is about 0 wherever the
// body stands, runs or jumps, and above 0 only where it stays off the ground.
std::vector<float> lowest_within(const std::vector<float>& values, int half_window);

// Contacts of the given joints (e.g. foot_joints, or each Leg's toe) over the
// clip, judged on their smoothed world positions. The speed of a frame is the
// smaller of its backward and forward differences: the foot is at rest on
// the frame it lands on and on the one it lifts from, and a central
// difference would leave both out. A contact then reaches back over the
// frames before it where the foot is under `height` however fast it moves (a
// foot comes to rest where it lands, so a generated foot that lands sliding
// is locked from the frame it touched down), but not forward: a foot lifting
// off moves while it is still low. A one-frame clip is judged on height alone.
FootContacts find_contacts(const Motion& motion, const std::vector<int>& feet,
                           const ContactOptions& options = {});

// The height a clip stands at: the lower quartile over its frames of the
// lower toe's height on find_contacts' smooth tracks, for the legs
// find_legs finds. A body that walks, runs or jumps has a foot on the
// ground on well over a quarter of its frames (a run's flights and a jump's
// included), so this is where the ground is, and a brief dip of the feet (a
// generated landing that sinks) does not move it. Unset for a skeleton
// without legs or a clip without frames.
std::optional<float> standing_height(const Motion& motion);

}  // namespace saae
