// core/model/detail_noise.cpp: the detail's autoregressive fit and its sampling.
#include "core/model/detail_noise.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/base/error.h"
#include "core/data/features.h"
#include "core/model/trainer.h"
#include "core/motion/foot_contacts.h"

namespace saae {

namespace {

// Sums of one label pair's windows, per feature: the fast part's lag-0 to
// lag-kDetailOrder products, the data's less the reconstructions'.
struct DetailSums {
  // (D, kDetailOrder + 1): lag k of feature d at d * (order + 1) + k.
  std::vector<double> lag;
  double frames = 0;
  int windows = 0;
  explicit DetailSums(int D) : lag(static_cast<std::size_t>(D) * (kDetailOrder + 1)) {}
  void add(const DetailSums& o) {
    for (std::size_t i = 0; i < lag.size(); ++i) lag[i] += o.lag[i];
    frames += o.frames, windows += o.windows;
  }
};

// A signal's fast part: what a Gaussian of kDetailSeconds leaves of it.
std::vector<float> fast_part(std::vector<float> v, float fps) {
  const std::vector<float> slow = smooth_values(v, fps, kDetailSeconds);
  for (std::size_t t = 0; t < v.size(); ++t) v[t] -= slow[t];
  return v;
}

// The AR coefficients of autocovariances g[0..p] by Levinson-Durbin, into
// out[0..p): a_1..a_p, then out[p] the innovation's standard deviation. The
// recursion stops at the last order whose reflection coefficient is inside
// (-1, 1) by a margin (higher coefficients 0): a sequence of lags that no
// stationary process has (the difference of two estimates may be one) still
// gives a stationary process, of the lags it can match.
void levinson(const double* g, int p, float* out) {
  std::vector<double> a(static_cast<std::size_t>(p) + 1, 0.0), prev;
  double err = g[0];
  for (int m = 1; m <= p && err > 0; ++m) {
    double acc = g[m];
    for (int k = 1; k < m; ++k) acc -= a[k] * g[m - k];
    const double refl = acc / err;
    if (!(std::abs(refl) < 0.99)) break;
    prev = a;
    a[m] = refl;
    for (int k = 1; k < m; ++k) a[k] = prev[k] - refl * prev[m - k];
    err *= 1 - refl * refl;
  }
  for (int k = 1; k <= p; ++k) out[k - 1] = static_cast<float>(a[k]);
  out[p] = static_cast<float>(std::sqrt(std::max(0.0, err)));
}

// The reflection coefficients of AR coefficients a_1..a_p (Levinson's
// recursion run backwards); the process is stationary when all lie inside
// (-1, 1).
bool stationary(const float* a, int p) {
  std::vector<double> c(a, a + p);
  for (int m = p; m >= 1; --m) {
    const double k = c[m - 1];
    if (!(std::abs(k) < 1)) return false;
    std::vector<double> lower(static_cast<std::size_t>(m) - 1);
    for (int i = 1; i < m; ++i) lower[i - 1] = (c[i - 1] + k * c[m - i - 1]) / (1 - k * k);
    c = lower;
  }
  return true;
}

}  // namespace

DetailNoise empty_detail(int A, int E, int D) {
  DetailNoise out;
  out.A = std::max(A, 1), out.E = std::max(E, 1), out.D = std::max(D, 0);
  out.ar.assign(static_cast<std::size_t>(out.A) * out.E * out.D * kDetailStride, 0.0f);
  return out;
}

std::vector<bool> detail_features(const Skeleton& skeleton, int trajectory_joint, int D) {
  const int J = skeleton.joint_count();
  if (J < 1 || trajectory_joint < 0 || trajectory_joint >= J)
    return std::vector<bool>(std::max(D, 0), true);
  const FeatureLayout layout = make_feature_layout(J, trajectory_joint);
  if (layout.dim != D) return std::vector<bool>(std::max(D, 0), true);
  std::vector<bool> out(D, false);
  std::vector<bool> carrier(J, false);
  for (int j = trajectory_joint; j >= 0; j = skeleton.joints[j].parent) carrier[j] = true;
  for (int j = 0; j < J; ++j)
    if (!carrier[j])
      for (int k = 0; k < 6; ++k) out[layout.rotation(j) + k] = true;
  return out;
}

DetailNoise fit_detail_noise(const SaaeModel& model, const WindowSet& w, int A, int E, float fps,
                             const std::vector<bool>& shaken) {
  const ModelConfig& cfg = model.config;
  if (static_cast<int>(shaken.size()) != cfg.D)
    throw Error("detail noise: " + std::to_string(shaken.size()) +
                " feature flags for a model of D = " + std::to_string(cfg.D));
  if (w.count() > 0 && (w.T != cfg.T || w.D != cfg.D))
    throw Error("detail noise: windows of " + std::to_string(w.T) + "x" + std::to_string(w.D) +
                ", the model's are " + std::to_string(cfg.T) + "x" + std::to_string(cfg.D));
  DetailNoise out = empty_detail(A, E, cfg.D);
  const int T = cfg.T, D = cfg.D, P = out.A * out.E;
  const int margin = std::max(2, T / 8);
  std::vector<DetailSums> sums(static_cast<std::size_t>(P), DetailSums(D));

  // Each window reconstructed (encoded and decoded with its own labels), in batches.
  Workspace ws;
  std::vector<float> z, y, column(T);
  for_each_batch(cfg, w, cfg.B,
                 [&](int first, int nb, const std::vector<float>& x, const std::vector<float>& c) {
                   z.resize(static_cast<std::size_t>(nb) * cfg.Z);
                   y.resize(x.size());
                   encode(model, x.data(), c.empty() ? nullptr : c.data(), nb, T, z.data(), ws);
                   decode(model, z.data(), c.empty() ? nullptr : c.data(), nb, T, y.data(), ws);
                   for (int b = 0; b < nb; ++b) {
                     const int a = std::clamp(w.activity[first + b], 0, out.A - 1),
                               e = std::clamp(w.emotion[first + b], 0, out.E - 1);
                     DetailSums& s = sums[static_cast<std::size_t>(a) * out.E + e];
                     const std::size_t base = static_cast<std::size_t>(b) * T * D;
                     for (int d = 0; d < D; ++d) {
                       if (!shaken[d]) continue;
                       for (int t = 0; t < T; ++t)
                         column[t] = x[base + static_cast<std::size_t>(t) * D + d];
                       const std::vector<float> fx = fast_part(column, fps);
                       for (int t = 0; t < T; ++t)
                         column[t] = y[base + static_cast<std::size_t>(t) * D + d];
                       const std::vector<float> fy = fast_part(column, fps);
                       double* lag =
                           s.lag.data() + static_cast<std::size_t>(d) * (kDetailOrder + 1);
                       for (int t = margin + kDetailOrder; t < T - margin; ++t)
                         for (int k = 0; k <= kDetailOrder; ++k)
                           lag[k] += double(fx[t]) * fx[t - k] - double(fy[t]) * fy[t - k];
                     }
                     s.frames += std::max(0, T - 2 * margin - kDetailOrder);
                     s.windows += 1;
                   }
                 });

  DetailSums all(D);
  for (const DetailSums& s : sums) all.add(s);
  for (int p = 0; p < P; ++p) {
    const DetailSums& s = sums[p].windows >= 2 ? sums[p] : all;
    if (s.frames <= 0) continue;
    for (int d = 0; d < D; ++d) {
      // What the reconstructions lack: the data's autocovariances less
      // theirs, which carry the missing part's spectrum (the decoder may
      // have too much of the fastest motion and too little of the rest)
      // as well as its variance, up to the lag a third difference reads.
      double g[kDetailOrder + 1];
      for (int k = 0; k <= kDetailOrder; ++k)
        g[k] = s.lag[static_cast<std::size_t>(d) * (kDetailOrder + 1) + k] / s.frames;
      if (!(g[0] > 1e-12)) continue;  // the decoder has as much fast motion as the data
      levinson(g, kDetailOrder, out.ar.data() + (static_cast<std::size_t>(p) * D + d) * kDetailStride);
    }
  }
  return out;
}

bool detail_noise_valid(const DetailNoise& detail) {
  if (detail.A < 1 || detail.E < 1 || detail.D < 1 ||
      detail.ar.size() != static_cast<std::size_t>(detail.A) * detail.E * detail.D * kDetailStride)
    return false;
  for (std::size_t i = 0; i < detail.ar.size(); i += kDetailStride) {
    for (int k = 0; k < kDetailStride; ++k)
      if (!std::isfinite(detail.ar[i + k])) return false;
    if (detail.ar[i + kDetailOrder] < 0 || !stationary(&detail.ar[i], kDetailOrder)) return false;
  }
  return true;
}

void add_detail_noise(const DetailNoise& detail, int activity, int emotion, int emotion_b, float mix,
                      float* x, int frames, std::uint64_t seed) {
  if (frames <= 0 || detail.ar.empty()) return;
  const int D = detail.D;
  const int a = std::clamp(activity, 0, detail.A - 1);
  const float m = emotion_b >= 0 ? std::clamp(mix, 0.0f, 1.0f) : 0.0f;
  const std::pair<int, float> sources[2] = {{emotion, std::sqrt(1.0f - m)}, {emotion_b, std::sqrt(m)}};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  double past[kDetailOrder];
  for (const auto& [e, weight] : sources) {
    if (weight <= 0 || e < 0) continue;
    const float* ar = detail.pair(a, std::clamp(e, 0, detail.E - 1));
    for (int d = 0; d < D; ++d) {
      const float* c = ar + static_cast<std::size_t>(d) * kDetailStride;
      const double sigma = c[kDetailOrder];
      if (sigma <= 0) continue;
      // Run in from rest for kDetailBurnIn steps, so that the first frame
      // shakes as much as the rest (an AR(1) at the fit's bound of 0.99
      // forgets its start by a factor of e in a hundred steps).
      std::fill(past, past + kDetailOrder, 0.0);
      for (int t = -kDetailBurnIn; t < frames; ++t) {
        double v = sigma * normal(rng);
        for (int k = 0; k < kDetailOrder; ++k) v += c[k] * past[k];
        for (int k = kDetailOrder - 1; k > 0; --k) past[k] = past[k - 1];
        past[0] = v;
        if (t >= 0) x[static_cast<std::size_t>(t) * D + d] += static_cast<float>(weight * v);
      }
    }
  }
}

}  // namespace saae
