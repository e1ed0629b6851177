// core/path/path_fit.h: how well a clip follows a path on the ground,
// measured on the clip alone (as read back from the BVH it was written to).
//
// - Distance: the body's root (the pelvis: the first joint that branches)
//   from the drawn curve, horizontally, on every frame; its median and
//   maximum as fractions of the body's height.
// - End: the last frame's root from the path's last point.
// - Pace: the root's speed on its track low-passed over about a stride
//   (0.35 s), the median over the frames where it moves (over a fifth of
//   its fastest): the same measure for a real clip (clip_pace) and a
//   generated one, so that a clip's start and stop do not count.
// - Turns: the frames on which the body's heading turns faster than 25
//   degrees a second; their foot skating (core/eval/metrics.h's
//   plausibility, over each turn with a quarter second either side) and the
//   trunk's lean away from the turn, against the moving frames that do not
//   turn.
// - Floor: the lowest ankle or toe against the floor.
#pragma once

#include <optional>
#include <vector>

#include "core/motion/motion.h"
#include "core/synthesis/ground_path.h"

namespace saae {

struct PathFit {
  double body_height = 0;      // rest_height of the skeleton
  double path_length = 0;      // of the drawn curve
  double median_distance = 0;  // root from the curve, units
  double max_distance = 0;
  double end_distance = 0;  // last frame's root from the path's last point, units
  double seconds = 0;
  double pace = 0;  // clip_pace, units per second
  int turn_frames = 0;
  double turn_skating = 0;    // plausibility's foot_skating over the turns (0 without turns)
  double moving_skating = 0;  // over the moving frames that do not turn
  double turn_lean_out = 0;   // degrees: the trunk's mean lean away from the turn, over the turns
  double straight_lean =
      0;  // degrees: the trunk's mean |sideways lean| over the moving frames that do not turn
  double lowest_foot = 0;  // the lowest ankle or toe height minus the floor (negative: under it)
};

// `floor` is the height of the data's floor (FeatureRig::floor); unset: 0.
PathFit measure_path_fit(const Motion& motion, const std::vector<PathPoint>& path,
                         std::optional<float> floor = std::nullopt);

// The pace of any clip, as PathFit::pace measures it (0 for a clip that
// does not move).
double clip_pace(const Motion& motion);

// The body's root as measured here: the first joint with more than one
// child (joint 0 when none has).
int body_root(const Skeleton& skeleton);

}  // namespace saae
