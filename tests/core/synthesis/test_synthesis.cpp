#include <catch2/catch.hpp>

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

TEST_CASE("labels are found case-insensitively and unknown ones list the known", "[synthesis]") {
  const std::vector<std::string> names{"neutral", "Happy", "sad"};
  CHECK(find_label(names, "happy", "emotion") == 1);
  CHECK(find_label(names, "SAD", "emotion") == 2);
  CHECK_THROWS_WITH(find_label(names, "glum", "emotion"),
                    "unknown emotion 'glum'; known emotions: neutral, Happy, sad");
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
