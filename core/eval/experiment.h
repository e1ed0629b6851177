// core/eval/experiment.h: trains the models of the paper's comparison with one
// budget and one seed, so that the comparison measures the model and not the
// training run.
//
// A plain loop over train_step: shuffled training windows, B at a time, prior
// samples from a generator seeded by the run's seed, the same batch order for
// every model kind. After the last step the training windows are encoded and
// the full-covariance Gaussian of their codes is fitted (how Seq2Seq samples).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "core/eval/eval.h"
#include "core/model/saae_model.h"

namespace saae {

struct TrainBudget {
  int epochs = 1;
  long max_steps = 0;  // stop after this many steps in all (0: no limit)
  std::uint64_t seed = 1;
  std::function<void(const std::string&)> progress;
};

struct TrainedModel {
  SaaeModel model;
  NormStats stats;
  LatentGaussian gaussian;
  std::optional<LabelLatents> label_latents;  // csaae only
  long steps = 0;
  float last_L_rec = 0;    // mean over the last epoch
  float val_L_rec = 0;     // on the validation windows after training
  double seconds = 0;      // wall time
};

// The codes of windows (their labels beside them), encoded with the labels
// for a conditional model.
struct WindowCodes {
  std::vector<float> z;               // (N, Z)
  std::vector<int> activity, emotion;  // (N)
};
WindowCodes encode_windows_of(const SaaeModel& model, const NormStats& stats, const Dataset& ds,
                              const std::vector<Window>& windows);
// A csaae's label latents fitted to the codes of `windows` (its training
// windows, for the latents training would have fitted).
LabelLatents label_latents_of(const SaaeModel& model, const NormStats& stats, const Dataset& ds,
                              const std::vector<Window>& windows);

// Trains a model of configuration cfg (cfg.T must equal data.T) on data.train.
// Throws saae::Error when there are fewer training windows than cfg.B.
TrainedModel train_for_experiment(const EvalData& data, const ModelConfig& cfg, const TrainBudget& budget);

// The view evaluate_models takes.
EvalModel eval_model(const TrainedModel& t, const std::string& name = "");

}  // namespace saae
