// core/eval/eval.h: the evaluation of generative motion models, as the SAAE paper
// did it (Parzen log-likelihood, Table 1) and as the field does it now
// (recognition accuracy, FID, diversity, multimodality; Action2Motion, ACTOR),
// plus restyling and plausibility (foot skating, jerk).
//
// Why one module: every number must be measured on the same footing for
// every model, or the comparison users make between models means nothing.
// So the test windows, the evaluator, the real-data references and the path
// from normalised features to evaluator input (denormalise, rebuild the
// motion with the dataset's rig, evaluator_input) are shared here, and only
// the generation differs per model kind:
//   seq2seq  z from the full-covariance Gaussian fitted to the training codes;
//   saae     z from the prior;
//   csaae    z from the prior, labels (activity, emotion) drawn from the
//            training windows' label distribution.
// Metrics over seeds are reported as mean +- 1.96 std / sqrt(seeds), the
// Action2Motion / ACTOR convention (population std).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/data/dataset.h"
#include "core/data/dataset_id.h"
#include "core/data/split.h"
#include "core/eval/evaluator.h"
#include "core/eval/metrics.h"
#include "core/eval/parzen.h"
#include "core/model/detail_noise.h"
#include "core/model/model_file.h"
#include "core/model/saae_model.h"

namespace saae {

// ---- summary statistics ---------------------------------------------------

struct MeanCI {
  double mean = 0;
  double ci = 0;  // half-width of the 95% interval: 1.96 std / sqrt(n)
  int n = 0;
};
// Mean and 1.96 * population std / sqrt(n) of the values; ci = 0 for n < 2.
MeanCI mean_ci(const std::vector<double>& values);

// ---- data -----------------------------------------------------------------

// The windows the evaluation uses, cut once and shared by every model.
struct EvalData {
  const Dataset* dataset = nullptr;
  Split split;
  SplitBy split_by = SplitBy::clip;
  int T = 64;
  std::vector<Window> train, val, test;
};
// Splits by clip or by take (core/data/split.h) with `split_seed` and cuts
// windows of T frames with `stride`. `test_split` "test" evaluates on the
// test clips, "all" on every clip (for a model that saw them all). Throws
// saae::Error when a split has no window.
EvalData make_eval_data(const Dataset& dataset, int T, int stride, std::uint64_t split_seed,
                        const std::string& test_split = "test", SplitBy by = SplitBy::clip);

// Normalised windows flattened to rows (N, T*D), for the Parzen estimator.
RowMatrixXf window_rows(const Dataset& dataset, const NormStats& stats, const std::vector<Window>& windows);

// Evaluator input (N, T, I) of normalised feature windows (N, T*D): each
// window is denormalised and rebuilt as a motion with the dataset's rig.
std::vector<float> evaluator_inputs(const Dataset& dataset, const NormStats& stats, const RowMatrixXf& rows);

// Plausibility averaged over the windows' rebuilt motions. With `locked`,
// also that of the same motions after the foot lock, as `saae generate`
// writes them (each motion is rebuilt once for both).
Plausibility mean_plausibility(const Dataset& dataset, const NormStats& stats, const RowMatrixXf& rows,
                               Plausibility* locked = nullptr);

// ---- the evaluator --------------------------------------------------------

struct EvaluatorSetup {
  std::string cache_path;  // reused when its dataset id matches; written after training. Empty: no cache.
  int epochs = 30;
  std::uint64_t seed = 1;
  std::function<void(const std::string&)> progress;  // optional progress lines
};
// The id an evaluator trained on `data` carries: the dataset fingerprint, the
// split (its seed, and ":take" for a split by take) and the window length.
std::string evaluator_dataset_id(const EvalData& data, std::uint64_t split_seed);
// Loads the cached evaluator when its id matches, else trains one on the real
// train windows, measures its accuracy on the real test windows (its ceiling)
// and writes the cache. `reused` tells which happened.
Evaluator prepare_evaluator(const EvalData& data, std::uint64_t split_seed, const EvaluatorSetup& setup,
                            bool* reused = nullptr);

// ---- models ---------------------------------------------------------------

// What novelty compares against (ModelMetrics::novelty): the windows a
// model trained on, in the dataset that holds them, and which of the
// evaluated windows come from clips it never trained on.
struct NoveltyBase {
  const Dataset* dataset = nullptr;  // the evaluated data, or the --train-data folder
  std::vector<Window> train;         // the model's training windows in it
  std::vector<int> unseen;           // indices into EvalData::test of windows of other clips
  std::string how;                   // where the training windows came from, for a progress line
};

// The novelty base of a model whose file records `record` (absent for files
// written before the record, or by another trainer), scored on `data`.
// The training windows are those of the record's training clips, found in
// the evaluated dataset when it is the one trained on (same fingerprint),
// else in `train_data` (may be null) when that one is; a file without a
// record is taken to have trained on the split by clip of `seed` of
// `train_data`, or of the evaluated data, as saae train splits by default,
// and `how` says so. Windows are cut with the record's stride, else
// `stride`. Returns nullopt, with the reason in `why`, when neither dataset
// is the one trained on, or when every evaluated window comes from a
// training clip.
std::optional<NoveltyBase> novelty_base(const std::optional<TrainingDataRecord>& record,
                                        const EvalData& data, const Dataset* train_data,
                                        std::uint64_t seed, int stride, std::string& why);

// A model with what sampling needs: its normalisation, and for seq2seq the
// Gaussian fitted to its training codes.
struct EvalModel {
  std::string name;  // shown in reports (defaults to the kind)
  const SaaeModel* model = nullptr;
  NormStats stats;
  std::optional<LatentGaussian> gaussian;
  // csaae: when present, codes are drawn around the asked label pair's
  // training codes (core/model/saae_model.h) instead of from the prior.
  std::optional<LabelLatents> label_latents;
  // When present, each generated window carries it, as saae generate's
  // clips do (ModelBundle::detail, core/model/detail_noise.h).
  std::optional<DetailNoise> detail;
  // Absent: novelty cannot be measured for this model and is left out.
  std::optional<NoveltyBase> novelty;
};

// Labels for generation drawn from the training windows' label distribution.
void draw_labels(const EvalData& data, std::mt19937_64& rng, int N, std::vector<int>& activity,
                 std::vector<int>& emotion);

// N generated windows as normalised rows (N, T*D). activity/emotion are the
// labels to condition on (used by csaae; may be empty for the others).
RowMatrixXf generate_rows(const EvalModel& m, int N, int T, const std::vector<int>& activity,
                          const std::vector<int>& emotion, std::uint64_t seed);

// Restyle targets: for each source emotion a different emotion drawn
// uniformly (the same emotion when E = 1).
std::vector<int> restyle_targets(const std::vector<int>& emotion, int E, std::uint64_t seed);
// Windows re-encoded with their own labels and decoded with (activity, target_emotion).
RowMatrixXf restyle_rows(const EvalModel& m, const RowMatrixXf& rows, const std::vector<int>& activity,
                         const std::vector<int>& emotion, const std::vector<int>& target_emotion);

// Reconstruction of real windows (normalised rows, in the model's own
// normalisation): each is encoded and decoded with its own labels. `mse` is
// the mean squared error per feature, the training loss L_rec; the baseline
// `mse_mean_pose` is that of predicting the training mean for every frame.
struct Reconstruction {
  double mse = 0, mse_mean_pose = 0;
};
Reconstruction reconstruction_error(const EvalModel& m, const RowMatrixXf& rows, const std::vector<int>& activity,
                                    const std::vector<int>& emotion);

// Fraction of positions where predicted == wanted.
double agreement(const std::vector<int>& predicted, const std::vector<int>& wanted);

// ---- the whole evaluation ---------------------------------------------------

struct EvalOptions {
  int n_gen = 10000;         // generated windows for the Parzen estimator
  int n_metric = 1000;       // generated windows per seed for the other metrics
  int seeds = 20;
  std::uint64_t seed = 1;
  std::vector<double> sigma_grid = log_grid(0.1, 2.0, 16);
  int diversity_pairs = 200;
  int multimodality_pairs = 20;
  std::function<void(const std::string&)> progress;
};

struct ModelMetrics {
  std::string name, kind;
  bool detail = false;  // whether the generated windows carried the model's detail
  ParzenEvaluation parzen;
  Reconstruction reconstruction;  // of the test windows
  MeanCI fid, diversity, multimodality;
  std::optional<MeanCI> activity_acc, emotion_acc;  // csaae: recognised label == conditioned label
  std::optional<MeanCI> restyle_emotion, restyle_activity;  // csaae
  // csaae: restyled clips recognised as the activity the evaluator reads in
  // their source clip. restyle_activity counts against the true label, which
  // the evaluator misses on some real clips; this one tells whether the
  // restyle loses the activity where the evaluator misreads the source.
  std::optional<MeanCI> restyle_activity_as_source;
  MeanCI foot_skating, jerk;          // of the clips as generate writes them (feet locked)
  MeanCI foot_skating_raw, jerk_raw;  // of the model's raw output
  MeanCI hover, hover_raw;  // Plausibility::hover_fraction, as generate writes them and raw
  // Median distance of generated windows to their nearest training window
  // over the same for real windows of clips the model never trained on
  // (median_nearest_distance): 1 is as new as unseen takes, near 0 copies.
  // Absent when it cannot be measured (EvalModel::novelty).
  std::optional<double> novelty;
};

// The real-data references: evaluator accuracy (ceiling), FID of real train
// vs real test windows (the floor), diversity and multimodality of real test
// windows, plausibility of real test windows.
struct RealMetrics {
  double activity_acc = 0, emotion_acc = 0;
  MeanCI fid_train_test, diversity, multimodality;
  MeanCI foot_skating, jerk, hover;
  int test_windows = 0;
};

struct EvalReport {
  std::string dataset_id;
  RealMetrics real;
  std::vector<ModelMetrics> models;
};

EvalReport evaluate_models(const EvalData& data, const Evaluator& evaluator, const std::vector<EvalModel>& models,
                           const EvalOptions& options);

// JSON text: {"dataset_id", "real": {...}, "models": [{"model": kind, "name",
// "parzen_ll", "parzen_se", "parzen_sigma", "fid": {"mean","ci"}, ...}]}.
std::string eval_report_json(const EvalReport& report);
// A markdown table of the report.
std::string eval_report_markdown(const EvalReport& report);

}  // namespace saae
