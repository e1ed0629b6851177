// core/model/training_data.h: from a labelled dataset to what the trainer and the
// model file need.
//
// The trainer (core/model/trainer.h) takes windows of normalised features and
// knows nothing of clips or skeletons; the model file must carry the
// normalisation, labels and rig so that a model can be used without its
// dataset. This module does both conversions, so that `saae train` and the
// studio prepare training the same way.
#pragma once

#include <cstdint>
#include <span>

#include "core/data/dataset.h"
#include "core/data/split.h"
#include "core/model/model_file.h"
#include "core/model/trainer.h"

namespace saae {

struct TrainingData {
  Split split;          // by clip or by take, from the seed
  NormStats stats;      // over the training clips only
  WindowSet train, val; // normalised windows of T frames
};

// The split training uses: 80/10/10 by clip or by take (core/data/split.h)
// from the seed. A dataset too small for a split by clip trains on every
// clip, without validation; a split by take that cannot be made throws
// saae::Error saying why, since it was asked for by name.
Split training_split(const Dataset& dataset, std::uint64_t seed, SplitBy by = SplitBy::clip);

// Splits the clips (training_split), computes the statistics on the
// training clips and cuts windows of T frames with the given stride.
// Throws saae::Error if no training clip is at least T frames long.
TrainingData make_training_data(const Dataset& dataset, int T, int stride, std::uint64_t seed,
                                SplitBy by = SplitBy::clip);

// How many training windows make_training_data would cut (the same split,
// fallback and stride), without cutting them.
long training_window_count(const Dataset& dataset, int T, int stride, std::uint64_t seed,
                           SplitBy by = SplitBy::clip);

// What a model file records of the data it was trained on
// (TrainingDataRecord): the dataset's fingerprint and source, the split's
// kind and seed, the window stride, the load's frame rate, the training and
// validation clips' names and, for a split by take, each side's take numbers.
TrainingDataRecord training_data_record(const Dataset& dataset, const Split& split, SplitBy by,
                                        std::uint64_t seed, int stride, float fps = 0);

// Windows of the listed clips, normalised, as a WindowSet.
WindowSet make_window_set(const Dataset& dataset, const NormStats& stats, std::span<const int> clips,
                          int T, int stride);

// A model file without weights: normalisation, labels, skeleton, frame time
// and the feature rig (layout and constant translations) of the dataset.
ModelBundle model_file_template(const Dataset& dataset, const NormStats& stats);

// The rig stored in a model file, for features_to_motion. Throws
// saae::Error naming `name` if the file's feature layout is unusable.
FeatureRig model_rig(const ModelBundle& bundle, const std::string& name);

// The normalisation statistics a model file carries, as NormStats.
NormStats norm_stats(const ModelBundle& bundle);

}  // namespace saae
