// app/studio/studio_model.h: the studio's use of the core, without any UI: turning
// a dataset into training windows, a model bundle into playable motion, and
// a model plus dataset into the latent map.
//
// Generation is a pure function of (model, z, labels) through the clip plan
// of core/synthesis/clip_plan.h (app/studio/studio_sequence.cpp makes the
// plan), so the App can re-run it on every slider change and export exactly
// what plays. The feature rig (skeleton, trajectory joint, constant translations)
// travels in the model file's feature_layout JSON, so a model file alone is
// enough to generate, without the dataset it was trained on.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/data/dataset.h"
#include "core/model/model_file.h"
#include "core/model/trainer.h"
#include "core/model/training_data.h"

namespace saae::app {


// The rig of a bundle's feature_layout JSON (written by model_file_template,
// core/model/training_data.h). A bundle without it (written by another tool) gets a
// rig from its skeleton's offsets, with the first joint that has position
// channels as trajectory, rather than an error: the studio still shows it.
FeatureRig rig_of(const ModelBundle& bundle);

// Can this model generate for this dataset (same feature size and labels)?
bool compatible(const ModelBundle& bundle, const Dataset& dataset);

// c for one sample: onehot(activity) ++ ((1-mix) onehot(ea) + mix onehot(eb))
// for a conditional model, empty otherwise.
std::vector<float> condition(const ModelConfig& config, int activity, int emotion_a, int emotion_b, float mix);

// Decodes z with c for `frames` frames, one decoder run (the Compare view's
// reconstruction and restyle of a window), into a Motion (de-normalised, on the
// bundle's rig, starting at the origin facing +Z).
Motion decode_motion(const ModelBundle& bundle, const std::vector<float>& z, const std::vector<float>& c,
                     int frames, float frame_time, Workspace& ws);

// The code of a clip's window of T frames (from its middle) with the clip's
// own labels, and the window itself as a Motion (the original).
struct EncodedClip {
  std::vector<float> z;
  Motion original;
};
EncodedClip encode_clip(const ModelBundle& bundle, const Dataset& dataset, int clip, Workspace& ws);

// Where the codes of the labels lie: for a csaae with label latents the
// centre of the pair (activity, emotion_a), blended towards (activity,
// emotion_b) by mix; the Seq2Seq Gaussian's mean; else the origin.
std::vector<float> label_centre(const ModelBundle& bundle, int activity, int emotion_a, int emotion_b, float mix);

// Moves z by (to - from): a code keeps its place relative to its labels'
// centre when they change (centres from label_centre).
void move_with_labels(std::vector<float>& z, const std::vector<float>& from, const std::vector<float>& to);

// A sample for the labels from `seed`: around label_centre with the label
// latents' spread for a csaae that has them, from the Seq2Seq Gaussian, or
// from the model's prior.
std::vector<float> sample_code(const ModelBundle& bundle, int activity, int emotion_a, int emotion_b, float mix,
                               std::uint64_t seed);

// One code per clip (its middle window) and, from them, principal axes
// (when the bundle has none of its own).
struct LatentMap {
  std::vector<float> codes;  // (N, Z), one per clip long enough for the window
  std::vector<int> clips;    // (N) the clip of each code
  LatentPca pca;
  // csaae, when asked: label latents fitted to these codes, for a model
  // without its own (fresh from the trainer, which fits them when training
  // ends, or an older file).
  std::optional<LabelLatents> label_latents;
};
// fit_labels: also fit label_latents (a csaae whose own are missing or stale).
LatentMap latent_map(const ModelBundle& bundle, const Dataset& dataset, bool fit_labels = false);

// A clip's full motion (as loaded, with its own bone lengths).
Motion clip_motion(const Dataset& dataset, int clip);

}  // namespace saae::app
