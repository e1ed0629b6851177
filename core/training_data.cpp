#include "core/training_data.h"

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace saae {

WindowSet make_window_set(const Dataset& dataset, const NormStats& stats, std::span<const int> clips,
                          int T, int stride) {
  const std::vector<Window> windows = make_windows(dataset, clips, T, stride);
  WindowSet w;
  w.T = T;
  w.D = dataset.dim();
  const int N = static_cast<int>(windows.size());
  w.x.resize(static_cast<std::size_t>(N) * T * w.D);
  w.activity.resize(static_cast<std::size_t>(N));
  w.emotion.resize(static_cast<std::size_t>(N));
  if (N > 0)
    fill_batch(dataset, stats, windows, w.x.data(), w.activity.data(), w.emotion.data());
  return w;
}

TrainingData make_training_data(const Dataset& dataset, int T, int stride, std::uint64_t seed) {
  if (dataset.clips.empty()) throw Error(dataset.source + ": the dataset has no clips");
  TrainingData d;
  d.split = split_by_clip(dataset, seed);
  if (d.split.train.empty()) {
    // Too few clips to split: train on all of them, without validation.
    d.split = {};
    for (int i = 0; i < static_cast<int>(dataset.clips.size()); ++i) d.split.train.push_back(i);
  }
  d.stats = compute_norm_stats(dataset, d.split.train);
  d.train = make_window_set(dataset, d.stats, d.split.train, T, stride);
  d.val = make_window_set(dataset, d.stats, d.split.val, T, stride);
  if (d.train.count() == 0)
    throw Error(dataset.source + ": no training clip has the " + std::to_string(T) +
                " frames a window needs");
  return d;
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
  b.feature_layout = nlohmann::json{{"features", "rot6d+trajectory"},
                                    {"joints", L.joints},
                                    {"dim", L.dim},
                                    {"trajectory_joint", L.trajectory_joint},
                                    {"rotation_offset", L.rotation_offset},
                                    {"velocity_offset", L.velocity_offset},
                                    {"height_offset", L.height_offset},
                                    {"yaw_velocity_offset", L.yaw_velocity_offset},
                                    {"translations", translations}}
                         .dump();
  return b;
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
  } catch (const nlohmann::json::exception& e) {
    throw Error(name + ": the model has no usable feature layout (" + e.what() + ")");
  }
  rig.skeleton = b.skeleton;
  rig.frame_time = b.frame_time;
  return rig;
}

}  // namespace saae
