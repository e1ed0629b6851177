// core/eval/eval.cpp: see eval.h. Sections: statistics, data, evaluator, models,
// the whole evaluation, reports.
#include "core/eval/eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "core/base/error.h"
#include "core/eval/metrics.h"
#include "core/model/training_data.h"
#include "core/motion/foot_lock.h"

namespace saae {

// ---- statistics -------------------------------------------------------------

MeanCI mean_ci(const std::vector<double>& values) {
  MeanCI r;
  r.n = static_cast<int>(values.size());
  if (values.empty()) return r;
  double sum = 0;
  for (double v : values) sum += v;
  r.mean = sum / r.n;
  if (r.n < 2) return r;
  double var = 0;
  for (double v : values) var += (v - r.mean) * (v - r.mean);
  // Population std, as Action2Motion and ACTOR compute it (numpy's default).
  r.ci = 1.96 * std::sqrt(var / r.n) / std::sqrt(double(r.n));
  return r;
}

// ---- data ---------------------------------------------------------------------

EvalData make_eval_data(const Dataset& dataset, int T, int stride, std::uint64_t split_seed,
                        const std::string& test_split, SplitBy by) {
  if (test_split != "test" && test_split != "all")
    throw Error("eval: --split must be 'test' or 'all', not '" + test_split + "'");
  EvalData d;
  d.dataset = &dataset;
  d.T = T;
  d.split_by = by;
  d.split = make_split(dataset, by, split_seed);
  d.train = make_windows(dataset, d.split.train, T, stride);
  d.val = make_windows(dataset, d.split.val, T, stride);
  if (test_split == "all") {
    std::vector<int> all(dataset.clips.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    d.test = make_windows(dataset, all, T, stride);
  } else {
    d.test = make_windows(dataset, d.split.test, T, stride);
  }
  auto need = [&](const std::vector<Window>& w, const char* what) {
    if (w.empty())
      throw Error("eval: " + dataset.source + " has no " + what + " window of " + std::to_string(T) +
                  " frames (its clips are too few or too short)");
  };
  need(d.train, "training");
  need(d.val, "validation");
  need(d.test, "test");
  return d;
}

RowMatrixXf window_rows(const Dataset& dataset, const NormStats& stats, const std::vector<Window>& windows) {
  if (windows.empty()) return RowMatrixXf(0, 0);
  const int T = windows.front().frames, D = dataset.dim();
  RowMatrixXf rows(static_cast<Eigen::Index>(windows.size()), static_cast<Eigen::Index>(T) * D);
  fill_batch(dataset, stats, windows, rows.data(), nullptr, nullptr);
  return rows;
}

namespace {

// The motion of one normalised window row, rebuilt with the dataset's rig.
Motion row_motion(const Dataset& dataset, const NormStats& stats, const float* row, int T) {
  const int D = dataset.dim();
  FeatureMatrix f = Eigen::Map<const FeatureMatrix>(row, T, D);
  denormalise(f, stats);
  return features_to_motion(f, dataset.rig);
}

void check_rows(const Dataset& dataset, const NormStats& stats, const RowMatrixXf& rows) {
  const int D = dataset.dim();
  if (stats.mean.size() != D || stats.std.size() != D)
    throw Error("eval: normalisation has " + std::to_string(stats.mean.size()) + " features, the data " +
                std::to_string(D));
  if (rows.rows() > 0 && rows.cols() % D != 0)
    throw Error("eval: window rows of " + std::to_string(rows.cols()) + " floats are not frames of " +
                std::to_string(D) + " features");
}

}  // namespace

std::vector<float> evaluator_inputs(const Dataset& dataset, const NormStats& stats, const RowMatrixXf& rows) {
  check_rows(dataset, stats, rows);
  const int D = dataset.dim(), T = rows.rows() ? static_cast<int>(rows.cols() / D) : 0;
  const int I = evaluator_input_width(dataset.joints()), root = dataset.rig.layout.trajectory_joint;
  const int N = static_cast<int>(rows.rows());
  std::vector<float> out(std::size_t(N) * T * I);
  // Windows are independent; the inputs were checked above, so nothing throws here.
#pragma omp parallel for schedule(dynamic, 8)
  for (int n = 0; n < N; ++n) {
    const Motion m = row_motion(dataset, stats, rows.row(n).data(), T);
    evaluator_input(m, root, 0, T, out.data() + std::size_t(n) * T * I);
  }
  return out;
}

Plausibility mean_plausibility(const Dataset& dataset, const NormStats& stats, const RowMatrixXf& rows,
                               Plausibility* locked) {
  check_rows(dataset, stats, rows);
  const int D = dataset.dim(), T = rows.rows() ? static_cast<int>(rows.cols() / D) : 0;
  const int N = static_cast<int>(rows.rows());
  std::vector<Plausibility> each(N), each_locked(locked ? N : 0);
  // Locked as generate locks them: on the data's floor.
  FootLockOptions lock;
  lock.floor = dataset.rig.floor;
#pragma omp parallel for schedule(dynamic, 8)
  for (int n = 0; n < N; ++n) {
    const Motion m = row_motion(dataset, stats, rows.row(n).data(), T);
    each[n] = plausibility(m);
    if (locked) each_locked[n] = plausibility(foot_lock(m, lock));
  }
  auto mean_of = [N](const std::vector<Plausibility>& all) {
    Plausibility mean;
    for (const Plausibility& p : all) {
      mean.foot_skating += p.foot_skating / N;
      mean.contact_fraction += p.contact_fraction / N;
      mean.jerk += p.jerk / N;
      mean.hover_fraction += p.hover_fraction / N;
    }
    return mean;
  };
  if (locked) *locked = mean_of(each_locked);
  return mean_of(each);
}

// ---- the evaluator ------------------------------------------------------------

std::string evaluator_dataset_id(const EvalData& data, std::uint64_t split_seed) {
  // Held windows (make_windows) name themselves: an evaluator of a dataset
  // with short takes, trained before they had windows, is not reused.
  long held = 0;
  for (const Window& w : data.train) held += held_window(*data.dataset, w);
  // A split by take is named; one by clip keeps the id of before, so that
  // the evaluators cached then are still reused.
  return dataset_fingerprint(*data.dataset) + ":split" + std::to_string(split_seed) +
         (data.split_by == SplitBy::take ? ":take" : "") + ":T" + std::to_string(data.T) +
         (held > 0 ? ":held" + std::to_string(held) : "");
}

namespace {

struct LabelledInputs {
  std::vector<float> x;
  std::vector<int> activity, emotion;
  int count = 0;
};

// Real windows as evaluator inputs, through the same normalise-rebuild path
// as generated ones (the statistics cancel out; only the path matters).
LabelledInputs real_inputs(const EvalData& data, const NormStats& stats, const std::vector<Window>& windows) {
  LabelledInputs r;
  const Dataset& ds = *data.dataset;
  r.x = evaluator_inputs(ds, stats, window_rows(ds, stats, windows));
  r.count = static_cast<int>(windows.size());
  for (const Window& w : windows) {
    r.activity.push_back(ds.clips[w.clip].activity);
    r.emotion.push_back(ds.clips[w.clip].emotion);
  }
  return r;
}

}  // namespace

Evaluator prepare_evaluator(const EvalData& data, std::uint64_t split_seed, const EvaluatorSetup& setup,
                            bool* reused) {
  const Dataset& ds = *data.dataset;
  const std::string id = evaluator_dataset_id(data, split_seed);
  if (reused) *reused = false;
  auto say = [&](const std::string& s) {
    if (setup.progress) setup.progress(s);
  };
  if (!setup.cache_path.empty() && std::filesystem::exists(setup.cache_path)) {
    Evaluator cached = load_evaluator(setup.cache_path);
    if (cached.dataset_id == id && cached.config.T == data.T &&
        cached.config.I == evaluator_input_width(ds.joints()) && cached.activities == ds.activities &&
        cached.emotions == ds.emotions) {
      if (reused) *reused = true;
      say("evaluator: reusing " + setup.cache_path + " (dataset " + id + ")");
      return cached;
    }
    say("evaluator: " + setup.cache_path + " was trained on other data (" + cached.dataset_id +
        "), retraining");
  }
  const NormStats stats = compute_norm_stats(ds, data.split.train);
  const LabelledInputs train = real_inputs(data, stats, data.train);
  const LabelledInputs test = real_inputs(data, stats, data.test);
  EvaluatorConfig cfg;
  cfg.I = evaluator_input_width(ds.joints());
  cfg.A = static_cast<int>(ds.activities.size());
  cfg.E = static_cast<int>(ds.emotions.size());
  cfg.T = data.T;
  Evaluator ev = make_evaluator(cfg, setup.seed);
  ev.activities = ds.activities;
  ev.emotions = ds.emotions;
  ev.dataset_id = id;
  say("evaluator: training on " + std::to_string(train.count) + " real windows for " +
      std::to_string(setup.epochs) + " epochs");
  EvaluatorTrainOptions to;
  to.seed = setup.seed;
  // Epochs one at a time, so that long runs report progress.
  to.epochs = 1;
  for (int e = 0; e < setup.epochs; ++e) {
    to.seed = setup.seed + std::uint64_t(e);
    const float loss = train_evaluator(ev, train.x.data(), train.activity.data(), train.emotion.data(),
                                       train.count, data.T, to);
    if ((e + 1) % 5 == 0 || e + 1 == setup.epochs)
      say("evaluator: epoch " + std::to_string(e + 1) + " loss " + std::to_string(loss));
  }
  const EvaluatorOutput out = evaluate(ev, test.x.data(), test.count, data.T);
  ev.real_activity_acc = static_cast<float>(agreement(out.activity, test.activity));
  ev.real_emotion_acc = static_cast<float>(agreement(out.emotion, test.emotion));
  say("evaluator: real test accuracy activity " + std::to_string(ev.real_activity_acc) + ", emotion " +
      std::to_string(ev.real_emotion_acc));
  if (!setup.cache_path.empty()) save_evaluator(setup.cache_path, ev);
  return ev;
}

// ---- models -------------------------------------------------------------------

std::optional<NoveltyBase> novelty_base(const std::optional<TrainingDataRecord>& record,
                                        const EvalData& data, const Dataset* train_data,
                                        std::uint64_t seed, int stride, std::string& why) {
  const Dataset& evaluated = *data.dataset;
  NoveltyBase base;
  std::vector<int> clips;
  if (record) {
    const std::string evaluated_id = dataset_fingerprint(evaluated);
    if (record->dataset_id == evaluated_id) {
      base.dataset = &evaluated;
    } else if (train_data && record->dataset_id == dataset_fingerprint(*train_data)) {
      base.dataset = train_data;
    } else {
      why =
          "it was trained on " + record->source + " (dataset id " + record->dataset_id + "), and " +
          (train_data
               ? "neither " + evaluated.source + " (" + evaluated_id + ") nor --train-data " +
                     train_data->source + " (" + dataset_fingerprint(*train_data) + ") is that data"
               : evaluated.source + " (" + evaluated_id +
                     ") is other data: give its training folder with --train-data");
      return std::nullopt;
    }
    std::map<std::string, int> index;
    for (int i = 0; i < static_cast<int>(base.dataset->clips.size()); ++i)
      index[base.dataset->clips[i].name] = i;
    for (const std::string& name : record->train) {
      const auto it = index.find(name);
      if (it == index.end()) {
        why = "its training clip '" + name + "' is not in " + base.dataset->source;
        return std::nullopt;
      }
      clips.push_back(it->second);
    }
    if (record->stride > 0) stride = record->stride;
    base.how = "the " + std::to_string(clips.size()) +
               " training clips its file records (split by " +
               std::string(split_by_name(record->split_by)) + ", seed " +
               std::to_string(record->split_seed) + ") in " + base.dataset->source;
  } else {
    // A file written before the record: saae train's default split, of
    // the data said to be its training data.
    base.dataset = train_data ? train_data : &evaluated;
    clips = training_split(*base.dataset, seed).train;
    base.how =
        "its file records no training data (written by an older saae or another trainer): taken to "
        "be the split by clip of seed " +
        std::to_string(seed) + " of " + base.dataset->source + ", saae train's default";
  }
  if (base.dataset->dim() != evaluated.dim()) {
    why = base.dataset->source + " has features of " + std::to_string(base.dataset->dim()) +
          " values, " + evaluated.source + " of " + std::to_string(evaluated.dim());
    return std::nullopt;
  }
  base.train = make_windows(*base.dataset, clips, data.T, stride);
  if (base.train.empty()) {
    why = "its training clips in " + base.dataset->source + " have no window of " +
          std::to_string(data.T) + " frames";
    return std::nullopt;
  }
  // The evaluated windows of clips it trained on are no reference for
  // what is new: they are the training windows themselves.
  std::set<std::string> trained;
  for (int c : clips) trained.insert(base.dataset->clips[c].name);
  for (int i = 0; i < static_cast<int>(data.test.size()); ++i)
    if (!trained.count(evaluated.clips[data.test[i].clip].name)) base.unseen.push_back(i);
  if (base.unseen.empty()) {
    why = "every one of the " + std::to_string(data.test.size()) +
          " evaluated windows comes from a clip it trained on, so no real window shows how far "
          "unseen takes lie (evaluate with --split test, or on other takes with --train-data)";
    return std::nullopt;
  }
  return base;
}

void draw_labels(const EvalData& data, std::mt19937_64& rng, int N, std::vector<int>& activity,
                 std::vector<int>& emotion) {
  std::uniform_int_distribution<std::size_t> pick(0, data.train.size() - 1);
  activity.resize(N);
  emotion.resize(N);
  for (int n = 0; n < N; ++n) {
    const Clip& c = data.dataset->clips[data.train[pick(rng)].clip];
    activity[n] = c.activity;
    emotion[n] = c.emotion;
  }
}

namespace {

// c = onehot(activity) ++ onehot(emotion), (N, A+E).
std::vector<float> condition(const ModelConfig& cfg, const std::vector<int>& activity,
                             const std::vector<int>& emotion, int N) {
  std::vector<float> c;
  if (cfg.C() == 0) return c;
  if (static_cast<int>(activity.size()) < N || static_cast<int>(emotion.size()) < N)
    throw Error("eval: a conditional model needs an activity and an emotion per window");
  c.assign(std::size_t(N) * cfg.C(), 0.0f);
  for (int n = 0; n < N; ++n) {
    if (activity[n] < 0 || activity[n] >= cfg.A || emotion[n] < 0 || emotion[n] >= cfg.E)
      throw Error("eval: label outside the model's " + std::to_string(cfg.A) + " activities and " +
                  std::to_string(cfg.E) + " emotions");
    c[std::size_t(n) * cfg.C() + activity[n]] = 1.0f;
    c[std::size_t(n) * cfg.C() + cfg.A + emotion[n]] = 1.0f;
  }
  return c;
}

constexpr int kBatch = 256;  // windows decoded at once: bounds the workspace

}  // namespace

RowMatrixXf generate_rows(const EvalModel& m, int N, int T, const std::vector<int>& activity,
                          const std::vector<int>& emotion, std::uint64_t seed) {
  const ModelConfig& cfg = m.model->config;
  if (cfg.kind == ModelKind::seq2seq && !m.gaussian)
    throw Error("eval: " + m.name + " is a seq2seq model without a fitted latent Gaussian");
  const std::vector<float> c = condition(cfg, activity, emotion, N);
  RowMatrixXf rows(N, static_cast<Eigen::Index>(T) * cfg.D);
  std::mt19937_64 rng(seed);
  std::vector<float> z;
  Workspace ws;
  for (int b0 = 0; b0 < N; b0 += kBatch) {
    const int B = std::min(kBatch, N - b0);
    z.resize(std::size_t(B) * cfg.Z);
    if (cfg.kind == ModelKind::seq2seq)
      sample(*m.gaussian, rng, B, z.data());
    else if (cfg.kind == ModelKind::csaae && m.label_latents)
      sample_label_latents(*m.label_latents, rng, activity.data() + b0, emotion.data() + b0, B, z.data());
    else
      sample_prior(cfg, rng, activity.empty() ? nullptr : activity.data() + b0,
                   emotion.empty() ? nullptr : emotion.data() + b0, B, z.data());
    decode(*m.model, z.data(), c.empty() ? nullptr : c.data() + std::size_t(b0) * cfg.C(), B, T,
           rows.data() + std::size_t(b0) * rows.cols(), ws);
    if (m.detail)
      for (int b = 0; b < B; ++b) {
        const std::size_t i = std::size_t(b0) + b;
        add_detail_noise(*m.detail, activity.empty() ? 0 : activity[i],
                         emotion.empty() ? 0 : emotion[i], -1, 0, rows.data() + i * rows.cols(), T,
                         seed ^ (0x9e3779b97f4a7c15ull * (i + 1)));
      }
  }
  return rows;
}

std::vector<int> restyle_targets(const std::vector<int>& emotion, int E, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<int> out(emotion.size());
  for (std::size_t i = 0; i < emotion.size(); ++i) {
    if (E < 2) {
      out[i] = emotion[i];
      continue;
    }
    // Uniform over the E - 1 other emotions.
    const int k = std::uniform_int_distribution<int>(0, E - 2)(rng);
    out[i] = k >= emotion[i] ? k + 1 : k;
  }
  return out;
}

namespace {

// Encodes each window with (activity, emotion) and decodes it with
// (activity, target_emotion); unconditional models ignore the labels.
// A csaae with label latents also moves each code by the difference of the
// two pairs' centres.
RowMatrixXf encode_decode_rows(const EvalModel& m, const RowMatrixXf& rows, const std::vector<int>& activity,
                               const std::vector<int>& emotion, const std::vector<int>& target_emotion) {
  const ModelConfig& cfg = m.model->config;
  const int N = static_cast<int>(rows.rows()), T = static_cast<int>(rows.cols() / cfg.D);
  const std::vector<float> c_src = condition(cfg, activity, emotion, N);
  const std::vector<float> c_dst = condition(cfg, activity, target_emotion, N);
  RowMatrixXf out(N, rows.cols());
  std::vector<float> z;
  Workspace ws;
  for (int b0 = 0; b0 < N; b0 += kBatch) {
    const int B = std::min(kBatch, N - b0);
    z.resize(std::size_t(B) * cfg.Z);
    encode(*m.model, rows.data() + std::size_t(b0) * rows.cols(), c_src.data() + std::size_t(b0) * cfg.C(), B, T,
           z.data(), ws);
    // With label latents the codes move from the source pair's centre to
    // the target's, as the clip's style is written in z as well as in c.
    if (m.label_latents)
      for (int i = 0; i < B; ++i) {
        const int n = b0 + i;
        if (target_emotion[n] == emotion[n]) continue;
        Eigen::Map<Eigen::VectorXf>(z.data() + std::size_t(i) * cfg.Z, cfg.Z) +=
            label_latent_shift(*m.label_latents, activity[n], emotion[n], activity[n], target_emotion[n]);
      }
    decode(*m.model, z.data(), c_dst.data() + std::size_t(b0) * cfg.C(), B, T,
           out.data() + std::size_t(b0) * out.cols(), ws);
  }
  return out;
}

}  // namespace

RowMatrixXf restyle_rows(const EvalModel& m, const RowMatrixXf& rows, const std::vector<int>& activity,
                         const std::vector<int>& emotion, const std::vector<int>& target_emotion) {
  if (m.model->config.kind != ModelKind::csaae) throw Error("eval: restyling needs a conditional (csaae) model");
  return encode_decode_rows(m, rows, activity, emotion, target_emotion);
}

Reconstruction reconstruction_error(const EvalModel& m, const RowMatrixXf& rows, const std::vector<int>& activity,
                                    const std::vector<int>& emotion) {
  Reconstruction r;
  if (rows.size() == 0) return r;
  const RowMatrixXf back = encode_decode_rows(m, rows, activity, emotion, emotion);
  const double n = static_cast<double>(rows.size());
  r.mse = (back - rows).cast<double>().squaredNorm() / n;
  // The training mean is the zero vector in the model's own normalisation.
  r.mse_mean_pose = rows.cast<double>().squaredNorm() / n;
  return r;
}

double agreement(const std::vector<int>& predicted, const std::vector<int>& wanted) {
  if (predicted.size() != wanted.size()) throw Error("eval: prediction and label counts differ");
  if (predicted.empty()) return 0;
  std::size_t hit = 0;
  for (std::size_t i = 0; i < predicted.size(); ++i) hit += predicted[i] == wanted[i];
  return double(hit) / double(predicted.size());
}

// ---- the whole evaluation -------------------------------------------------------

namespace {

Eigen::MatrixXf feature_matrix(const EvaluatorOutput& out, int F) {
  const int N = static_cast<int>(out.activity.size());
  return Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      out.features.data(), N, F);
}

// Random subset of rows (with the same labels), so that every seed's real
// reference is of the same size as a generated set.
std::vector<int> subset(int N, int n, std::mt19937_64& rng) {
  std::vector<int> idx(N);
  for (int i = 0; i < N; ++i) idx[i] = i;
  std::shuffle(idx.begin(), idx.end(), rng);
  idx.resize(std::min(N, n));
  return idx;
}

}  // namespace

EvalReport evaluate_models(const EvalData& data, const Evaluator& evaluator, const std::vector<EvalModel>& models,
                           const EvalOptions& o) {
  const Dataset& ds = *data.dataset;
  auto say = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  if (o.seeds < 1 || o.n_gen < 1 || o.n_metric < 2) throw Error("eval: seeds, --n-gen and n_metric must be positive");
  if (evaluator.config.T != data.T || evaluator.activities != ds.activities || evaluator.emotions != ds.emotions)
    throw Error("eval: the evaluator was trained on other labels or windows (" + evaluator.dataset_id + ")");
  const int F = evaluator.config.F, T = data.T;
  EvalReport rep;
  rep.dataset_id = evaluator.dataset_id;

  // Real references, in a normalisation of their own (the train split's).
  const NormStats real_stats = compute_norm_stats(ds, data.split.train);
  std::vector<int> test_act, test_emo;
  for (const Window& w : data.test) {
    test_act.push_back(ds.clips[w.clip].activity);
    test_emo.push_back(ds.clips[w.clip].emotion);
  }
  const RowMatrixXf real_test_rows = window_rows(ds, real_stats, data.test);
  const std::vector<float> real_test_x = evaluator_inputs(ds, real_stats, real_test_rows);
  const int n_test = static_cast<int>(data.test.size());
  const EvaluatorOutput real_test = evaluate(evaluator, real_test_x.data(), n_test, T);
  const Eigen::MatrixXf real_test_f = feature_matrix(real_test, F);
  rep.real.test_windows = n_test;
  rep.real.activity_acc = agreement(real_test.activity, test_act);
  rep.real.emotion_acc = agreement(real_test.emotion, test_emo);
  {
    const std::vector<float> tx = evaluator_inputs(ds, real_stats, window_rows(ds, real_stats, data.train));
    const Eigen::MatrixXf train_f =
        feature_matrix(evaluate(evaluator, tx.data(), static_cast<int>(data.train.size()), T), F);
    std::vector<double> fid, div, mm;
    std::mt19937_64 rng(o.seed);
    for (int s = 0; s < o.seeds; ++s) {
      const std::vector<int> idx = subset(static_cast<int>(train_f.rows()), o.n_metric, rng);
      fid.push_back(frechet_distance(train_f(idx, Eigen::all), real_test_f));
      div.push_back(diversity(real_test_f, o.diversity_pairs, o.seed + s));
      mm.push_back(multimodality(real_test_f, test_act, o.multimodality_pairs, o.seed + s));
    }
    rep.real.fid_train_test = mean_ci(fid);
    rep.real.diversity = mean_ci(div);
    rep.real.multimodality = mean_ci(mm);
    const Plausibility p = mean_plausibility(ds, real_stats, real_test_rows);
    rep.real.foot_skating = {p.foot_skating, 0, 1};
    rep.real.jerk = {p.jerk, 0, 1};
    rep.real.hover = {p.hover_fraction, 0, 1};
  }
  say("eval: real test windows " + std::to_string(n_test) + ", evaluator accuracy activity " +
      std::to_string(rep.real.activity_acc) + ", emotion " + std::to_string(rep.real.emotion_acc));

  for (const EvalModel& m : models) {
    const ModelConfig& cfg = m.model->config;
    if (cfg.D != ds.dim()) throw Error("eval: " + m.name + " has D = " + std::to_string(cfg.D) + ", the data " +
                                       std::to_string(ds.dim()));
    const bool cond = cfg.kind == ModelKind::csaae;
    if (cond && (cfg.A != static_cast<int>(ds.activities.size()) || cfg.E != static_cast<int>(ds.emotions.size())))
      throw Error("eval: " + m.name + " was trained on other labels than " + ds.source + "'s");
    ModelMetrics mm;
    mm.kind = std::string(model_kind_name(cfg.kind));
    mm.name = m.name.empty() ? mm.kind : m.name;
    mm.detail = m.detail.has_value();

    // Parzen: the model's own normalisation (it generates in it), the same windows.
    say("eval: " + mm.name + ": generating " + std::to_string(o.n_gen) + " windows for the Parzen estimator");
    std::mt19937_64 lrng(o.seed * 7919 + 1);
    std::vector<int> ga, ge;
    draw_labels(data, lrng, o.n_gen, ga, ge);
    const RowMatrixXf gen = generate_rows(m, o.n_gen, T, ga, ge, o.seed);
    // The test windows in the model's normalisation, for Parzen, novelty,
    // reconstruction and restyling.
    const RowMatrixXf test_rows = window_rows(ds, m.stats, data.test);
    mm.parzen = parzen_evaluate(window_rows(ds, m.stats, data.val), test_rows, gen, o.sigma_grid);
    if (m.novelty) {
      // Novelty, in the model's normalisation, on at most 2,000 of the
      // generated windows, against the windows the model trained on.
      const NoveltyBase& nb = *m.novelty;
      const RowMatrixXf train_rows = window_rows(*nb.dataset, m.stats, nb.train);
      const RowMatrixXf unseen_rows = test_rows(nb.unseen, Eigen::all);
      const Eigen::Index n = std::min<Eigen::Index>(gen.rows(), 2000);
      const double real_d = median_nearest_distance(unseen_rows, train_rows);
      const double gen_d = median_nearest_distance(gen.topRows(n), train_rows);
      if (real_d > 0) {
        mm.novelty = gen_d / real_d;
        say("eval: " + mm.name + ": novelty " + std::to_string(*mm.novelty) +
            " (median distance to the nearest of " + std::to_string(nb.train.size()) +
            " training windows " + std::to_string(gen_d) + ", of " +
            std::to_string(nb.unseen.size()) + " real windows of clips it never trained on " +
            std::to_string(real_d) + "; training windows: " + nb.how + ")");
      } else {
        say("eval: " + mm.name +
            ": novelty left out: the real windows of clips it never trained on lie on "
            "training windows (median distance 0), so there is no scale to measure against");
      }
    } else {
      say("eval: " + mm.name + ": novelty left out: the windows it trained on are not known");
    }
    say("eval: " + mm.name + ": parzen " + std::to_string(mm.parzen.test.mean_ll) + " +- " +
        std::to_string(mm.parzen.test.std_error) + " (sigma " + std::to_string(mm.parzen.test.sigma) + ")");

    mm.reconstruction = reconstruction_error(m, test_rows, test_act, test_emo);
    say("eval: " + mm.name + ": test reconstruction MSE " + std::to_string(mm.reconstruction.mse) +
        " (predicting the mean pose: " + std::to_string(mm.reconstruction.mse_mean_pose) + ")");
    std::vector<double> fid, div, mmod, acc_a, acc_e, re_e, re_a, re_src, skate, jerk, skate_raw, jerk_raw,
        hover, hover_raw;
    for (int s = 0; s < o.seeds; ++s) {
      const std::uint64_t seed = o.seed + 1000 + std::uint64_t(s);
      std::mt19937_64 rng(seed);
      std::vector<int> a, e;
      draw_labels(data, rng, o.n_metric, a, e);
      const RowMatrixXf rows = generate_rows(m, o.n_metric, T, a, e, seed);
      const std::vector<float> x = evaluator_inputs(ds, m.stats, rows);
      const EvaluatorOutput out = evaluate(evaluator, x.data(), o.n_metric, T);
      const Eigen::MatrixXf f = feature_matrix(out, F);
      fid.push_back(frechet_distance(f, real_test_f));
      div.push_back(diversity(f, o.diversity_pairs, seed));
      // Unconditional models have no label of their own: multimodality uses
      // the activity the evaluator recognises.
      mmod.push_back(multimodality(f, cond ? a : out.activity, o.multimodality_pairs, seed));
      if (cond) {
        acc_a.push_back(agreement(out.activity, a));
        acc_e.push_back(agreement(out.emotion, e));
        const std::vector<int> target = restyle_targets(test_emo, cfg.E, seed);
        const RowMatrixXf re = restyle_rows(m, test_rows, test_act, test_emo, target);
        const std::vector<float> rx = evaluator_inputs(ds, m.stats, re);
        const EvaluatorOutput ro = evaluate(evaluator, rx.data(), n_test, T);
        re_e.push_back(agreement(ro.emotion, target));
        re_a.push_back(agreement(ro.activity, test_act));
        re_src.push_back(agreement(ro.activity, real_test.activity));
      }
      Plausibility p;
      const Plausibility raw = mean_plausibility(ds, m.stats, rows, &p);
      skate.push_back(p.foot_skating);
      jerk.push_back(p.jerk);
      skate_raw.push_back(raw.foot_skating);
      jerk_raw.push_back(raw.jerk);
      hover.push_back(p.hover_fraction);
      hover_raw.push_back(raw.hover_fraction);
      if ((s + 1) % 5 == 0 || s + 1 == o.seeds)
        say("eval: " + mm.name + ": seed " + std::to_string(s + 1) + "/" + std::to_string(o.seeds));
    }
    mm.fid = mean_ci(fid);
    mm.diversity = mean_ci(div);
    mm.multimodality = mean_ci(mmod);
    mm.foot_skating = mean_ci(skate);
    mm.jerk = mean_ci(jerk);
    mm.foot_skating_raw = mean_ci(skate_raw);
    mm.jerk_raw = mean_ci(jerk_raw);
    mm.hover = mean_ci(hover);
    mm.hover_raw = mean_ci(hover_raw);
    if (cond) {
      mm.activity_acc = mean_ci(acc_a);
      mm.emotion_acc = mean_ci(acc_e);
      mm.restyle_emotion = mean_ci(re_e);
      mm.restyle_activity = mean_ci(re_a);
      mm.restyle_activity_as_source = mean_ci(re_src);
    }
    rep.models.push_back(std::move(mm));
  }
  return rep;
}

// ---- reports ----------------------------------------------------------------------

namespace {

nlohmann::json ci_json(const MeanCI& c) { return {{"mean", c.mean}, {"ci", c.ci}, {"n", c.n}}; }

std::string fmt(double v, int prec) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(prec);
  s << v;
  return s.str();
}
std::string fmt_ci(const MeanCI& c, int prec) {
  return c.n > 1 ? fmt(c.mean, prec) + " ± " + fmt(c.ci, prec) : fmt(c.mean, prec);
}
std::string fmt_opt(const std::optional<MeanCI>& c, int prec) { return c ? fmt_ci(*c, prec) : "–"; }

}  // namespace

std::string eval_report_json(const EvalReport& r) {
  nlohmann::json j;
  j["dataset_id"] = r.dataset_id;
  j["real"] = {{"test_windows", r.real.test_windows},
               {"activity_acc", r.real.activity_acc},
               {"emotion_acc", r.real.emotion_acc},
               {"fid_train_test", ci_json(r.real.fid_train_test)},
               {"diversity", ci_json(r.real.diversity)},
               {"multimodality", ci_json(r.real.multimodality)},
               {"foot_skating", r.real.foot_skating.mean},
               {"jerk", r.real.jerk.mean},
               {"hover_fraction", r.real.hover.mean}};
  nlohmann::json models = nlohmann::json::array();
  for (const ModelMetrics& m : r.models) {
    nlohmann::json o{{"model", m.kind},
                     {"name", m.name},
                     {"detail", m.detail},
                     {"parzen_ll", m.parzen.test.mean_ll},
                     {"parzen_se", m.parzen.test.std_error},
                     {"parzen_sigma", m.parzen.test.sigma},
                     {"recon_mse", m.reconstruction.mse},
                     {"recon_mse_mean_pose", m.reconstruction.mse_mean_pose},
                     {"fid", ci_json(m.fid)},
                     {"diversity", ci_json(m.diversity)},
                     {"multimodality", ci_json(m.multimodality)},
                     {"foot_skating", ci_json(m.foot_skating)},
                     {"jerk", ci_json(m.jerk)},
                     {"foot_skating_raw", ci_json(m.foot_skating_raw)},
                     {"jerk_raw", ci_json(m.jerk_raw)},
                     {"hover_fraction", ci_json(m.hover)},
                     {"hover_fraction_raw", ci_json(m.hover_raw)}};
    // Left out when it could not be measured: a 0 would read as a copy.
    if (m.novelty) o["novelty"] = *m.novelty;
    if (m.activity_acc) o["activity_acc"] = ci_json(*m.activity_acc);
    if (m.emotion_acc) o["emotion_acc"] = ci_json(*m.emotion_acc);
    if (m.restyle_emotion) o["restyle_emotion_acc"] = ci_json(*m.restyle_emotion);
    if (m.restyle_activity) o["restyle_activity_kept"] = ci_json(*m.restyle_activity);
    if (m.restyle_activity_as_source) o["restyle_activity_as_source"] = ci_json(*m.restyle_activity_as_source);
    models.push_back(std::move(o));
  }
  j["models"] = std::move(models);
  return j.dump(2) + "\n";
}

std::string eval_report_markdown(const EvalReport& r) {
  std::ostringstream s;
  s << "| model | Parzen LL ± s.e. | reconstruction MSE (mean pose) | activity acc | emotion acc | FID | diversity | multimodality | "
       "restyle: emotion | restyle: activity kept | foot skating (raw) | jerk (raw) | novelty |\n";
  s << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  s << "| real (test) | – | – | " << fmt(r.real.activity_acc, 3) << " | " << fmt(r.real.emotion_acc, 3) << " | "
    << fmt_ci(r.real.fid_train_test, 3) << " (train vs test) | " << fmt_ci(r.real.diversity, 3) << " | "
    << fmt_ci(r.real.multimodality, 3) << " | – | – | " << fmt(r.real.foot_skating.mean, 3) << " | "
    << fmt(r.real.jerk.mean, 1) << " | 1 |\n";
  for (const ModelMetrics& m : r.models) {
    s << "| " << m.name << " | " << fmt(m.parzen.test.mean_ll, 2) << " ± "
      << fmt(m.parzen.test.std_error, 3) << " | " << fmt(m.reconstruction.mse, 3) << " ("
      << fmt(m.reconstruction.mse_mean_pose, 3) << ")"
      << " | " << fmt_opt(m.activity_acc, 3) << " | " << fmt_opt(m.emotion_acc, 3) << " | "
      << fmt_ci(m.fid, 3) << " | " << fmt_ci(m.diversity, 3) << " | " << fmt_ci(m.multimodality, 3)
      << " | " << fmt_opt(m.restyle_emotion, 3) << " | " << fmt_opt(m.restyle_activity, 3) << " | "
      << fmt_ci(m.foot_skating, 3) << " (" << fmt(m.foot_skating_raw.mean, 3) << ") | "
      << fmt_ci(m.jerk, 1) << " (" << fmt(m.jerk_raw.mean, 1) << ") | "
      << (m.novelty ? fmt(*m.novelty, 2) : std::string("–")) << " |\n";
  }
  return s.str();
}

}  // namespace saae
