// core/synthesis/synthesis.h: using a trained model: generate clips of any length,
// encode a clip to latent codes, restyle a clip to other labels.
//
// The decoder produces windows of T frames. A longer clip is several
// windows that overlap by a quarter of T and are cross-faded in
// normalised feature space before the inverse feature transform, so the
// seams carry no jump (rotations are 6-D vectors that features_to_motion
// re-orthonormalises; the trajectory block is velocities, which blend well).
// Generated windows are decoded from a smoothly moving latent path (a walk
// on great circles between prior samples), so a long clip keeps changing
// instead of repeating one window; a fixed code repeats it.
// Labels are looked up by name, case-insensitively; an unknown label is an
// error that lists the known ones.
#pragma once

#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/data/features.h"
#include "core/model/model_file.h"

namespace saae {

// Index of `value` in `names` (case-insensitive). Throws saae::Error
// "unknown KIND 'value'; known KINDs: a, b, c" otherwise.
int find_label(const std::vector<std::string>& names, const std::string& value,
               const std::string& kind);

// Window starts covering `frames` frames with windows of T frames that
// overlap by at least `overlap` frames; the last window ends at the last
// frame. frames <= T gives {0}.
std::vector<int> window_starts(int frames, int T, int overlap);
// The overlap used for stitching: T/4 (at least 1 when T > 1).
int stitch_overlap(int T);

// Blends n windows y (n, T, D) placed at `starts` into (frames, D), with
// linear cross-fades wherever windows overlap.
FeatureMatrix stitch_windows(const float* y, const std::vector<int>& starts, int T, int D, int frames);

// How many of its first frames aligned_stitch may skip of a window: T/2
// (less where T/2 would leave no frames of its own between the overlaps).
int stitch_reach(int T);
// How many of its first frames aligned_stitch skips of every window, the
// clip's first included: T/16 (4 of 64). The decoder's state starts from
// the code (h_0 = tanh(W_0 [z ; c] + b_0)) and takes a few frames to settle
// into the motion, so a window's first frames jolt: on the
// demo's and Bandai dataset-2's default models the angular acceleration of
// a clip's third frame was 4.6x and 7.8x the clip's median, its fourth 2.0x
// and 2.9x, the sixth on about 1.2x like the rest (README, Measured).
int stitch_lead(int T);
// Places n generated windows y (n, T, D) one after the other into
// (frames, D), from the first window's frame stitch_lead(T) on, each
// overlapping the last by stitch_overlap(T) frames, and at each join skips
// stitch_lead(T) to stitch_reach(T) of the next window's first frames,
// so that the frames it cross-fades in over are the ones that best continue
// the window before (least squared difference). A window then adds
// T - overlap - reach frames at worst. Windows decoded on their own each
// start at a phase of their own: two strides cross-faded out of step blend
// into a lurch at the join, where strides that meet in step blend into
// one; a skip of up to T/2 finds the step of any cycle up to T/2 long. The
// cross-fades are smoothstep ramps, whose slope is zero where they begin
// and end (stitch_windows's, whose windows stay where a restyle's source
// frames put them, are linear). Throws saae::Error when the
// n windows cannot cover the frames (aligned_window_count(frames, T) of
// them always can).
FeatureMatrix aligned_stitch(const float* y, int n, int T, int D, int frames);
// The same, each window (T, D) asked for as the joins reach it: window(k)
// for k = 0, 1, ... in order, never past the last the frames need.
FeatureMatrix aligned_stitch(const std::function<const float*(int)>& window, int n, int T, int D, int frames);
// How many windows aligned_stitch may need for `frames` frames.
int aligned_window_count(int frames, int T);

// n latent codes (n, Z) that move smoothly, drawn for the labels: from the
// fitted Gaussian for Seq2Seq, around the label pair's training codes for a
// csaae with label latents, from the label pair's mode for the mixture
// prior, from N(0, I) otherwise. Throws saae::Error for a Seq2Seq model
// without its Gaussian.
// An emotion blend (emotion_b >= 0 and 0 < mix) centres the path at
// (1 - mix) of the pair's centre plus mix of (activity, emotion_b)'s, as the
// studio's label blend does; mix 0 (or emotion_b < 0) is the pair alone and
// mix 1 exactly (activity, emotion_b).
std::vector<float> latent_path(const ModelBundle& bundle, std::mt19937_64& rng, int activity,
                               int emotion, int n, int emotion_b = -1, float mix = 0);

// Decodes codes (n, Z) with the labels and stitches `frames` frames of
// normalised features, joined by aligned_stitch. codes may hold one code
// (used for every window) or window_count(bundle, frames) of them (the
// joins' worst case: those they leave over at the end go unused).
// With an emotion blend (emotion_b >= 0, 0 < mix < 1) the decoder's emotion
// one-hot becomes (1 - mix) e_emotion + mix e_emotion_b; mix 0 (or emotion_b
// < 0) decodes the pair alone and mix 1 exactly (activity, emotion_b). Throws
// saae::Error on a mix outside [0, 1] or a blend emotion outside the model's.
FeatureMatrix decode_frames(const ModelBundle& bundle, const std::vector<float>& codes,
                            int activity, int emotion, int frames, int emotion_b = -1,
                            float mix = 0);
// How many codes decode_frames takes for `frames` frames: enough for the
// joins' worst case (aligned_window_count).
int window_count(const ModelBundle& bundle, int frames);

// The codes of a clip's normalised features (frames >= T), one per window.
struct ClipCodes {
  std::vector<int> starts;  // window starts
  std::vector<float> z;     // (windows, Z)
};
ClipCodes encode_frames(const ModelBundle& bundle, const FeatureMatrix& normalised, int activity,
                        int emotion);

// A clip in the model's feature space: checks that its skeleton matches the
// model's (joint names in order), converts and normalises. `name` is used in
// messages. Throws saae::Error if the clip is shorter than `min_frames`
// (T for a clip to encode, restyle_min_frames(T) for one to restyle).
FeatureMatrix clip_features(const ModelBundle& bundle, const Motion& motion,
                            const std::string& name, int min_frames);

// Restyle: encode with the source labels, move the codes (decoder labels for
// csaae, and from the source pair's centre to the target's where it has
// label latents; from the source to the target mode for a mixture prior), decode
// and stitch. A clip shorter than a window (at least restyle_min_frames) is
// held to one. Throws saae::Error for models that have no notion of labels
// (unconditional with a Gaussian prior, Seq2Seq) and for shorter clips.
inline int restyle_min_frames(int T) {
  return (T + 1) / 2;
}
FeatureMatrix restyle_frames(const ModelBundle& bundle, const FeatureMatrix& normalised,
                             int from_activity, int from_emotion, int to_activity, int to_emotion);

// Normalised features back to a motion with the model's rig (or `rig`).
Motion features_to_clip(const ModelBundle& bundle, const FeatureMatrix& normalised,
                        const FeatureRig& rig, const TrajectoryStart& start = {});

}  // namespace saae
