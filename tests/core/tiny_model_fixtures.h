// tests/core/tiny_model_fixtures.h: a tiny csaae with random weights on a
// dataset's features, as a model file would hold it, for the tests of what
// is made from a model (clips, loops, the long-clip check) whose properties
// hold for any weights.
#pragma once

#include <cstdint>

#include "core/data/dataset.h"
#include "core/model/model_file.h"
#include "core/model/training_data.h"

namespace saae::test {

struct TinyModel {
  ModelBundle bundle;
  FeatureRig rig;
};

// The dataset's labels, its training windows' normalisation (windows of 16
// frames) and a tiny csaae initialised from `seed`.
inline TinyModel tiny_csaae(const Dataset& d, std::uint64_t seed = 3) {
  const TrainingData td = make_training_data(d, 16, 4, 1);
  TinyModel out;
  out.bundle = model_file_template(d, td.stats);
  out.bundle.model = make_model(
      model_preset("tiny", ModelKind::csaae, d.dim(), static_cast<int>(d.activities.size()),
                   static_cast<int>(d.emotions.size())),
      seed);
  out.rig = model_rig(out.bundle, "tiny");
  return out;
}

}  // namespace saae::test
