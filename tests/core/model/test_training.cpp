// Training behaviour of the float model: determinism, a golden tiny run,
// save/restore of the flat buffers, inference over any batch and length,
// Seq2Seq's single phase, and the priors.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/model/saae_model.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {

ModelConfig tiny(ModelKind kind = ModelKind::csaae) { return model_preset("tiny", kind, 6, 3, 2); }

// Smooth windows (sums of sinusoids with random phases and frequencies), like
// z-scored motion features rather than white noise, and one-hot labels.
struct Batch {
  std::vector<float> x, c, z_real;
  std::vector<int> activity, emotion;
};
Batch make_batch(const ModelConfig& cfg, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 6.2831853f), f(0.1f, 0.5f);
  Batch b;
  b.x.resize(static_cast<std::size_t>(cfg.B * cfg.T * cfg.D));
  for (int i = 0; i < cfg.B; ++i)
    for (int d = 0; d < cfg.D; ++d) {
      const float ph = u(rng), fr = f(rng);
      for (int t = 0; t < cfg.T; ++t) b.x[(i * cfg.T + t) * cfg.D + d] = std::sin(fr * t + ph);
    }
  b.c.assign(static_cast<std::size_t>(cfg.B * cfg.C()), 0.0f);
  for (int i = 0; i < cfg.B; ++i) {
    b.activity.push_back(static_cast<int>(rng() % cfg.A));
    b.emotion.push_back(static_cast<int>(rng() % cfg.E));
    if (cfg.C() > 0) {
      b.c[i * cfg.C() + b.activity.back()] = 1;
      b.c[i * cfg.C() + cfg.A + b.emotion.back()] = 1;
    }
  }
  b.z_real.resize(static_cast<std::size_t>(cfg.B * cfg.Z));
  return b;
}

std::vector<StepLosses> run(const ModelConfig& cfg, int steps, SaaeModel* out = nullptr) {
  SaaeModel m = make_model(cfg, 42);
  Optimizers opt = make_optimizers(m);
  Workspace ws;
  Batch b = make_batch(cfg, 5);
  std::mt19937_64 rng(9);
  std::vector<StepLosses> losses;
  for (int s = 0; s < steps; ++s) {
    sample_prior(cfg, rng, b.activity.data(), b.emotion.data(), cfg.B, b.z_real.data());
    losses.push_back(train_step(m, opt, b.x.data(), b.c.data(), b.z_real.data(), ws));
  }
  if (out) *out = std::move(m);
  return losses;
}

}  // namespace

TEST_CASE("training is deterministic with a seed and one thread", "[model][training]") {
  const int keep = get_threads();
  set_threads(1);
  SaaeModel m1, m2;
  const auto a = run(tiny(), 4, &m1);
  const auto b = run(tiny(), 4, &m2);
  set_threads(keep);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) CHECK(std::memcmp(&a[i], &b[i], sizeof(StepLosses)) == 0);
  CHECK(m1.enc == m2.enc);
  CHECK(m1.dec == m2.dec);
  CHECK(m1.disc == m2.disc);
  CHECK(a.back().L_rec != a.front().L_rec);  // the steps did change the model
}

TEST_CASE("golden tiny training run", "[model][training]") {
  const int keep = get_threads();
  set_threads(1);  // tiny products gain nothing from threads
  SaaeModel m;
  const auto L = run(tiny(), 120, &m);
  set_threads(keep);
  INFO("L_rec " << L.front().L_rec << " -> " << L.back().L_rec);
  // lr 1e-3 on 8 smooth windows: about 0.55 -> 0.18 in 120 steps.
  CHECK(L.back().L_rec < 0.5f * L.front().L_rec);
  CHECK(L[60].L_rec < L.front().L_rec);
  CHECK(L.back().L_rec < L[60].L_rec);
  for (const auto& s : L) {
    REQUIRE(std::isfinite(s.L_rec));
    REQUIRE(std::isfinite(s.L_D));
    REQUIRE(std::isfinite(s.L_G));
    CHECK(s.disc_acc >= 0.0f);
    CHECK(s.disc_acc <= 1.0f);
    CHECK(s.L_D > 0.0f);
    CHECK(s.L_G > 0.0f);
  }
  // Save the flat buffers, restore them into a fresh model: identical outputs.
  const auto dir = saae::test::scratch_dir("golden_run");
  auto save = [&](const AlignedVector<float>& v, const char* name) {
    write_file_atomic((dir / name).string(),
                      std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float)));
  };
  save(m.enc, "enc.bin");
  save(m.dec, "dec.bin");
  save(m.disc, "disc.bin");
  SaaeModel r = make_model(m.config, 7);
  REQUIRE(r.enc != m.enc);
  auto load = [&](AlignedVector<float>& v, const char* name) {
    const std::string bytes = read_file((dir / name).string());
    REQUIRE(bytes.size() == v.size() * sizeof(float));
    std::memcpy(v.data(), bytes.data(), bytes.size());
  };
  load(r.enc, "enc.bin");
  load(r.dec, "dec.bin");
  load(r.disc, "disc.bin");
  const Batch b = make_batch(m.config, 11);
  const int B = m.config.B, T = m.config.T;
  std::vector<float> z1(B * m.config.Z), z2(z1.size()), y1(b.x.size()), y2(b.x.size());
  Workspace w1, w2;
  encode(m, b.x.data(), b.c.data(), B, T, z1.data(), w1);
  decode(m, z1.data(), b.c.data(), B, T, y1.data(), w1);
  encode(r, b.x.data(), b.c.data(), B, T, z2.data(), w2);
  decode(r, z2.data(), b.c.data(), B, T, y2.data(), w2);
  CHECK(z1 == z2);
  CHECK(y1 == y2);
  CHECK(reconstruction_loss(m, b.x.data(), b.c.data(), B, T, w1) ==
        reconstruction_loss(r, b.x.data(), b.c.data(), B, T, w2));
}

TEST_CASE("seq2seq trains the autoencoder alone", "[model][training]") {
  SaaeModel m;
  const ModelConfig cfg = tiny(ModelKind::seq2seq);
  CHECK(cfg.C() == 0);
  const SaaeModel init = make_model(cfg, 42);
  const auto L = run(cfg, 3, &m);
  CHECK(L.back().L_D == 0.0f);
  CHECK(L.back().norm_d == 0.0f);
  CHECK(L.back().norm_ae > 0.0f);
  CHECK(m.disc == init.disc);
  CHECK(m.enc != init.enc);
}

TEST_CASE("decode handles any batch size and length", "[model]") {
  const ModelConfig cfg = tiny();
  const SaaeModel m = make_model(cfg, 3);
  Batch b = make_batch(cfg, 1);
  std::mt19937_64 rng(2);
  const int B = 3, T = 40;  // neither the config's B nor its T
  std::vector<float> z(B * cfg.Z);
  sample_prior(cfg, rng, nullptr, nullptr, B, z.data());
  std::vector<float> y(static_cast<std::size_t>(B * T * cfg.D)), y1(static_cast<std::size_t>(T * cfg.D));
  Workspace ws;
  decode(m, z.data(), b.c.data(), B, T, y.data(), ws);
  // Each row of a batch decodes as it would alone.
  for (int i = 0; i < B; ++i) {
    decode(m, z.data() + i * cfg.Z, b.c.data() + i * cfg.C(), 1, T, y1.data(), ws);
    for (int k = 0; k < T * cfg.D; ++k) REQUIRE(y1[k] == Approx(y[i * T * cfg.D + k]).margin(1e-5));
  }
}

TEST_CASE("priors: mixture modes and the fitted latent Gaussian", "[model][prior]") {
  ModelConfig cfg = tiny();
  cfg.prior = PriorKind::mixture;
  std::mt19937_64 rng(4);
  const int N = 2000;
  std::vector<int> act(N, 2), emo(N, 1);
  std::vector<float> z(static_cast<std::size_t>(N * cfg.Z));
  sample_prior(cfg, rng, act.data(), emo.data(), N, z.data());
  const Eigen::VectorXf mu = mixture_mode_mean(cfg, 2 * cfg.E + 1);
  CHECK(mu.norm() == Approx(4.0f));
  CHECK((mu - mixture_mode_mean(cfg, 0)).norm() > 1.0f);  // distinct modes
  // The fitted Gaussian recovers the mode's mean and its 0.5 spread.
  const LatentGaussian g = fit_gaussian(z.data(), N, cfg.Z);
  CHECK((g.mean - mu).norm() < 0.1f);
  const Eigen::MatrixXf cov = g.chol * g.chol.transpose();
  for (int i = 0; i < cfg.Z; ++i) CHECK(cov(i, i) == Approx(0.25f).epsilon(0.15));
  // Sampling the fitted Gaussian gives codes with the same statistics.
  std::vector<float> s(z.size());
  sample(g, rng, N, s.data());
  CHECK((fit_gaussian(s.data(), N, cfg.Z).mean - mu).norm() < 0.1f);
  std::vector<int> bad{cfg.A};
  CHECK_THROWS_AS(sample_prior(cfg, rng, bad.data(), emo.data(), 1, z.data()), Error);
  CHECK_THROWS_AS(fit_gaussian(z.data(), 1, cfg.Z), Error);
  CHECK_THROWS_AS(model_preset("huge", ModelKind::saae, 6, 1, 1), Error);
  CHECK_THROWS_AS(parse_model_kind("vae"), Error);
}

TEST_CASE("label latents: pair means, the additive estimate for a pair without codes, pooled spread",
          "[training][label_latents]") {
  // A = 2 activities, E = 2 emotions, Z = 2. Pair (0,0): codes (1,0), (3,0);
  // pair (0,1): (0,2), (0,4); pair (1,0): (10,0), (10,2); pair (1,1): none.
  const std::vector<float> codes{1, 0, 3, 0, 0, 2, 0, 4, 10, 0, 10, 2};
  const std::vector<int> act{0, 0, 0, 0, 1, 1}, emo{0, 0, 1, 1, 0, 0};
  const LabelLatents l = fit_label_latents(codes.data(), act.data(), emo.data(), 6, 2, 2, 2);
  REQUIRE(l.mean.rows() == 4);
  CHECK(l.count == std::vector<int>{2, 2, 2, 0});
  CHECK(label_latent_mean(l, 0, 0).isApprox(Eigen::Vector2f(2, 0)));
  CHECK(label_latent_mean(l, 0, 1).isApprox(Eigen::Vector2f(0, 3)));
  CHECK(label_latent_mean(l, 1, 0).isApprox(Eigen::Vector2f(10, 1)));
  // (1,1): mean(activity 1) + mean(emotion 1) - mean(all)
  //      = (10, 1) + (0, 3) - (4, 4/3) = (6, 8/3).
  CHECK(label_latent_mean(l, 1, 1).isApprox(Eigen::Vector2f(6, 8.0f / 3)));
  CHECK(label_latent_shift(l, 0, 0, 0, 1).isApprox(Eigen::Vector2f(-2, 3)));  // (0, 3) - (2, 0)
  // Squared deviations from the pair means: x: 1+1+0+0+0+0 = 2,
  // y: 0+0+1+1+1+1 = 4, over 6 codes - 3 pairs = 3 degrees of freedom.
  CHECK(l.std(0) == Approx(std::sqrt(2.0f / 3)));
  CHECK(l.std(1) == Approx(std::sqrt(4.0f / 3)));
  CHECK_THROWS_AS(label_latent_mean(l, 2, 0), Error);
  const std::vector<int> bad{0, 0, 0, 0, 1, 2};
  CHECK_THROWS_AS(fit_label_latents(codes.data(), act.data(), bad.data(), 6, 2, 2, 2), Error);
  CHECK_THROWS_AS(fit_label_latents(codes.data(), act.data(), emo.data(), 1, 2, 2, 2), Error);

  // Samples around a pair have its mean and the pooled spread.
  std::mt19937_64 rng(5);
  const int N = 20000;
  std::vector<int> sa(N, 1), se(N, 1);
  std::vector<float> z(std::size_t(N) * 2);
  sample_label_latents(l, rng, sa.data(), se.data(), N, z.data());
  const LatentGaussian g = fit_gaussian(z.data(), N, 2);
  CHECK((g.mean - Eigen::Vector2f(6, 8.0f / 3)).norm() < 0.05f);
  const Eigen::Matrix2f cov = g.chol * g.chol.transpose();
  CHECK(cov(0, 0) == Approx(2.0f / 3).epsilon(0.05));
  CHECK(cov(1, 1) == Approx(4.0f / 3).epsilon(0.05));
}
