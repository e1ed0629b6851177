#include "core/model/training_data.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "core/data/dataset_id.h"

namespace saae {

WindowSet make_window_set(const Dataset& dataset, const NormStats& stats, std::span<const int> clips,
                          int T, int stride) {
  const std::vector<Window> windows = make_windows(dataset, clips, T, stride);
  WindowSet w;
  w.T = T;
  w.D = dataset.dim();
  if (stats.mean.size() != w.D || stats.std.size() != w.D)
    throw Error("training windows: statistics of dimension " + std::to_string(stats.mean.size()) +
                " for features of " + std::to_string(w.D));
  // The frames of each clip that has a window, normalised, once; windows
  // come clip by clip from make_windows, so a clip is appended when its
  // first window appears. A held window (a clip shorter than T, the only
  // window of its clip) is stored as its own T rows instead.
  std::int64_t total = 0;
  for (std::size_t k = 0; k < windows.size(); ++k)
    if (held_window(dataset, windows[k]))
      total += T;
    else if (k == 0 || windows[k].clip != windows[k - 1].clip)
      total += dataset.clips[windows[k].clip].frames;
  w.frames.reserve(static_cast<std::size_t>(total) * w.D);
  std::int64_t clip_row = 0;
  for (std::size_t k = 0; k < windows.size(); ++k) {
    const Window& win = windows[k];
    const Clip& c = dataset.clips[win.clip];
    if (held_window(dataset, win)) {
      const std::int64_t row = w.frame_count();
      const FeatureMatrix held = window_features(dataset, win);
      for (int f = 0; f < T; ++f)
        for (int d = 0; d < w.D; ++d)
          w.frames.push_back((held(f, d) - stats.mean[d]) / stats.std[d]);
      w.add_window(row, c.activity, c.emotion);
      continue;
    }
    if (k == 0 || win.clip != windows[k - 1].clip) {
      clip_row = w.frame_count();
      const float* src = window_data(dataset, {win.clip, 0, c.frames});
      for (int f = 0; f < c.frames; ++f)
        for (int d = 0; d < w.D; ++d)
          w.frames.push_back((src[static_cast<std::size_t>(f) * w.D + d] - stats.mean[d]) / stats.std[d]);
    }
    w.add_window(clip_row + win.start, c.activity, c.emotion);
  }
  return w;
}

Split training_split(const Dataset& dataset, std::uint64_t seed, SplitBy by) {
  if (by == SplitBy::take) return split_by_take(dataset, seed);
  Split split = split_by_clip(dataset, seed);
  if (split.train.empty()) {
    // Too few clips to split: train on all of them, without validation.
    split = {};
    for (int i = 0; i < static_cast<int>(dataset.clips.size()); ++i) split.train.push_back(i);
  }
  return split;
}

long training_window_count(const Dataset& dataset, int T, int stride, std::uint64_t seed,
                           SplitBy by) {
  if (dataset.clips.empty()) return 0;
  return static_cast<long>(
      make_windows(dataset, training_split(dataset, seed, by).train, T, stride).size());
}

TrainingData make_training_data(const Dataset& dataset, int T, int stride, std::uint64_t seed,
                                SplitBy by) {
  if (dataset.clips.empty()) throw Error(dataset.source + ": the dataset has no clips");
  TrainingData d;
  d.split = training_split(dataset, seed, by);
  d.stats = compute_norm_stats(dataset, d.split.train);
  d.train = make_window_set(dataset, d.stats, d.split.train, T, stride);
  d.val = make_window_set(dataset, d.stats, d.split.val, T, stride);
  if (d.train.count() == 0)
    throw Error(dataset.source + ": no training clip has the " + std::to_string(T) +
                " frames a window needs");
  return d;
}

TrainingDataRecord training_data_record(const Dataset& dataset, const Split& split, SplitBy by,
                                        std::uint64_t seed, int stride, float fps) {
  TrainingDataRecord r;
  r.dataset_id = dataset_fingerprint(dataset);
  r.source = dataset.source;
  r.split_by = by;
  r.split_seed = seed;
  r.stride = stride;
  r.fps = fps;
  for (int c : split.train) r.train.push_back(dataset.clips.at(c).name);
  for (int c : split.val) r.val.push_back(dataset.clips.at(c).name);
  if (by == SplitBy::take) {
    r.train_takes = takes_of(dataset, split.train);
    r.val_takes = takes_of(dataset, split.val);
    r.test_takes = takes_of(dataset, split.test);
  }
  return r;
}

ModelBundle model_file_template(const Dataset& dataset, const NormStats& stats) {
  ModelBundle b;
  b.norm_mean.assign(stats.mean.data(), stats.mean.data() + stats.mean.size());
  b.norm_std.assign(stats.std.data(), stats.std.data() + stats.std.size());
  b.activities = dataset.activities;
  b.emotions = dataset.emotions;
  b.skeleton = dataset.skeleton();
  b.frame_time = dataset.clips.empty() ? dataset.rig.frame_time : dataset.clips.front().frame_time;
  const FeatureLayout& L = dataset.rig.layout;
  nlohmann::json translations = nlohmann::json::array();
  for (const auto& t : dataset.rig.translations) translations.push_back({t.x(), t.y(), t.z()});
  nlohmann::json layout{{"features", "rot6d+trajectory"},
                        {"joints", L.joints},
                        {"dim", L.dim},
                        {"trajectory_joint", L.trajectory_joint},
                        {"rotation_offset", L.rotation_offset},
                        {"velocity_offset", L.velocity_offset},
                        {"height_offset", L.height_offset},
                        {"yaw_velocity_offset", L.yaw_velocity_offset},
                        {"translations", translations}};
  // Written only when known, so that a file of a legless skeleton keeps the
  // layout it always had.
  if (dataset.rig.floor) layout["floor"] = *dataset.rig.floor;
  b.feature_layout = layout.dump();
  return b;
}

NormStats norm_stats(const ModelBundle& b) {
  NormStats s;
  s.mean = Eigen::Map<const Eigen::VectorXf>(b.norm_mean.data(), static_cast<Eigen::Index>(b.norm_mean.size()));
  s.std = Eigen::Map<const Eigen::VectorXf>(b.norm_std.data(), static_cast<Eigen::Index>(b.norm_std.size()));
  return s;
}

FeatureRig model_rig(const ModelBundle& b, const std::string& name) {
  FeatureRig rig;
  try {
    const auto j = nlohmann::json::parse(b.feature_layout);
    const int joints = j.at("joints").get<int>();
    const int traj = j.at("trajectory_joint").get<int>();
    if (joints != b.skeleton.joint_count() || traj < 0 || traj >= joints)
      throw Error(name + ": the model's feature layout does not match its skeleton");
    rig.layout = make_feature_layout(joints, traj);
    if (rig.layout.dim != b.model.config.D || j.at("dim").get<int>() != rig.layout.dim)
      throw Error(name + ": the model's feature layout has D = " + std::to_string(rig.layout.dim) +
                  ", its network D = " + std::to_string(b.model.config.D));
    for (const auto& t : j.at("translations")) {
      const auto v = t.get<std::vector<float>>();
      if (v.size() != 3) throw Error(name + ": a rig translation is not 3 numbers");
      rig.translations.emplace_back(v[0], v[1], v[2]);
    }
    if (static_cast<int>(rig.translations.size()) != joints)
      throw Error(name + ": the model's rig has " + std::to_string(rig.translations.size()) +
                  " translations for " + std::to_string(joints) + " joints");
    if (const auto f = j.find("floor"); f != j.end()) {
      const float floor = f->get<float>();
      if (!std::isfinite(floor)) throw Error(name + ": the model's floor height is not a number");
      rig.floor = floor;
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(name + ": the model has no usable feature layout (" + e.what() + ")");
  }
  rig.skeleton = b.skeleton;
  rig.frame_time = b.frame_time;
  return rig;
}

}  // namespace saae
