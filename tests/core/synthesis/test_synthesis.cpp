#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/base/error.h"
#include "core/synthesis/synthesis.h"

using namespace saae;

TEST_CASE("window starts cover the clip and the last window ends at its last frame", "[synthesis]") {
  CHECK(window_starts(50, 16, 4) == std::vector<int>{0, 12, 24, 34});
  CHECK(window_starts(16, 16, 4) == std::vector<int>{0});
  CHECK(window_starts(7, 16, 4) == std::vector<int>{0});
  CHECK(window_starts(17, 16, 4) == std::vector<int>{0, 1});
  CHECK(stitch_overlap(16) == 4);
  CHECK(stitch_overlap(2) == 1);
}

TEST_CASE("stitched windows cross-fade linearly in their overlap", "[synthesis]") {
  // Two windows of 8 frames overlapping by 2: all ones, then all threes.
  const int T = 8, D = 2;
  std::vector<float> y(2 * T * D);
  for (int i = 0; i < T * D; ++i) {
    y[i] = 1.0f;
    y[T * D + i] = 3.0f;
  }
  const FeatureMatrix out = stitch_windows(y.data(), {0, 6}, T, D, 14);
  REQUIRE(out.rows() == 14);
  for (int f = 0; f < 6; ++f) CHECK(out(f, 1) == Approx(1.0f));
  CHECK(out(6, 0) == Approx(5.0f / 3));  // weights 2/3 and 1/3
  CHECK(out(7, 0) == Approx(7.0f / 3));  // weights 1/3 and 2/3
  for (int f = 8; f < 14; ++f) CHECK(out(f, 0) == Approx(3.0f));
  // A single window is passed through, cut to the frames asked for.
  const FeatureMatrix one = stitch_windows(y.data(), {0}, T, D, 5);
  CHECK(one.rows() == 5);
  CHECK(one(4, 1) == 1.0f);
}

TEST_CASE("a window placed where it falls comes in after its first frames", "[synthesis]") {
  // A restyle's windows stay where the source's frames put them
  // (stitch_windows); each after the first is faded in from its frame
  // stitch_lead(T) on, where the decoder has settled, and the window before
  // holds the frames it skips. Windows whose first frames hold a marker:
  // none of it reaches the clip past the first window's (which a restyle
  // reads with its first frame held before it, and drops).
  const int T = 64, D = 1, L = stitch_lead(T), O = stitch_overlap(T);
  REQUIRE(L == 4);
  const std::vector<int> starts{0, T - O, 2 * (T - O)};
  const int frames = starts.back() + T;
  std::vector<float> y(starts.size() * T * D, 0.0f);
  for (std::size_t k = 0; k < starts.size(); ++k)
    for (int t = 0; t < L; ++t) y[k * T + t] = 10.0f;
  const FeatureMatrix out = stitch_windows(y.data(), starts, T, D, frames);
  for (int f = L; f < frames; ++f) CHECK(out(f, 0) == 0.0f);
  // Two still windows, 1 then 3: the second's first L frames of the overlap
  // are the first window's alone, the rest a linear cross-fade whose
  // weights add up to one.
  std::vector<float> z(2 * T * D, 1.0f);
  for (int t = 0; t < T; ++t) z[T + t] = 3.0f;
  const FeatureMatrix two = stitch_windows(z.data(), {0, T - O}, T, D, 2 * T - O);
  for (int i = 0; i < L; ++i) CHECK(two(T - O + i, 0) == Approx(1.0f));
  for (int i = L; i < O; ++i)
    CHECK(two(T - O + i, 0) ==
          Approx(1.0f + 2.0f * static_cast<float>(i - L + 1) / static_cast<float>(O - L + 1)));
  CHECK(two(T, 0) == Approx(3.0f));
}

TEST_CASE("aligned stitching slides each window to meet the one before in step", "[synthesis]") {
  // Windows of a sine of period 16, each starting at a phase of its own, as
  // windows decoded on their own do. Cross-faded where they fall, two sines
  // out of step blend into a dip and a jolt; slid into step they blend into
  // the same sine.
  const int T = 32, D = 1, n = 10;
  const float step = 2.0f * 3.14159265f / 16.0f;
  const float phases[n] = {0.0f, 2.1f, 4.4f, 1.3f, 5.6f, 3.0f, 0.7f, 3.9f, 5.1f, 2.5f};
  std::vector<float> y(static_cast<std::size_t>(n) * T * D);
  for (int k = 0; k < n; ++k)
    for (int t = 0; t < T; ++t) y[k * T + t] = std::sin(step * t + phases[k]);
  const int frames = 100;
  REQUIRE(aligned_window_count(frames, T) <= n);
  const FeatureMatrix out = aligned_stitch(y.data(), n, T, D, frames);
  REQUIRE(out.rows() == frames);
  // A sine's swing: x(f)^2 + x(f + 4)^2 is 1 on every frame for a period of
  // 16 (a quarter period apart, sin^2 + cos^2). In step, each join keeps it,
  // give or take the slide's rounding to whole frames (a phase error of at
  // most half a frame) and steps stay the sine's (at most 2 sin(step / 2)).
  const auto least_swing = [](const FeatureMatrix& x) {
    float least = 2;
    for (int f = 0; f + 4 < x.rows(); ++f) least = std::min(least, x(f, 0) * x(f, 0) + x(f + 4, 0) * x(f + 4, 0));
    return least;
  };
  float worst_step = 0;
  for (int f = 1; f < frames; ++f) worst_step = std::max(worst_step, std::abs(out(f, 0) - out(f - 1, 0)));
  CHECK(least_swing(out) > 0.9f);
  CHECK(worst_step < 1.2f * 2.0f * std::sin(step / 2.0f));
  // Placed where they fall (stitch_windows, the same overlap), the sines
  // cross-fade out of step and a join loses much of the swing.
  std::vector<int> starts;
  for (int k = 0; k < n && (starts.empty() || starts.back() + T < frames); ++k)
    starts.push_back(k * (T - stitch_overlap(T)));
  CHECK(least_swing(stitch_windows(y.data(), starts, T, D, frames)) < 0.6f);
  // Too few windows for the frames is an error, not a short clip.
  CHECK_THROWS_AS(aligned_stitch(y.data(), 2, T, D, frames), Error);
  // One window is passed through from its frame stitch_lead(T) on, cut to
  // the frames asked for.
  const int lead = stitch_lead(T);
  REQUIRE(lead == 2);
  const FeatureMatrix one = aligned_stitch(y.data(), 1, T, D, 20);
  CHECK(one.rows() == 20);
  CHECK(one(0, 0) == y[lead]);
  CHECK(one(5, 0) == y[5 + lead]);
  CHECK_THROWS_AS(aligned_stitch(y.data(), 1, T, D, T - lead + 1), Error);
}

TEST_CASE("no window's first frames, where the decoder's state settles, reach the clip",
          "[synthesis]") {
  // Windows whose first frames hold a marker, and are otherwise still:
  // every skip costs the same, so a join free to start the next window at
  // its first frame would (ties go to the smaller skip) and fade the marker
  // in, and the clip would begin on it.
  const int T = 64, D = 1, lead = stitch_lead(T);
  REQUIRE(lead == 4);
  CHECK(stitch_lead(16) == 1);
  CHECK(stitch_lead(8) == 0);
  const int frames = 300, n = aligned_window_count(frames, T);
  std::vector<float> y(static_cast<std::size_t>(n) * T * D, 0.0f);
  for (int k = 0; k < n; ++k)
    for (int t = 0; t < lead; ++t) y[k * T + t] = 10.0f;
  const FeatureMatrix out = aligned_stitch(y.data(), n, T, D, frames);
  REQUIRE(out.rows() == frames);
  for (int f = 0; f < frames; ++f) CHECK(out(f, 0) == 0.0f);
  // A clip of T - lead frames is one window, one frame more needs two.
  CHECK(aligned_window_count(T - lead, T) == 1);
  CHECK(aligned_window_count(T - lead + 1, T) == 2);
}

TEST_CASE("aligned stitching turns the velocity gently where a join begins and ends",
          "[synthesis]") {
  // Two still windows, all zeros then all ones: every skip costs the same,
  // so the second starts at its first frame and the join is the ramp alone.
  // A linear ramp over the overlap's O frames changes the velocity by
  // 1 / (O + 1) in one frame where it begins and again where it ends (a
  // spike of acceleration); a smoothstep's slope starts and ends at zero,
  // and its largest change of velocity is about 6 / (O + 1)^2.
  // Each window is used from its frame L = stitch_lead(T) on, so the join
  // begins at the clip's frame T - L - O.
  const int T = 32, D = 1;
  const int O = stitch_overlap(T), L = stitch_lead(T);
  std::vector<float> y(2 * T * D, 0.0f);
  for (int t = 0; t < T; ++t) y[T + t] = 1.0f;
  const int frames = 2 * T - O - 2 * L;
  const FeatureMatrix out = aligned_stitch(y.data(), 2, T, D, frames);
  REQUIRE(out.rows() == frames);
  CHECK(out(T - L - O - 1, 0) == 0.0f);  // the first window's own frames
  CHECK(out(T - L, 0) == 1.0f);          // the second's
  float most_turn = 0;
  for (int f = 1; f < frames; ++f) {
    CHECK(out(f, 0) >= out(f - 1, 0));  // the weights add up to one: no overshoot
    if (f + 1 < frames)
      most_turn = std::max(most_turn, std::abs(out(f + 1, 0) - 2 * out(f, 0) + out(f - 1, 0)));
  }
  for (int i = 0; i < O; ++i) {
    const float w = static_cast<float>(i + 1) / static_cast<float>(O + 1);
    CHECK(out(T - L - O + i, 0) == Approx(w * w * (3 - 2 * w)));
  }
  CHECK(most_turn < 0.7f / static_cast<float>(O + 1));
  CHECK(most_turn > 0.0f);
}

TEST_CASE("aligned_window_count windows cover any length whatever the joins choose", "[synthesis]") {
  // Random windows make the joins slide every which way.
  const int T = 16, D = 3;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int frames : {1, 15, 16, 17, 40, 99, 300}) {
    const int n = aligned_window_count(frames, T);
    std::vector<float> y(static_cast<std::size_t>(n) * T * D);
    for (float& v : y) v = u(rng);
    const FeatureMatrix out = aligned_stitch(y.data(), n, T, D, frames);
    CHECK(out.rows() == frames);
    CHECK(out.allFinite());
  }
  CHECK(aligned_window_count(15, 16) == 1);
  CHECK(aligned_window_count(16, 16) == 2);
}

TEST_CASE("labels are found case-insensitively and unknown ones list the known", "[synthesis]") {
  const std::vector<std::string> names{"neutral", "Happy", "sad"};
  CHECK(find_label(names, "happy", "emotion") == 1);
  CHECK(find_label(names, "SAD", "emotion") == 2);
  CHECK_THROWS_WITH(find_label(names, "glum", "emotion"),
                    "unknown emotion 'glum'; known emotions: neutral, Happy, sad");
  CHECK_THROWS_WITH(find_label({"walk", "run"}, "swim", "activity"),
                    "unknown activity 'swim'; known activities: walk, run");
}

TEST_CASE("the latent path samples the model's own distribution", "[synthesis]") {
  ModelBundle b;
  b.model.config = model_preset("tiny", ModelKind::seq2seq, 12, 0, 0);
  const int Z = b.model.config.Z;
  std::mt19937_64 rng(1);
  CHECK_THROWS_AS(latent_path(b, rng, 0, 0, 3), Error);  // Seq2Seq without its Gaussian
  // A degenerate Gaussian (zero covariance) pins every code to its mean.
  LatentGaussian g;
  g.mean = Eigen::VectorXf::LinSpaced(Z, -1, 1);
  g.chol = Eigen::MatrixXf::Zero(Z, Z);
  b.gaussian = g;
  const std::vector<float> codes = latent_path(b, rng, 0, 0, 5);
  REQUIRE(codes.size() == static_cast<std::size_t>(5 * Z));
  for (int k = 0; k < 5; ++k)
    for (int i = 0; i < Z; ++i) CHECK(codes[k * Z + i] == Approx(g.mean(i)));
  // With a unit Gaussian, consecutive codes are closer than codes far apart.
  b.gaussian->chol = Eigen::MatrixXf::Identity(Z, Z);
  double near = 0, far = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<float> c = latent_path(b, rng, 0, 0, 9);
    auto dist = [&](int a, int d) {
      return (Eigen::Map<const Eigen::VectorXf>(c.data() + a * Z, Z) -
              Eigen::Map<const Eigen::VectorXf>(c.data() + d * Z, Z)).norm();
    };
    near += dist(0, 1);
    far += dist(0, 8);
  }
  CHECK(near < 0.6 * far);
}

TEST_CASE("a csaae with label latents draws its latent path around the asked pair", "[synthesis][label_latents]") {
  ModelBundle b;
  b.model.config = model_preset("tiny", ModelKind::csaae, 12, 2, 3);
  const int Z = b.model.config.Z;
  std::mt19937_64 rng(2);
  // Without label latents: the prior, centred on the origin.
  const std::vector<float> prior = latent_path(b, rng, 1, 2, 400);
  Eigen::VectorXf prior_mean = Eigen::VectorXf::Zero(Z);
  for (int k = 0; k < 400; ++k) prior_mean += Eigen::Map<const Eigen::VectorXf>(prior.data() + k * Z, Z) / 400;
  CHECK(prior_mean.norm() < 0.5f);
  LabelLatents l;
  l.A = 2;
  l.E = 3;
  l.mean = Eigen::MatrixXf::Zero(6, Z);
  for (int p = 0; p < 6; ++p) l.mean.row(p).setConstant(static_cast<float>(p));
  l.std = Eigen::VectorXf::Constant(Z, 0.01f);
  l.count.assign(6, 5);
  b.label_latents = l;
  // Pair (1, 2) is row 1*3 + 2 = 5: every code within a few spreads of 5.
  const std::vector<float> codes = latent_path(b, rng, 1, 2, 7);
  for (float v : codes) CHECK(std::abs(v - 5.0f) < 0.06f);
  CHECK_THROWS_AS(latent_path(b, rng, 2, 0, 1), Error);  // activity outside the model's
}
