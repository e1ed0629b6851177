#include "app/studio/studio_model.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>

#include "core/base/error.h"

namespace saae::app {

using nlohmann::json;

FeatureRig rig_of(const ModelBundle& bundle) {
  FeatureRig rig;
  rig.skeleton = bundle.skeleton;
  rig.frame_time = bundle.frame_time;
  const int J = bundle.skeleton.joint_count();
  int trajectory = 0;
  for (int j = 0; j < J; ++j)
    if (bundle.skeleton.has_position_channels(j)) {
      trajectory = j;
      break;
    }
  for (const Joint& joint : bundle.skeleton.joints) rig.translations.push_back(joint.offset);
  try {
    const json j = json::parse(bundle.feature_layout);
    if (j.contains("trajectory_joint")) trajectory = std::clamp(j.at("trajectory_joint").get<int>(), 0, std::max(J - 1, 0));
    if (j.contains("translations") && static_cast<int>(j.at("translations").size()) == J)
      for (int k = 0; k < J; ++k) {
        const auto& v = j.at("translations").at(k);
        rig.translations[k] = Eigen::Vector3f(v.at(0).get<float>(), v.at(1).get<float>(), v.at(2).get<float>());
      }
    if (j.contains("floor") && j.at("floor").is_number()) rig.floor = j.at("floor").get<float>();
  } catch (const std::exception&) {
    // Another tool's layout description: keep the skeleton's offsets.
  }
  rig.layout = make_feature_layout(J, trajectory);
  return rig;
}

bool compatible(const ModelBundle& bundle, const Dataset& dataset) {
  return bundle.model.config.D == dataset.dim() && bundle.activities == dataset.activities &&
         bundle.emotions == dataset.emotions;
}

std::vector<float> condition(const ModelConfig& config, int activity, int emotion_a, int emotion_b, float mix) {
  std::vector<float> c(static_cast<std::size_t>(config.C()), 0.0f);
  if (config.C() == 0) return c;
  mix = std::clamp(mix, 0.0f, 1.0f);
  if (activity >= 0 && activity < config.A) c[activity] = 1.0f;
  if (emotion_a >= 0 && emotion_a < config.E) c[config.A + emotion_a] += 1.0f - mix;
  if (emotion_b >= 0 && emotion_b < config.E) c[config.A + emotion_b] += mix;
  return c;
}

namespace {
// The clip's middle window; a clip shorter than T, down to T/2, held to
// one as training holds it (make_windows).
Window middle_window(const Dataset& dataset, int clip, int T) {
  const int frames = dataset.clips.at(static_cast<std::size_t>(clip)).frames;
  if (2 * frames < T)
    throw Error(dataset.clips[clip].name + ": " + std::to_string(frames) +
                " frames, shorter than half the model's window of " + std::to_string(T));
  if (frames < T) return make_windows(dataset, std::span<const int>(&clip, 1), T, T).front();
  return Window{clip, (frames - T) / 2, T};
}
}  // namespace

Motion decode_motion(const ModelBundle& bundle, const std::vector<float>& z, const std::vector<float>& c,
                     int frames, float frame_time, Workspace& ws) {
  const ModelConfig& cfg = bundle.model.config;
  if (static_cast<int>(z.size()) != cfg.Z) throw Error("generate: the code has " + std::to_string(z.size()) +
                                                       " values, the model expects " + std::to_string(cfg.Z));
  if (static_cast<int>(c.size()) != cfg.C()) throw Error("generate: wrong label vector size");
  frames = std::max(frames, 2);
  FeatureMatrix y(frames, cfg.D);
  decode(bundle.model, z.data(), c.empty() ? nullptr : c.data(), 1, frames, y.data(), ws);
  if (static_cast<int>(bundle.norm_mean.size()) == cfg.D && static_cast<int>(bundle.norm_std.size()) == cfg.D)
    for (int f = 0; f < frames; ++f)
      for (int d = 0; d < cfg.D; ++d) y(f, d) = y(f, d) * bundle.norm_std[d] + bundle.norm_mean[d];
  FeatureRig rig = rig_of(bundle);
  rig.frame_time = frame_time;
  Motion m = features_to_motion(y, rig);
  m.frame_time = frame_time;
  return m;
}

EncodedClip encode_clip(const ModelBundle& bundle, const Dataset& dataset, int clip, Workspace& ws) {
  const ModelConfig& cfg = bundle.model.config;
  if (clip < 0 || clip >= static_cast<int>(dataset.clips.size())) throw Error("encode: no such clip");
  if (!compatible(bundle, dataset)) throw Error("encode: the model was trained on other features or labels");
  const Window w = middle_window(dataset, clip, cfg.T);
  std::vector<float> x(static_cast<std::size_t>(cfg.T) * cfg.D);
  int a = 0, e = 0;
  fill_batch(dataset, norm_stats(bundle), std::span<const Window>(&w, 1), x.data(), &a, &e);
  const std::vector<float> c = condition(cfg, a, e, e, 0);
  EncodedClip out;
  out.z.resize(static_cast<std::size_t>(cfg.Z));
  encode(bundle.model, x.data(), c.empty() ? nullptr : c.data(), 1, cfg.T, out.z.data(), ws);
  const Clip& cl = dataset.clips[clip];
  FeatureMatrix raw = window_features(dataset, w);
  out.original = features_to_motion(raw, clip_rig(dataset, clip));
  out.original.frame_time = cl.frame_time;
  return out;
}

std::vector<float> label_centre(const ModelBundle& bundle, int activity, int emotion_a, int emotion_b, float mix) {
  const ModelConfig& cfg = bundle.model.config;
  Eigen::VectorXf centre = Eigen::VectorXf::Zero(cfg.Z);
  if (cfg.kind == ModelKind::csaae && bundle.label_latents) {
    const LabelLatents& l = *bundle.label_latents;
    centre = label_latent_mean(l, activity, emotion_a);
    if (mix > 0.0f && emotion_b != emotion_a)
      centre = (1.0f - mix) * centre + mix * label_latent_mean(l, activity, emotion_b);
  } else if (cfg.kind == ModelKind::seq2seq && bundle.gaussian) {
    centre = bundle.gaussian->mean;
  }
  return {centre.data(), centre.data() + centre.size()};
}

void move_with_labels(std::vector<float>& z, const std::vector<float>& from, const std::vector<float>& to) {
  if (from.size() != z.size() || to.size() != z.size()) return;
  for (std::size_t i = 0; i < z.size(); ++i) z[i] += to[i] - from[i];
}

std::vector<float> sample_code(const ModelBundle& bundle, int activity, int emotion_a, int emotion_b, float mix,
                               std::uint64_t seed) {
  const ModelConfig& cfg = bundle.model.config;
  std::mt19937_64 rng(seed);
  std::vector<float> z(static_cast<std::size_t>(cfg.Z));
  if (cfg.kind == ModelKind::csaae && bundle.label_latents) {
    sample_label_latents(*bundle.label_latents, rng, &activity, &emotion_a, 1, z.data());
    // Drawn around (activity, emotion_a); move it to the blend's centre.
    move_with_labels(z, label_centre(bundle, activity, emotion_a, emotion_a, 0.0f),
                     label_centre(bundle, activity, emotion_a, emotion_b, mix));
  } else if (cfg.kind == ModelKind::seq2seq && bundle.gaussian) {
    sample(*bundle.gaussian, rng, 1, z.data());
  } else {
    sample_prior(cfg, rng, &activity, &emotion_a, 1, z.data());
  }
  return z;
}

LatentMap latent_map(const ModelBundle& bundle, const Dataset& dataset, bool fit_labels) {
  const ModelConfig& cfg = bundle.model.config;
  LatentMap map;
  if (!compatible(bundle, dataset)) return map;
  // Clips shorter than half the window have no code (the demo has none).
  std::vector<Window> usable;
  for (int i = 0; i < static_cast<int>(dataset.clips.size()); ++i)
    if (2 * dataset.clips[i].frames >= cfg.T) {
      usable.push_back(middle_window(dataset, i, cfg.T));
      map.clips.push_back(i);
    }
  if (usable.empty()) return map;
  // One window per clip, laid end to end: window i starts at row i * T.
  WindowSet set;
  set.T = cfg.T;
  set.D = cfg.D;
  set.frames.resize(usable.size() * static_cast<std::size_t>(cfg.T) * cfg.D);
  std::vector<int> activity(usable.size()), emotion(usable.size());
  fill_batch(dataset, norm_stats(bundle), usable, set.frames.data(), activity.data(), emotion.data());
  for (std::size_t i = 0; i < usable.size(); ++i)
    set.add_window(static_cast<std::int64_t>(i) * cfg.T, activity[i], emotion[i]);
  map.codes = encode_windows(bundle.model, set);
  const std::vector<float>& codes = map.codes;
  map.pca = bundle.pca ? *bundle.pca : fit_latent_pca(codes.data(), static_cast<int>(usable.size()), cfg.Z);
  if (fit_labels && cfg.kind == ModelKind::csaae && usable.size() >= 2)
    map.label_latents = fit_label_latents(codes.data(), activity.data(), emotion.data(),
                                          static_cast<int>(usable.size()), cfg.A, cfg.E, cfg.Z);
  return map;
}

Motion clip_motion(const Dataset& dataset, int clip) {
  const Clip& c = dataset.clips.at(static_cast<std::size_t>(clip));
  if (c.motion) return *c.motion;
  Motion m = features_to_motion(c.features, clip_rig(dataset, clip), c.start);
  m.frame_time = c.frame_time;
  return m;
}

}  // namespace saae::app
