// Gradient checks of the encoder and decoder networks and of the three
// losses (L_rec w.r.t. encoder+decoder, L_D w.r.t. D, L_G w.r.t. the
// encoder), in double by central differences, through the same templated
// code that train_step runs in float.
#include <catch2/catch.hpp>
#include <cmath>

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
    return rec_loss(s.d, B, T, 0.0, false, s.ws);
  };
  const double L = ae_loss_grad(genc.data(), gdec.data(), s.enc.data(), s.dec.data(), s.d, s.x.data(), s.c.data(),
                                B, T, s.ws);
  CHECK(L == Approx(loss()).epsilon(1e-14));
  CHECK(gradcheck(s.enc, genc, loss) < 1e-6);
  CHECK(gradcheck(s.dec, gdec, loss) < 1e-6);
}

TEST_CASE("gradcheck L_rec weighted by motion wrt encoder and decoder", "[gradcheck]") {
  Setup s;
  s.d.motion_weight = 3.0;
  const int B = s.cfg.B, T = s.cfg.T;
  std::vector<double> genc(s.enc.size()), gdec(s.dec.size());
  auto loss = [&] {
    encoder_forward(s.enc.data(), s.d, s.x.data(), s.c.data(), B, T, s.ws);
    decoder_forward(s.dec.data(), s.d, s.ws.z.data(), s.c.data(), B, T, s.ws);
    return rec_loss(s.d, B, T, s.d.motion_weight, false, s.ws);
  };
  double mse = 0;
  const double L = ae_loss_grad(genc.data(), gdec.data(), s.enc.data(), s.dec.data(), s.d,
                                s.x.data(), s.c.data(), B, T, s.ws, &mse);
  CHECK(L == Approx(loss()).epsilon(1e-14));
  // The weights change what is descended, not what is reported.
  CHECK(mse == Approx(rec_loss(s.d, B, T, 0.0, false, s.ws)).epsilon(1e-14));
  CHECK(std::abs(L - mse) > 1e-3 * mse);
  CHECK(gradcheck(s.enc, genc, loss) < 1e-6);
  CHECK(gradcheck(s.dec, gdec, loss) < 1e-6);
}

TEST_CASE("motion weights: what moves in its window counts for more, and the weights average to 1",
          "[model]") {
  // Two windows of four frames and two features, time-major (T, B, D): only
  // feature 0 of window 0 moves (0 2 0 2, variance 1); the rest hold still.
  NetDims d{2, 1, 1, 0, 1};
  const int B = 2, T = 4;
  const long row = B * d.D, n = T * row;
  WorkspaceT<double> ws;
  ws.x_tm.assign(n, 5.0);
  ws.y_tm.assign(n, 0.0);
  ws.dy.assign(n, 0.0);
  ws.rec_w.assign(row, 0.0);
  for (int t = 0; t < T; ++t) ws.x_tm[t * row] = t % 2 ? 2.0 : 0.0;
  // v = (1, 0, 0, 0), v_mean = 1/4: w = (1 + 3 * 4) / 4 for the moving
  // feature and 1 / 4 for the others.
  motion_weights(d, B, T, 3.0, ws);
  CHECK(ws.rec_w[0] == Approx(3.25));
  for (long j = 1; j < row; ++j) CHECK(ws.rec_w[j] == Approx(0.25));

  // An error of 1 everywhere: the weighted mean is the plain one.
  for (long i = 0; i < n; ++i) ws.y_tm[i] = ws.x_tm[i] + 1;
  double mse = 0;
  CHECK(rec_loss(d, B, T, 3.0, true, ws, &mse) == Approx(1.0));
  CHECK(mse == Approx(1.0));
  // An error on the moving feature alone weighs 3.25 times its plain share.
  for (long i = 0; i < n; ++i) ws.y_tm[i] = ws.x_tm[i] + (i % row == 0 ? 1 : 0);
  CHECK(rec_loss(d, B, T, 3.0, true, ws, &mse) == Approx(3.25 * 4 / 16));
  CHECK(mse == Approx(4.0 / 16));
  CHECK(ws.dy[row] == Approx(2 * 3.25 / 16));
  CHECK(ws.dy[1] == 0.0);
  // Weight 0 is the plain mean, and so is a batch where nothing moves.
  CHECK(rec_loss(d, B, T, 0.0, true, ws, &mse) == Approx(4.0 / 16));
  CHECK(ws.dy[row] == Approx(2.0 / 16));
  for (int t = 0; t < T; ++t) ws.x_tm[t * row] = 1.0;
  motion_weights(d, B, T, 3.0, ws);
  for (long j = 0; j < row; ++j) CHECK(ws.rec_w[j] == 1.0);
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
