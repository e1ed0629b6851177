// Gradient checks of the encoder and decoder networks and of the three
// losses (L_rec w.r.t. encoder+decoder, L_D w.r.t. D, L_G w.r.t. the
// encoder), in double by central differences, through the same templated
// code that train_step runs in float.
#include <catch2/catch.hpp>

#include "core/model/saae_net.h"
#include "tests/core/gradcheck_util.h"

using namespace saae;
using saae::test::gradcheck;
using saae::test::random_vec;

namespace {
ModelConfig config_with(bool disc_labels) {
  ModelConfig cfg = saae::test::check_config();
  cfg.disc_labels = disc_labels;
  return cfg;
}
struct Setup {
  ModelConfig cfg;
  NetDims d;
  std::mt19937_64 rng{7};
  std::vector<double> enc, dec, disc, x, c;
  WorkspaceT<double> ws;
  explicit Setup(bool disc_labels = false) : cfg(config_with(disc_labels)), d(net_dims(cfg)) {
    enc = random_vec(encoder_param_count(d), rng, 0.6);
    dec = random_vec(decoder_param_count(d), rng, 0.6);
    disc = random_vec(disc_param_count(d), rng, 0.6);
    x = random_vec(static_cast<std::size_t>(cfg.B * cfg.T * cfg.D), rng);
    c.assign(static_cast<std::size_t>(cfg.B * d.C), 0.0);
    for (int b = 0; b < cfg.B; ++b) c[b * d.C + b % d.C] = 1.0;  // one-hot rows
    ws.reserve(cfg, cfg.B, cfg.T);
  }
};
double dot(const double* a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < b.size(); ++i) s += a[i] * b[i];
  return s;
}
}  // namespace

TEST_CASE("gradcheck encoder", "[gradcheck]") {
  Setup s;
  const int B = s.cfg.B, T = s.cfg.T;
  auto R = random_vec(B * s.d.Z, s.rng);
  auto loss = [&] {
    encoder_forward(s.enc.data(), s.d, s.x.data(), s.c.data(), B, T, s.ws);
    return dot(s.ws.z.data(), R);
  };
  loss();
  std::vector<double> g(s.enc.size(), 0.0);
  encoder_backward(g.data(), R.data(), s.enc.data(), s.d, B, T, s.ws);
  CHECK(gradcheck(s.enc, g, loss) < 1e-7);
}

TEST_CASE("gradcheck decoder", "[gradcheck]") {
  Setup s;
  const int B = s.cfg.B, T = s.cfg.T;
  auto z = random_vec(B * s.d.Z, s.rng);
  auto R = random_vec(static_cast<std::size_t>(T * B * s.d.D), s.rng);
  auto loss = [&] {
    decoder_forward(s.dec.data(), s.d, z.data(), s.c.data(), B, T, s.ws);
    return dot(s.ws.y_tm.data(), R);
  };
  loss();
  std::copy(R.begin(), R.end(), s.ws.dy.begin());
  std::vector<double> g(s.dec.size(), 0.0), dz(z.size(), 0.0);
  decoder_backward(g.data(), dz.data(), s.dec.data(), s.d, B, T, s.ws);
  CHECK(gradcheck(s.dec, g, loss) < 1e-7);
  CHECK(gradcheck(z, dz, loss) < 1e-7);
}

TEST_CASE("gradcheck L_rec wrt encoder and decoder", "[gradcheck]") {
  Setup s;
  const int B = s.cfg.B, T = s.cfg.T;
  std::vector<double> genc(s.enc.size()), gdec(s.dec.size());
  auto loss = [&] {
    encoder_forward(s.enc.data(), s.d, s.x.data(), s.c.data(), B, T, s.ws);
    decoder_forward(s.dec.data(), s.d, s.ws.z.data(), s.c.data(), B, T, s.ws);
    return rec_loss(s.d, B, T, false, s.ws);
  };
  const double L = ae_loss_grad(genc.data(), gdec.data(), s.enc.data(), s.dec.data(), s.d, s.x.data(), s.c.data(),
                                B, T, s.ws);
  CHECK(L == Approx(loss()).epsilon(1e-14));
  CHECK(gradcheck(s.enc, genc, loss) < 1e-6);
  CHECK(gradcheck(s.dec, gdec, loss) < 1e-6);
}

TEST_CASE("gradcheck L_D wrt discriminator", "[gradcheck]") {
  const bool disc_labels = GENERATE(false, true);
  CAPTURE(disc_labels);
  Setup s(disc_labels);
  REQUIRE(s.d.C > 0);
  REQUIRE(s.d.Zd() == s.d.Z + (disc_labels ? s.d.C : 0));
  const int B = s.cfg.B;
  auto z_real = random_vec(B * s.d.Z, s.rng, 2.0), z_fake = random_vec(B * s.d.Z, s.rng, 2.0);
  std::vector<double> g(s.disc.size());
  double acc = -1;
  auto loss = [&] {
    std::vector<double> scratch(s.disc.size());
    return disc_loss_grad(scratch.data(), s.disc.data(), s.d, z_real.data(), z_fake.data(), s.c.data(), B, s.ws,
                          static_cast<double*>(nullptr));
  };
  disc_loss_grad(g.data(), s.disc.data(), s.d, z_real.data(), z_fake.data(), s.c.data(), B, s.ws, &acc);
  // The accuracy counts real logits > 0 and fake logits < 0 over 2B codes.
  int correct = 0;
  for (int b = 0; b < B; ++b) correct += (s.ws.d_logit[b] > 0) + (s.ws.d_logit[B + b] < 0);
  CHECK(acc == Approx(correct / (2.0 * B)));
  CHECK(gradcheck(s.disc, g, loss) < 1e-6);
  // The labels are part of what D judges exactly when it is meant to see them.
  const double before = loss();
  for (double& v : s.c) v = 1.0 - v;
  CHECK((std::abs(loss() - before) > 1e-6) == disc_labels);
}

TEST_CASE("gradcheck L_G wrt encoder", "[gradcheck]") {
  const bool disc_labels = GENERATE(false, true);
  CAPTURE(disc_labels);
  Setup s(disc_labels);
  const int B = s.cfg.B, T = s.cfg.T;
  std::vector<double> g(s.enc.size()), scratch(s.enc.size());
  auto loss = [&] {
    encoder_forward(s.enc.data(), s.d, s.x.data(), s.c.data(), B, T, s.ws);
    return gen_loss_grad_cached(scratch.data(), s.enc.data(), s.disc.data(), s.d, B, T, s.ws);
  };
  encoder_forward(s.enc.data(), s.d, s.x.data(), s.c.data(), B, T, s.ws);
  gen_loss_grad_cached(g.data(), s.enc.data(), s.disc.data(), s.d, B, T, s.ws);
  CHECK(gradcheck(s.enc, g, loss) < 1e-6);
}
