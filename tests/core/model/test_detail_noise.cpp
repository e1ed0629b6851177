#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "core/base/safetensors.h"
#include "core/data/demo_corpus.h"
#include "core/model/detail_noise.h"
#include "core/model/model_file.h"
#include "core/model/trainer.h"
#include "tests/core/tiny_model_fixtures.h"

using namespace saae;

namespace {

// Variance and lag-1 correlation of column d of x (frames, D).
struct Moments {
  double var = 0, rho1 = 0, rho2 = 0;
};
Moments moments(const std::vector<float>& x, int frames, int D, int d) {
  double mean = 0;
  for (int t = 0; t < frames; ++t) mean += x[size_t(t) * D + d];
  mean /= frames;
  double v = 0, c = 0, c2 = 0;
  for (int t = 0; t < frames; ++t) {
    const double a = x[size_t(t) * D + d] - mean;
    v += a * a;
    if (t > 0) c += a * (x[size_t(t - 1) * D + d] - mean);
    if (t > 1) c2 += a * (x[size_t(t - 2) * D + d] - mean);
  }
  return {v / frames, v > 0 ? c / v : 0, v > 0 ? c2 / v : 0};
}

// The stationary variance of x_t = a1 x_{t-1} + a2 x_{t-2} + sigma e_t.
double ar_variance(double a1, double a2, double sigma) {
  const double rho1 = a1 / (1 - a2), rho2 = a1 * rho1 + a2;
  return sigma * sigma / (1 - a1 * rho1 - a2 * rho2);
}

Dataset small_demo() {
  DemoCorpusOptions o;
  o.takes = 1;
  return make_demo_corpus(o);
}

// The moments of feature d of a pair's detail, drawn over a long clip.
Moments sampled(const DetailNoise& detail, int a, int e, int d) {
  const int F = 20000;
  std::vector<float> x(size_t(F) * detail.D, 0.0f);
  add_detail_noise(detail, a, e, -1, 0, x.data(), F, 11);
  return moments(x, F, detail.D, d);
}

DetailNoise two_pairs() {
  // One activity, two emotions, two features: emotion 0 shakes feature 0
  // with a resonance (a1 1.2, a2 -0.6), emotion 1 with a plain AR(1);
  // feature 1 never moves.
  DetailNoise d;
  d.A = 1, d.E = 2, d.D = 2;
  d.ar = {1.2f, -0.6f, 0, 0.5f, 0, 0, 0, 0, 0.5f, 0, 0, 1.0f, 0, 0, 0, 0};
  return d;
}

}  // namespace

TEST_CASE("detail noise is drawn with its process's variance and correlation, from the first frame",
          "[detail_noise]") {
  const DetailNoise d = two_pairs();
  REQUIRE(detail_noise_valid(d));
  const int F = 40000;
  std::vector<float> x(size_t(F) * 2, 0.0f);
  add_detail_noise(d, 0, 0, -1, 0, x.data(), F, 7);
  const Moments m = moments(x, F, 2, 0);
  CHECK(m.var == Approx(ar_variance(1.2, -0.6, 0.5)).epsilon(0.06));
  CHECK(m.rho1 == Approx(1.2 / 1.6).margin(0.02));
  CHECK(moments(x, F, 2, 1).var == 0.0);

  // The same seed draws the same noise, another seed other noise.
  std::vector<float> again(x.size(), 0.0f), other(x.size(), 0.0f);
  add_detail_noise(d, 0, 0, -1, 0, again.data(), F, 7);
  add_detail_noise(d, 0, 0, -1, 0, other.data(), F, 8);
  CHECK(again == x);
  CHECK(other != x);

  // The first frame already shakes as much as the rest: over many seeds
  // its variance is the stationary one (the process has run in).
  double first = 0;
  const int seeds = 4000;
  for (int s = 0; s < seeds; ++s) {
    float y[4] = {0, 0, 0, 0};
    add_detail_noise(d, 0, 0, -1, 0, y, 2, 100 + s);
    first += double(y[0]) * y[0];
  }
  CHECK(first / seeds == Approx(ar_variance(1.2, -0.6, 0.5)).epsilon(0.1));

  // Two emotions mixed half and half: the variance halfway between theirs.
  std::vector<float> mixed(x.size(), 0.0f);
  add_detail_noise(d, 0, 0, 1, 0.5f, mixed.data(), F, 9);
  CHECK(moments(mixed, F, 2, 0).var ==
        Approx(0.5 * ar_variance(1.2, -0.6, 0.5) + 0.5 * ar_variance(0.5, 0, 1.0)).epsilon(0.06));

  // A process that would grow without bound is not a valid fit.
  DetailNoise bad = d;
  bad.ar[1] = -1.0f;
  CHECK_FALSE(detail_noise_valid(bad));
  bad = d;
  bad.ar[0] = 1.7f;  // a1 + a2 > 1
  CHECK_FALSE(detail_noise_valid(bad));
  bad = d;
  bad.ar[0] = 0.5f, bad.ar[1] = 0.3f, bad.ar[2] = 0.3f;  // a1 + a2 + a3 > 1: a root inside the unit circle
  CHECK_FALSE(detail_noise_valid(bad));
  bad.ar[2] = 0.1f;
  CHECK(detail_noise_valid(bad));
  bad.ar[3] = -0.1f;  // a negative deviation
  CHECK_FALSE(detail_noise_valid(bad));
}

TEST_CASE("the detail fit finds the tremor the decoder leaves out, per label pair", "[detail_noise]") {
  // Windows of a slow swing on every feature; those of emotion 1 also shake
  // features 0 and D - 1 at a period of 5 frames (an AR(2) resonance). The detail
  // fitted for them shakes as the shake does (its neighbours' correlations
  // the shake's), by no more than the shake, and the still pair's feature
  // 0 far less.
  const Dataset demo = small_demo();
  const test::TinyModel tiny = test::tiny_csaae(demo);
  const ModelConfig& cfg = tiny.bundle.model.config;
  const int T = cfg.T, D = cfg.D, per_pair = 60;
  const double r = 0.9, a1 = 2 * r * std::cos(2 * 3.14159265358979 / 5), a2 = -r * r, sigma = 0.3;
  WindowSet w;
  w.T = T, w.D = D;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0, 1);
  for (int e = 0; e < 2; ++e)
    for (int i = 0; i < per_pair; ++i) {
      const std::int64_t first = w.frame_count();
      double p1 = 0, p2 = 0;
      for (int k = 0; k < 200; ++k) {  // the shake past its start
        const double v = a1 * p1 + a2 * p2 + sigma * normal(rng);
        p2 = p1, p1 = v;
      }
      for (int t = 0; t < T; ++t) {
        const double v = a1 * p1 + a2 * p2 + sigma * normal(rng);
        p2 = p1, p1 = v;
        for (int d = 0; d < D; ++d)
          w.frames.push_back(static_cast<float>(std::sin(0.05 * (t + 7 * i) + d) + (e == 1 && (d == 0 || d == D - 1) ? v : 0.0)));
      }
      w.add_window(first, 0, e);
    }
  std::vector<bool> shaken(D, true);
  shaken[D - 1] = false;
  const DetailNoise fit = fit_detail_noise(tiny.bundle.model, w, cfg.A, cfg.E, 30.0f, shaken);
  REQUIRE(detail_noise_valid(fit));
  CHECK(fit.A == cfg.A);
  CHECK(fit.E == cfg.E);
  CHECK(fit.D == D);
  const Moments shaking = sampled(fit, 0, 1, 0);
  const double rho1 = a1 / (1 - a2), rho2 = a1 * rho1 + a2;  // the shake's: 0.31 and -0.64
  CHECK(shaking.rho1 == Approx(rho1).margin(0.15));
  CHECK(shaking.rho2 == Approx(rho2).margin(0.15));
  CHECK(shaking.var > 0.2 * ar_variance(a1, a2, sigma));
  CHECK(shaking.var < 1.05 * ar_variance(a1, a2, sigma));
  CHECK(sampled(fit, 0, 0, 0).var < 0.1 * shaking.var);
  // A pair without windows takes the fit of all of them.
  CHECK(fit.pair(3, 4)[kDetailOrder] > 0);
  CHECK(sampled(fit, 3, 4, 0).var < shaking.var);
  // A feature not marked gets none, though the last one shakes as feature 0 does.
  for (int p = 0; p < fit.A * fit.E; ++p) CHECK(fit.ar[(size_t(p) * D + D - 1) * kDetailStride + kDetailOrder] == 0);
  // The features of a skeleton's layout that get detail: the rotations of
  // the joints that do not carry the body (the demo's trajectory joint is
  // its root, joint 0), not the trajectory block.
  REQUIRE(demo.rig.layout.trajectory_joint == 0);
  const std::vector<bool> demo_features = detail_features(demo.skeleton(), 0, D);
  for (int f = 0; f < D; ++f) {
    CAPTURE(f);
    CHECK(demo_features[f] == (f >= 6 && f < D - 4));
  }
  // A trajectory joint under a still root (Bandai's Hips under joint_Root): neither shakes.
  Skeleton rooted;
  rooted.joints.push_back({"joint_Root", -1, {0, 0, 0}, {}});
  rooted.joints.push_back({"Hips", 0, {0, 90, 0}, {}});
  rooted.joints.push_back({"Spine", 1, {0, 10, 0}, {}});
  const std::vector<bool> hips = detail_features(rooted, 1, 6 * 3 + 4);
  for (int f = 0; f < 22; ++f) CHECK(hips[f] == (f >= 12 && f < 18));
  CHECK(detail_features(rooted, 1, 12) ==
        std::vector<bool>(12, true));  // not this skeleton's layout
}

TEST_CASE("a model file keeps its detail and refuses a damaged one", "[detail_noise][model_file]") {
  const Dataset demo = small_demo();
  test::TinyModel tiny = test::tiny_csaae(demo);
  ModelBundle& b = tiny.bundle;
  DetailNoise d = empty_detail(static_cast<int>(b.activities.size()),
                               static_cast<int>(b.emotions.size()), b.model.config.D);
  for (size_t i = 0; i < d.ar.size(); i += kDetailStride) d.ar[i] = 0.3f, d.ar[i + kDetailOrder] = 0.01f * float(i % 7);
  b.detail = d;
  const ModelBundle back = parse_model_file(model_file_bytes(b), "m.safetensors");
  REQUIRE(back.detail);
  CHECK(back.detail->ar == d.ar);
  CHECK(back.detail->A == d.A);
  CHECK(back.detail->E == d.E);

  // Files without it (older ones) still load, and clips are the decoder's mean.
  ModelBundle plain = b;
  plain.detail.reset();
  CHECK_FALSE(parse_model_file(model_file_bytes(plain), "m.safetensors").detail);

  SafetensorsData st = parse_safetensors(model_file_bytes(b), "m.safetensors");
  st.tensors["detail.ar"].data[1] = 1.5f;  // a2 past 1: noise that grows without bound
  CHECK_THROWS_WITH(parse_model_file(safetensors_to_bytes(st), "m.safetensors"),
                    Catch::Contains("m.safetensors") && Catch::Contains("detail.ar") &&
                        Catch::Contains("stationary"));
  st.tensors["detail.ar"].shape = {d.A * d.E, d.D * kDetailStride};
  CHECK_THROWS_WITH(parse_model_file(safetensors_to_bytes(st), "m.safetensors"),
                    Catch::Contains("detail.ar should be"));
  DetailNoise wrong = d;
  wrong.E += 1;
  wrong.ar.resize(size_t(wrong.A) * wrong.E * wrong.D * kDetailStride, 0.0f);
  b.detail = wrong;
  CHECK_THROWS_WITH(model_file_bytes(b), Catch::Contains("detail noise does not match"));
}
