// core/synthesis/clip_plan.h: the clip a user asks a model for, from labels
// to a finished Motion: any length, looped, or a sequence of labelled
// segments, with the feet planted.
//
// One function makes every generated clip (`saae generate`, `saae render
// MODEL`, the studio's view and exports, `saae eval`), so that what is
// looked at, what is scored and what is exported are the same motion.
//
// - Length: the decoder makes windows of T frames; longer clips are
//   stitched from overlapping windows (core/synthesis/synthesis.h) along a
//   latent path that keeps moving, so a clip of any length keeps changing.
// - Loop: the clip is decoded K frames longer and its last K frames are
//   cross-faded into its first K (in normalised feature space, before the
//   inverse feature transform), so the last frame flows into the first; K
//   is a quarter of the window, at least 4 frames, at most half the clip.
//   The closed loop then starts at its stillest frame (the least change of
//   pose from the frame before), so that its seam, one of its own steps,
//   is one of its smallest and not a take-off.
//   Its feet are locked with the loop's end (up to 10 s of it) before it
//   and its start after it, as the loop plays on, so that the lock keeps
//   the seam closed.
// - Sequence: each segment is decoded on its own latent path for its labels,
//   `transition` frames longer, and each segment's extra frames are
//   cross-faded (smoothstep) into the next segment's first frames. The
//   clip's length is the sum of the segments'. The root's trajectory is
//   integrated over the whole clip, so it stays continuous across segments.
// - Emotion blend: a clip or segment may mix a second emotion into its
//   own, (1 - mix) e_emotion + mix e_emotion_b in the decoder's labels (and
//   the latent path's centre), as the studio's labels do. No blend is the
//   default; mix 0 is exactly the unblended clip and mix 1 exactly the
//   clip of emotion_b.
// - Feet: the foot-locking pass of core/motion/foot_lock.h, unless
//   `foot_lock` is off (to see the model's raw output).
// - Path: a clip or a sequence may follow a path on the ground (`path`,
//   core/synthesis/path_follow.h): it then lasts as long as the path takes
//   at its labels' pace, and `frames` only caps it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/data/features.h"
#include "core/model/model_file.h"
#include "core/synthesis/ground_path.h"

namespace saae {

struct PathClipInfo;

// One labelled piece of a sequence.
struct ClipSegment {
  int activity = 0;
  int emotion = 0;
  double seconds = 1;
  int emotion_b = -1;  // a second emotion blended in by `mix`; -1: none
  float mix = 0;       // 0: all `emotion`, 1: all `emotion_b`
  // Seconds of the cross-fade into the next segment; < 0: the plan's
  // transition_s.
  double transition_s = -1;
};

struct ClipPlan {
  int activity = 0;
  int emotion = 0;
  int emotion_b = -1;  // a second emotion blended in by `mix`; -1: none (ignored with `segments`)
  float mix = 0;       // 0: all `emotion`, 1: all `emotion_b`
  // 0: the model's window; ignored when `segments` is set. With a path: the
  // most frames the clip may take (0: as many as the path takes).
  int frames = 0;
  std::vector<ClipSegment> segments;  // a sequence when not empty
  std::uint64_t seed = 1;             // of the latent path(s)
  std::vector<float> code;            // a fixed code (Z values) for every window, instead of a path
  bool loop = false;
  // A loop one frame longer: its first frame as it comes round again (where
  // root motion has carried it), so that a resampler can interpolate across
  // the seam. Ignored without `loop`.
  bool loop_closing_frame = false;
  double transition_s = 0.5;  // sequences: cross-fade between segments, seconds
  bool foot_lock = true;
  // The model's detail (ModelBundle::detail, core/model/detail_noise.h)
  // sampled into each piece, where its file has one; off: the decoder's mean.
  bool detail = true;
  // Points on the ground (x, z) the clip follows, through a smooth curve;
  // empty: the clip goes where the model's trajectory leads.
  std::vector<PathPoint> path;
};

// The frame rate of the model's clips (its training data's).
double model_fps(const ModelBundle& bundle);

// Frames of a segment of `seconds` at the model's rate (at least 1).
int segment_frames(const ModelBundle& bundle, double seconds);

// An emotion, or a blend of two: "sad", or "sad+happy@0.3" (sad with 30%
// of happy, as the studio's blend slider makes). Labels by name,
// case-insensitive; throws saae::Error naming what is wrong.
struct EmotionBlend {
  int emotion = 0;
  int emotion_b = -1;  // -1: no second emotion
  float mix = 0;       // 0: all `emotion`, 1: all `emotion_b`
};
EmotionBlend parse_emotion_blend(const ModelBundle& bundle, const std::string& text);

// Parses "walk:neutral:3,run:angry:2:1,bow:sad+happy@0.5:2"
// (activity:emotion:seconds[:transition], the emotion as
// parse_emotion_blend reads it, the transition the seconds of the
// cross-fade into the next segment, when not the plan's).
// Throws saae::Error naming the piece that is wrong (an unknown label lists
// the known ones).
std::vector<ClipSegment> parse_sequence(const ModelBundle& bundle, const std::string& text);

// Normalised features (frames, D) of the planned clip, before the inverse
// feature transform and the foot lock.
FeatureMatrix plan_features(const ModelBundle& bundle, const ClipPlan& plan);

// The planned clip as a motion with `rig` (model_rig of the bundle), feet
// locked unless plan.foot_lock is off (plan.frames frames, or one more with
// loop_closing_frame). Throws saae::Error on labels outside
// the model's classes, a bad length or a code of the wrong size. A plan
// with a path is made by make_path_clip, which fills `path_info` when given.
Motion make_clip(const ModelBundle& bundle, const FeatureRig& rig, const ClipPlan& plan,
                 PathClipInfo* path_info = nullptr);

// Cross-fades the last `k` rows of x into its first k and drops them: row i
// < k becomes a smoothstep blend from x[n + i] (exactly, at i = 0) to x[i]
// (exactly, at i = k - 1), where n = rows - k. The result has n rows and
// x[n-1] -> result[0] is the clip's own step x[n-1] -> x[n]. Exposed for tests.
FeatureMatrix close_loop(const FeatureMatrix& x, int k);

}  // namespace saae
