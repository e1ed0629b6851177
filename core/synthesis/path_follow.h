// core/synthesis/path_follow.h: a generated clip carried along a path on
// the ground, by path warping (Gleicher, "Motion Path Editing", I3D 2001).
//
// The model makes the labels' own motion, which travels wherever its
// trajectory features lead. Its root's ground track is split into travel
// (the track low-passed over about a stride) and sway (what is left: the
// pelvis's side-to-side and fore-aft bob). Each frame is then moved by a
// turn about the vertical and a shift that put its travel point at the
// same distance along the path as it had come along its own track, and turn
// its direction of travel into the path's; the sway and the body's heading
// relative to its travel come along. So the clip keeps its own pace (a sad
// walk slower than a happy one, a run faster: the model's, not a constant),
// its own steps and its own way of turning, and goes where the path goes.
// The turn of each frame moves a planted foot with it, so the feet are
// locked again afterwards (core/motion/foot_lock.h), on the warped clip.
//
// A sharp corner would turn the body on the spot: the root travels a curve
// with its corners rounded (ground_path.h's round_corners, a deviation of
// the distance the labels travel in a quarter of a second, at least 0.15
// and at most 0.4 of the body's height), so a 90-degree corner is walked
// round in about a step, the turn spread over it, and a run takes it wider. The warp only turns the
// body about the vertical, so it never tilts it out of a turn.
//
// The end: the clip is cut where, braking, it comes to the path's end.
// Over the brake (a second) every feature eases (smoothstep) into a
// standing pose, the mean of the labels' own frames over the last seconds
// (for a walk: legs under the body, arms hanging), its ground and yaw
// velocities zero, so the root slows to a stop and the stride closes into
// a stand, which is held for a second. Where the brake starts is searched
// so that the root's travel, braking included, ends at the path's end.
//
// Length: the clip lasts as long as the path takes at the labels' pace.
// The model is asked for longer and longer clips until one travels far
// enough; a sequence's segments are stretched alike (their seconds kept in
// proportion), so that they share the path in order. ClipPlan::frames, when
// set, caps the clip: it then stops, braking, where the cap comes.
#pragma once

#include <optional>
#include <vector>

#include "core/data/features.h"
#include "core/model/model_file.h"
#include "core/synthesis/clip_plan.h"
#include "core/synthesis/ground_path.h"

namespace saae {

struct PathOptions {
  // The corners' rounding (round_corners' deviation): the distance the
  // labels travel in corner_seconds, held between corner_radius and
  // corner_radius_max of the body's height (rest_height): 26 to 68 cm on a
  // 170 cm body. A faster body takes a corner wider, and its turn then
  // spreads over as many steps as a walk's: with a fixed fifth of the
  // height, the demo's real angry run skated 1.52x as much in the corners
  // of the path check as on its straight line, over the 1.5x it allows.
  float corner_radius = 0.15f;
  float corner_radius_max = 0.4f;
  float corner_seconds = 0.25f;
  // The low-pass of the root's ground track that is its travel; what it
  // takes out is sway. A stride of a walk is about a second, of a run
  // two-thirds of one, and a deviation of 0.35 s keeps under a tenth of
  // either's sway.
  float travel_smooth_seconds = 0.35f;
  float brake_seconds = 1.0f;  // the ease into the stand
  float stand_seconds = 1.0f;  // the stand held at the end
  // The stand's pose is the mean of this many seconds of the clip before
  // the brake (and the brake's own frames).
  float stand_source_seconds = 2.0f;
};

// What was made, for messages and checks.
struct PathClipInfo {
  double path_length = 0;    // the drawn curve's length, units
  double travel_length = 0;  // the rounded curve the root travels, units
  double pace = 0;           // the labels' travel before the brake, units per second
  int frames = 0;            // the clip's
  int brake_start = 0;       // the first frame of the brake
  int stand_start = 0;       // the first frame of the stand held
  double reached = 1;        // how much of the travel curve the clip covers (under 1 when capped)
  bool capped = false;       // whether ClipPlan::frames cut the path short
};

// The drawn curve through the points (sampled every 1/200 of the body's
// height) and the curve the root travels at `pace` (units per second): its
// corners rounded.
GroundPath drawn_curve(const std::vector<PathPoint>& points, const Skeleton& skeleton);
GroundPath travel_curve(const std::vector<PathPoint>& points, const Skeleton& skeleton, double pace,
                        const PathOptions& options = {});

// The core of the warp, on any features: `source` (frames, D), in the
// data's units (not normalised), is the labels' motion from the path's
// start on; the result is the clip along `travel` (ending braked into a
// stand), its feet not yet locked; the travel curve is the points'
// travel_curve at the source's pace. At most `max_frames` frames (0: no cap).
// std::nullopt when the source does not travel far enough to reach the
// path's end within the cap (info->pace then holds the source's pace).
std::optional<Motion> path_clip_from_features(const FeatureMatrix& source, const FeatureRig& rig,
                                              const std::vector<PathPoint>& points, int max_frames,
                                              const PathOptions& options, PathClipInfo* info);

// The plan's clip along plan.path (make_clip calls this for a plan with a
// path): single labels or a sequence, plan.frames the cap (0: none), feet
// locked unless plan.foot_lock is off. Throws saae::Error for a loop, a
// path of fewer than two distinct points, or labels whose motion does not
// travel (slower than 15% of the body's height a second: a bow, a wave),
// naming their pace.
Motion make_path_clip(const ModelBundle& bundle, const FeatureRig& rig, const ClipPlan& plan,
                      PathClipInfo* info = nullptr, const PathOptions& options = {});

}  // namespace saae
