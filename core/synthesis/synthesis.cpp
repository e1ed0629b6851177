#include "core/synthesis/synthesis.h"

#include <functional>
#include <optional>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>

#include "core/data/dataset.h"
#include "core/base/error.h"
#include "core/model/training_data.h"

namespace saae {

namespace {

std::string lower(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

// The blend that is meant: mix 0 (or no second emotion, or the same one) is
// the pair alone, mix 1 is the second emotion alone, so that both ends
// decode exactly what the unblended labels do. Returns the emotion and
// leaves `mix` > 0 only for a real blend.
int blend_ends(const ModelConfig& cfg, int emotion, int emotion_b, float& mix) {
  if (!(mix >= 0.0f && mix <= 1.0f)) throw Error("an emotion blend's mix must lie in [0, 1]");
  if (emotion_b < 0 || emotion_b == emotion || mix == 0.0f || cfg.E == 0) {
    mix = 0.0f;
    return emotion;
  }
  if (emotion_b >= cfg.E) throw Error("the blend's emotion is outside the model's classes");
  if (mix == 1.0f) {
    mix = 0.0f;
    return emotion_b;
  }
  return emotion;
}

// One-hot conditions (n, C) for one label pair, the emotion's part blended
// with emotion_b by mix (0: none; from blend_ends); empty when C = 0.
std::vector<float> conditions(const ModelConfig& cfg, int activity, int emotion, int n, int emotion_b = -1,
                              float mix = 0) {
  const int C = cfg.C();
  std::vector<float> c(static_cast<std::size_t>(n) * C, 0.0f);
  if (C == 0) return c;
  if (activity < 0 || activity >= cfg.A || emotion < 0 || emotion >= cfg.E)
    throw Error("labels outside the model's classes");
  for (int b = 0; b < n; ++b) {
    c[static_cast<std::size_t>(b) * C + activity] = 1.0f;
    if (mix > 0.0f) {
      c[static_cast<std::size_t>(b) * C + cfg.A + emotion] = 1.0f - mix;
      c[static_cast<std::size_t>(b) * C + cfg.A + emotion_b] = mix;
    } else {
      c[static_cast<std::size_t>(b) * C + cfg.A + emotion] = 1.0f;
    }
  }
  return c;
}

const float* or_null(const std::vector<float>& v) { return v.empty() ? nullptr : v.data(); }

int mixture_mode(const ModelConfig& cfg, int activity, int emotion) {
  return activity * std::max(cfg.E, 1) + emotion;
}

}  // namespace

int find_label(const std::vector<std::string>& names, const std::string& value,
               const std::string& kind) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (lower(names[i]) == lower(value)) return static_cast<int>(i);
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  // "activity" -> "activities", "emotion" -> "emotions".
  const std::string kinds =
      !kind.empty() && kind.back() == 'y' ? kind.substr(0, kind.size() - 1) + "ies" : kind + "s";
  throw Error("unknown " + kind + " '" + value + "'; known " + kinds + ": " +
              (known.empty() ? "(none)" : known));
}

int stitch_overlap(int T) { return T > 1 ? std::max(1, T / 4) : 0; }

std::vector<int> window_starts(int frames, int T, int overlap) {
  std::vector<int> starts{0};
  if (frames <= T) return starts;
  const int hop = std::max(1, T - overlap);
  while (starts.back() + T < frames) starts.push_back(std::min(starts.back() + hop, frames - T));
  return starts;
}

FeatureMatrix stitch_windows(const float* y, const std::vector<int>& starts, int T, int D,
                             int frames) {
  FeatureMatrix out = FeatureMatrix::Zero(frames, D);
  Eigen::VectorXf weight = Eigen::VectorXf::Zero(frames);
  const int n = static_cast<int>(starts.size());
  // A window that overlaps the one before by more than stitch_lead(T)
  // frames comes in after its first `lead` frames, where the decoder has
  // not yet settled (the one before holds them alone).
  const int lead = stitch_lead(T);
  const auto skipped = [&](int overlap) { return overlap > lead ? lead : 0; };
  for (int k = 0; k < n; ++k) {
    const int ovl_prev = k > 0 ? std::max(0, starts[k - 1] + T - starts[k]) : 0;
    const int ovl_next = k + 1 < n ? std::max(0, starts[k] + T - starts[k + 1]) : 0;
    const int in = skipped(ovl_prev), out_skip = skipped(ovl_next);
    for (int t = in; t < T; ++t) {
      const int f = starts[k] + t;
      if (f >= frames) break;
      // Complementary linear ramps: in an overlap of O frames, of which the
      // incoming window skips L, the weights of the two windows add up to
      // one over the last O - L.
      const float w =
          std::min({1.0f, static_cast<float>(t - in + 1) / static_cast<float>(ovl_prev - in + 1),
                    static_cast<float>(T - t) / static_cast<float>(ovl_next - out_skip + 1)});
      out.row(f) += w * Eigen::Map<const Eigen::RowVectorXf>(
                            y + (static_cast<std::size_t>(k) * T + t) * D, D);
      weight(f) += w;
    }
  }
  for (int f = 0; f < frames; ++f)
    if (weight(f) > 0) out.row(f) /= weight(f);
  return out;
}

int stitch_reach(int T) { return std::min(T / 2, T - 2 * stitch_overlap(T)); }

int stitch_lead(int T) {
  return std::min(T / 16, stitch_reach(T));
}

int aligned_window_count(int frames, int T) {
  // The first window gives T - lead frames; each after it at least
  // T - overlap - reach: it may skip `reach` of its first frames.
  const int first = T - stitch_lead(T);
  if (frames <= first) return 1;
  const int least = std::max(1, T - stitch_overlap(T) - stitch_reach(T));
  return 1 + (frames - first + least - 1) / least;
}

FeatureMatrix aligned_stitch(const std::function<const float*(int)>& window, int n, int T, int D, int frames) {
  const int overlap = stitch_overlap(T);
  const int reach = stitch_reach(T);
  const int lead = stitch_lead(T);
  const auto frame = [&](int k, int t) {
    return Eigen::Map<const Eigen::RowVectorXf>(window(k) + static_cast<std::size_t>(t) * D, D);
  };
  FeatureMatrix out = FeatureMatrix::Zero(frames, D);
  Eigen::VectorXf weight = Eigen::VectorXf::Zero(frames);
  // Window k's frames first..T-1 land at out frames from `at` on. No
  // window's first `lead` frames are used (stitch_lead).
  int first = lead, at = 0;
  for (int k = 0; k < n; ++k) {
    int next_first = lead;
    const bool last = k + 1 == n || at + (T - first) >= frames;
    if (!last) {
      // Skip the next window's first frames, so that the frames it cross-
      // fades in over are the ones that best continue this window's last.
      // (Cutting this window's end instead would give the same shifts and
      // waste the same frames.) Ties go to the smaller skip.
      double best = 0;
      for (int skip = lead; skip <= reach; ++skip) {
        double cost = 0;
        for (int i = 0; i < overlap; ++i)
          cost += (frame(k, T - overlap + i) - frame(k + 1, skip + i)).cast<double>().squaredNorm();
        if (skip == lead || cost < best) {
          best = cost;
          next_first = skip;
        }
      }
    }
    const int in = k > 0 ? overlap : 0, out_ramp = last ? 0 : overlap;
    for (int t = first; t < T; ++t) {
      const int f = at + (t - first);
      if (f >= frames) break;
      // Complementary smoothstep ramps: the weights still add up to one
      // (smoothstep(1 - w) = 1 - smoothstep(w)), and their slope starts and
      // ends at zero, so a join turns the clip's velocity gently instead of
      // at once on its first and last frames. With linear ramps those two
      // frames were the 30 s clips' acceleration peaks on slow motion (a
      // tired bow's arms) and failed the check (README).
      float w = 1.0f;
      if (t - first < in) w = std::min(w, static_cast<float>(t - first + 1) / static_cast<float>(in + 1));
      if (T - t <= out_ramp) w = std::min(w, static_cast<float>(T - t) / static_cast<float>(out_ramp + 1));
      w = w * w * (3.0f - 2.0f * w);
      out.row(f) += w * frame(k, t);
      weight(f) += w;
    }
    if (last) {
      if (at + (T - first) < frames)
        throw Error("aligned_stitch: " + std::to_string(n) + " windows cover " + std::to_string(at + T - first) +
                    " of " + std::to_string(frames) + " frames");
      break;
    }
    at += T - first - overlap;
    first = next_first;
  }
  for (int f = 0; f < frames; ++f)
    if (weight(f) > 0) out.row(f) /= weight(f);
  return out;
}

FeatureMatrix aligned_stitch(const float* y, int n, int T, int D, int frames) {
  return aligned_stitch([&](int k) { return y + static_cast<std::size_t>(k) * T * D; }, n, T, D, frames);
}

int window_count(const ModelBundle& bundle, int frames) {
  return aligned_window_count(frames, bundle.model.config.T);
}

std::vector<float> latent_path(const ModelBundle& bundle, std::mt19937_64& rng, int activity,
                               int emotion, int n, int emotion_b, float mix) {
  const ModelConfig& cfg = bundle.model.config;
  const int Z = cfg.Z;
  emotion = blend_ends(cfg, emotion, emotion_b, mix);
  if (cfg.kind == ModelKind::seq2seq && !bundle.gaussian)
    throw Error("this Seq2Seq model has no fitted latent Gaussian to sample from");
  // A walk on great circles: anchors e_j ~ N(0, I), and code k is
  // cos(phi) e_j + sin(phi) e_{j+1} with phi going from 0 to pi/2 over
  // kSteps windows. Each code is again N(0, I) distributed (the two weights'
  // squares add up to one) and consecutive codes are close.
  constexpr int kSteps = 4;
  std::normal_distribution<float> normal(0.0f, 1.0f);
  const int anchors = n / kSteps + 2;
  std::vector<Eigen::VectorXf> e(static_cast<std::size_t>(anchors));
  for (auto& a : e) {
    a.resize(Z);
    for (int i = 0; i < Z; ++i) a(i) = normal(rng);
  }
  Eigen::VectorXf mean = Eigen::VectorXf::Zero(Z);
  Eigen::VectorXf scale = Eigen::VectorXf::Ones(Z);
  if (cfg.kind == ModelKind::csaae && bundle.label_latents) {
    mean = label_latent_mean(*bundle.label_latents, activity, emotion);
    if (mix > 0.0f) mean = (1.0f - mix) * mean + mix * label_latent_mean(*bundle.label_latents, activity, emotion_b);
    scale = bundle.label_latents->std;
  } else if (cfg.kind != ModelKind::seq2seq && cfg.prior == PriorKind::mixture) {
    mean = mixture_mode_mean(cfg, mixture_mode(cfg, activity, emotion));
    if (mix > 0.0f) mean = (1.0f - mix) * mean + mix * mixture_mode_mean(cfg, mixture_mode(cfg, activity, emotion_b));
    scale.setConstant(0.5f);  // the mixture modes' standard deviation (core/model/saae_model.h)
  }
  std::vector<float> codes(static_cast<std::size_t>(n) * Z);
  for (int k = 0; k < n; ++k) {
    const int j = k / kSteps;
    const float phi = static_cast<float>(k % kSteps) / kSteps * std::numbers::pi_v<float> / 2;
    const Eigen::VectorXf eps = std::cos(phi) * e[j] + std::sin(phi) * e[j + 1];
    Eigen::VectorXf z;
    if (cfg.kind == ModelKind::seq2seq) z = bundle.gaussian->mean + bundle.gaussian->chol * eps;
    else z = mean + scale.cwiseProduct(eps);
    Eigen::Map<Eigen::VectorXf>(codes.data() + static_cast<std::size_t>(k) * Z, Z) = z;
  }
  return codes;
}

FeatureMatrix decode_frames(const ModelBundle& bundle, const std::vector<float>& codes,
                            int activity, int emotion, int frames, int emotion_b, float mix) {
  const ModelConfig& cfg = bundle.model.config;
  emotion = blend_ends(cfg, emotion, emotion_b, mix);
  if (frames < 1) throw Error("the number of frames must be positive");
  const int n = aligned_window_count(frames, cfg.T);
  std::vector<float> z(static_cast<std::size_t>(n) * cfg.Z);
  if (codes.size() == static_cast<std::size_t>(cfg.Z)) {
    for (int k = 0; k < n; ++k) std::copy(codes.begin(), codes.end(), z.begin() + k * cfg.Z);
  } else if (codes.size() == z.size()) {
    z = codes;
  } else {
    throw Error("decode_frames: " + std::to_string(codes.size() / std::max(cfg.Z, 1)) +
                " codes for " + std::to_string(n) + " windows");
  }
  const std::vector<float> c = conditions(cfg, activity, emotion, n, emotion_b, mix);
  // The windows are decoded as the joins reach them, in batches that grow
  // from what the clip needs when no join skips a frame: n covers the worst
  // case, which a clip seldom comes near. Each window decodes alone (a
  // batch's windows do not mix), so the batches change no frame.
  const std::size_t window_size = static_cast<std::size_t>(cfg.T) * cfg.D;
  std::vector<float> y(static_cast<std::size_t>(n) * window_size);
  const int C = cfg.C();
  int decoded = 0;
  int batch = static_cast<int>(window_starts(frames, cfg.T, stitch_overlap(cfg.T)).size());
  Workspace ws;
  const auto window = [&](int k) {
    while (k >= decoded) {
      const int count = std::min(n - decoded, std::max(batch, 1));
      decode(bundle.model, z.data() + static_cast<std::size_t>(decoded) * cfg.Z,
             c.empty() ? nullptr : c.data() + static_cast<std::size_t>(decoded) * C, count, cfg.T,
             y.data() + decoded * window_size, ws);
      decoded += count;
      batch = std::max(1, decoded / 2);
    }
    return static_cast<const float*>(y.data() + k * window_size);
  };
  return aligned_stitch(window, n, cfg.T, cfg.D, frames);
}

ClipCodes encode_frames(const ModelBundle& bundle, const FeatureMatrix& x, int activity,
                        int emotion) {
  const ModelConfig& cfg = bundle.model.config;
  const int frames = static_cast<int>(x.rows());
  if (frames < cfg.T)
    throw Error("the clip has " + std::to_string(frames) + " frames; the model's windows need " +
                std::to_string(cfg.T));
  ClipCodes out;
  out.starts = window_starts(frames, cfg.T, stitch_overlap(cfg.T));
  const int n = static_cast<int>(out.starts.size());
  std::vector<float> windows(static_cast<std::size_t>(n) * cfg.T * cfg.D);
  for (int k = 0; k < n; ++k)
    std::copy_n(x.data() + static_cast<std::size_t>(out.starts[k]) * cfg.D,
                static_cast<std::size_t>(cfg.T) * cfg.D,
                windows.data() + static_cast<std::size_t>(k) * cfg.T * cfg.D);
  const std::vector<float> c = conditions(cfg, activity, emotion, n);
  out.z.resize(static_cast<std::size_t>(n) * cfg.Z);
  Workspace ws;
  encode(bundle.model, windows.data(), or_null(c), n, cfg.T, out.z.data(), ws);
  return out;
}

FeatureMatrix clip_features(const ModelBundle& bundle, const Motion& motion,
                            const std::string& name, int min_frames) {
  const Skeleton& want = bundle.skeleton;
  bool same = motion.skeleton.joint_count() == want.joint_count();
  for (int j = 0; same && j < want.joint_count(); ++j)
    same = motion.skeleton.joints[j].name == want.joints[j].name &&
           motion.skeleton.joints[j].parent == want.joints[j].parent;
  if (!same)
    throw Error(name + ": its skeleton (" + std::to_string(motion.skeleton.joint_count()) +
                " joints) is not the model's (" + std::to_string(want.joint_count()) +
                " joints with the training clips' names)");
  const FeatureRig rig = model_rig(bundle, name);
  if (motion.frames < min_frames)
    throw Error(name + ": the clip has " + std::to_string(motion.frames) + " frames; " +
                (min_frames >= bundle.model.config.T
                     ? "the model's windows need " + std::to_string(min_frames)
                     : "it needs at least " + std::to_string(min_frames) +
                           ", half of the model's windows of " +
                           std::to_string(bundle.model.config.T)));
  FeatureMatrix x = motion_to_features(motion, rig.layout.trajectory_joint);
  const NormStats stats = norm_stats(bundle);
  normalise(x, stats);
  return x;
}

FeatureMatrix restyle_frames(const ModelBundle& bundle, const FeatureMatrix& x, int from_activity,
                             int from_emotion, int to_activity, int to_emotion) {
  const ModelConfig& cfg = bundle.model.config;
  const bool mixture = cfg.kind != ModelKind::seq2seq && cfg.prior == PriorKind::mixture;
  if (cfg.kind != ModelKind::csaae && !mixture)
    throw Error(std::string("a ") + std::string(model_kind_name(cfg.kind)) +
                " model with a Gaussian prior has no notion of labels to restyle with; train a "
                "csaae model or use --prior mixture");
  const int n = static_cast<int>(x.rows());
  if (n < restyle_min_frames(cfg.T))
    throw Error("the clip has " + std::to_string(n) + " frames; restyling needs at least " +
                std::to_string(restyle_min_frames(cfg.T)) + ", half of the model's windows of " +
                std::to_string(cfg.T));
  // The clip is read with its first frame held for stitch_lead(T) frames
  // before it, which are dropped again: the first window's decoder settles
  // over them instead of over the clip's first frames. A clip shorter than a
  // window is held to one, standing in its last pose after it, as training
  // holds a short take (make_windows).
  const int lead = stitch_lead(cfg.T), tail = std::max(0, cfg.T - lead - n);
  FeatureMatrix held(lead + n + tail, x.cols());
  if (tail > 0) {
    const NormStats stats = norm_stats(bundle);
    held << x.topRows(1).replicate(lead, 1),
        held_frames(x, n + tail, 0, model_rig(bundle, "the model").layout, &stats);
  } else {
    held << x.topRows(1).replicate(lead, 1), x;
  }
  ClipCodes codes = encode_frames(bundle, held, from_activity, from_emotion);
  // The codes of a label pair sit around its centre (its mode, or for a
  // csaae with label latents the mean of its training codes): move them by
  // the difference of the two centres.
  std::optional<Eigen::VectorXf> shift;
  if (cfg.kind == ModelKind::csaae && bundle.label_latents)
    shift = label_latent_shift(*bundle.label_latents, from_activity, from_emotion, to_activity, to_emotion);
  else if (mixture && cfg.kind != ModelKind::csaae)
    shift = mixture_mode_mean(cfg, mixture_mode(cfg, to_activity, to_emotion)) -
            mixture_mode_mean(cfg, mixture_mode(cfg, from_activity, from_emotion));
  if (shift)
    for (std::size_t k = 0; k < codes.starts.size(); ++k)
      Eigen::Map<Eigen::VectorXf>(codes.z.data() + k * cfg.Z, cfg.Z) += *shift;
  const int windows = static_cast<int>(codes.starts.size());
  const std::vector<float> c = conditions(cfg, to_activity, to_emotion, windows);
  std::vector<float> y(static_cast<std::size_t>(windows) * cfg.T * cfg.D);
  Workspace ws;
  decode(bundle.model, codes.z.data(), or_null(c), windows, cfg.T, y.data(), ws);
  return stitch_windows(y.data(), codes.starts, cfg.T, cfg.D, static_cast<int>(held.rows()))
      .middleRows(lead, n);
}

Motion features_to_clip(const ModelBundle& bundle, const FeatureMatrix& normalised,
                        const FeatureRig& rig, const TrajectoryStart& start) {
  FeatureMatrix x = normalised;
  const NormStats stats = norm_stats(bundle);
  denormalise(x, stats);
  return features_to_motion(x, rig, start);
}

}  // namespace saae
