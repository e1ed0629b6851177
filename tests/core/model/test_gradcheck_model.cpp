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
// The reference networks, or the default's: an encoder that reads the frames
// last to first and a decoder with a clock (ModelConfig::reverse_encoder,
// decoder_clock), or one that reads them both ways (bidirectional_encoder).
enum class Arch { reference, reversed_clocked, bidirectional_clocked };
ModelConfig config_with(bool disc_labels, Arch arch = Arch::reference) {
  ModelConfig cfg = saae::test::check_config();
  cfg.disc_labels = disc_labels;
  cfg.reverse_encoder = arch == Arch::reversed_clocked;
  cfg.bidirectional_encoder = arch == Arch::bidirectional_clocked;
  cfg.decoder_clock = arch == Arch::reference ? 0 : 3;
  return cfg;
}
struct Setup {
  ModelConfig cfg;
  NetDims d;
  std::mt19937_64 rng{7};
  std::vector<double> enc, dec, disc, x, c;
  WorkspaceT<double> ws;
  explicit Setup(bool disc_labels = false, Arch arch = Arch::reference)
      : cfg(config_with(disc_labels, arch)), d(net_dims(cfg)) {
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
  const Arch arch = GENERATE(Arch::reference, Arch::reversed_clocked, Arch::bidirectional_clocked);
  CAPTURE(static_cast<int>(arch));
  Setup s(false, arch);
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
  const Arch arch = GENERATE(Arch::reference, Arch::reversed_clocked, Arch::bidirectional_clocked);
  CAPTURE(static_cast<int>(arch));
  Setup s(false, arch);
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
  const Arch arch = GENERATE(Arch::reference, Arch::reversed_clocked, Arch::bidirectional_clocked);
  CAPTURE(static_cast<int>(arch));
  Setup s(false, arch);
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

namespace {

// The default's architecture with the reconstruction loss's term weights set.
Setup with_terms(float velocity_loss, float amplitude_loss) {
  Setup s(false, Arch::bidirectional_clocked);
  s.cfg.velocity_loss = velocity_loss;
  s.cfg.amplitude_loss = amplitude_loss;
  s.d = net_dims(s.cfg);
  return s;
}

// The objective trained, L_rec plus the velocity and amplitude terms of the
// setup's weights, from a fresh forward pass; the three parts in mse,
// velocity and amplitude.
double trained_loss(Setup& s, double& mse, double& velocity, double& amplitude) {
  const int B = s.cfg.B, T = s.cfg.T;
  encoder_forward(s.enc.data(), s.d, s.x.data(), s.c.data(), B, T, s.ws);
  decoder_forward(s.dec.data(), s.d, s.ws.z.data(), s.c.data(), B, T, s.ws);
  mse = rec_loss(s.d, B, T, false, s.ws, &velocity, &amplitude);
  return mse + velocity + amplitude;
}

}  // namespace

TEST_CASE("gradcheck L_rec with a velocity term wrt encoder and decoder", "[gradcheck]") {
  Setup s = with_terms(2.5f, 0.0f);
  REQUIRE(s.d.vel_w == 2.5f);
  const int B = s.cfg.B, T = s.cfg.T;
  std::vector<double> genc(s.enc.size()), gdec(s.dec.size());
  // The objective trained: the mean squared error plus the velocity term.
  double mse = 0, velocity = 0, amplitude = -1;
  auto loss = [&] { return trained_loss(s, mse, velocity, amplitude); };
  const double L = ae_loss_grad(genc.data(), gdec.data(), s.enc.data(), s.dec.data(), s.d,
                                s.x.data(), s.c.data(), B, T, s.ws);
  loss();
  // ae_loss_grad reports the plain error, which the velocity term leaves as it is.
  CHECK(L == Approx(mse).epsilon(1e-14));
  // The term by hand: w times the mean over (T-1, B, D) of the squared
  // difference of frame-to-frame steps.
  double by_hand = 0;
  const long row = static_cast<long>(B) * s.d.D;
  for (long i = row; i < static_cast<long>(T) * row; ++i) {
    const double v = (s.ws.y_tm[i] - s.ws.y_tm[i - row]) - (s.ws.x_tm[i] - s.ws.x_tm[i - row]);
    by_hand += v * v;
  }
  by_hand *= 2.5 / static_cast<double>((T - 1) * row);
  CHECK(velocity == Approx(by_hand).epsilon(1e-12));
  CHECK(velocity > 1e-3 * mse);
  CHECK(gradcheck(s.enc, genc, loss) < 1e-6);
  CHECK(gradcheck(s.dec, gdec, loss) < 1e-6);
}

TEST_CASE("gradcheck L_rec with an amplitude term wrt encoder and decoder", "[gradcheck]") {
  Setup s = with_terms(0.0f, 3.0f);
  REQUIRE(s.d.amp_w == 3.0f);
  const int B = s.cfg.B, T = s.cfg.T;
  std::vector<double> genc(s.enc.size()), gdec(s.dec.size());
  double mse = 0, velocity = -1, amplitude = 0;
  auto loss = [&] { return trained_loss(s, mse, velocity, amplitude); };
  const double L = ae_loss_grad(genc.data(), gdec.data(), s.enc.data(), s.dec.data(), s.d,
                                s.x.data(), s.c.data(), B, T, s.ws);
  loss();
  CHECK(L == Approx(mse).epsilon(1e-14));
  CHECK(velocity == 0.0);  // no velocity weight
  // The term by hand, per window and feature: spread and speed over the
  // window's frames, generated (k = 0) against real (k = 1).
  double by_hand = 0;
  const long row = static_cast<long>(B) * s.d.D;
  for (long j = 0; j < row; ++j) {
    double sum[2] = {0, 0}, sq[2] = {0, 0}, steps[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      const auto& v = k ? s.ws.x_tm : s.ws.y_tm;
      for (int t = 0; t < T; ++t) {
        sum[k] += v[t * row + j];
        sq[k] += v[t * row + j] * v[t * row + j];
        if (t > 0)
          steps[k] +=
              (v[t * row + j] - v[(t - 1) * row + j]) * (v[t * row + j] - v[(t - 1) * row + j]);
      }
    }
    double spread[2], speed[2];
    for (int k = 0; k < 2; ++k) {
      spread[k] = std::sqrt(sq[k] / T - (sum[k] / T) * (sum[k] / T) + 1e-4);
      speed[k] = std::sqrt(steps[k] / (T - 1) + 1e-4);
    }
    by_hand += (spread[0] - spread[1]) * (spread[0] - spread[1]) +
               (speed[0] - speed[1]) * (speed[0] - speed[1]);
  }
  by_hand *= 3.0 / static_cast<double>(row);
  CHECK(amplitude == Approx(by_hand).epsilon(1e-10));
  CHECK(amplitude > 1e-3 * mse);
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

TEST_CASE("a reversed encoder reads the frames last to first", "[model]") {
  Setup fwd(false, Arch::reference), rev(false, Arch::reversed_clocked);
  const int B = fwd.cfg.B, T = fwd.cfg.T, D = fwd.cfg.D;
  REQUIRE(fwd.enc.size() == rev.enc.size());  // the same encoder, read the other way
  std::vector<double> flipped(fwd.x.size());
  for (int b = 0; b < B; ++b)
    for (int t = 0; t < T; ++t)
      std::copy_n(fwd.x.data() + (static_cast<long>(b) * T + t) * D, D,
                  flipped.data() + (static_cast<long>(b) * T + (T - 1 - t)) * D);
  encoder_forward(fwd.enc.data(), rev.d, fwd.x.data(), fwd.c.data(), B, T, rev.ws);
  encoder_forward(fwd.enc.data(), fwd.d, flipped.data(), fwd.c.data(), B, T, fwd.ws);
  double worst = 0, moved = 0;
  for (int i = 0; i < B * fwd.d.Z; ++i)
    worst = std::max(worst, std::abs(rev.ws.z[i] - fwd.ws.z[i]));
  encoder_forward(fwd.enc.data(), fwd.d, fwd.x.data(), fwd.c.data(), B, T, fwd.ws);
  for (int i = 0; i < B * fwd.d.Z; ++i)
    moved = std::max(moved, std::abs(rev.ws.z[i] - fwd.ws.z[i]));
  CHECK(worst < 1e-12);
  CHECK(moved > 1e-3);  // and reading it the other way is not the same code
}

TEST_CASE("a bidirectional encoder is a forward and a reversed encoder side by side", "[model]") {
  Setup fwd(false, Arch::reference), rev(false, Arch::reversed_clocked),
      bi(false, Arch::bidirectional_clocked);
  const int B = bi.cfg.B, T = bi.cfg.T, H = bi.cfg.H, Z = bi.d.Z;
  const long G = 3L * H, gru = G * (bi.cfg.D + bi.d.C) + G * H + 2 * G;
  REQUIRE(encoder_param_count(bi.d) == 2 * gru + static_cast<long>(Z) * 2 * H + Z);
  // The forward half: the first GRU, the left half of W_z and b_z; the
  // reversed half: the second GRU, the right half of W_z and no bias.
  auto L = encoder_layout(bi.enc.data(), bi.d);
  std::vector<double> f(fwd.enc.size()), r(rev.enc.size());
  std::copy_n(L.W_ih, gru, f.data());
  std::copy_n(L.W_ih_r, gru, r.data());
  for (int i = 0; i < Z; ++i) {
    std::copy_n(L.W_z + static_cast<long>(i) * 2 * H, H, f.data() + gru + static_cast<long>(i) * H);
    std::copy_n(L.W_z + static_cast<long>(i) * 2 * H + H, H,
                r.data() + gru + static_cast<long>(i) * H);
    f[gru + static_cast<long>(Z) * H + i] = L.b_z[i];
    r[gru + static_cast<long>(Z) * H + i] = 0;
  }
  encoder_forward(bi.enc.data(), bi.d, bi.x.data(), bi.c.data(), B, T, bi.ws);
  encoder_forward(f.data(), fwd.d, bi.x.data(), bi.c.data(), B, T, fwd.ws);
  encoder_forward(r.data(), rev.d, bi.x.data(), bi.c.data(), B, T, rev.ws);
  double worst = 0, rev_part = 0;
  for (int i = 0; i < B * Z; ++i) {
    worst = std::max(worst, std::abs(bi.ws.z[i] - fwd.ws.z[i] - rev.ws.z[i]));
    rev_part = std::max(rev_part, std::abs(rev.ws.z[i]));
  }
  CHECK(worst < 1e-12);
  CHECK(rev_part > 1e-3);  // both halves count
}

TEST_CASE("the decoder's clock: sines of periods 4, 8, 16 frames beside [z ; c]", "[model]") {
  Setup ref(false, Arch::reference), clk(false, Arch::reversed_clocked);
  const int B = ref.cfg.B, T = ref.cfg.T, K = ref.d.Z + ref.d.C, G = 3 * ref.cfg.H;
  REQUIRE(clk.d.P == 6);
  REQUIRE(decoder_param_count(clk.d) ==
          decoder_param_count(ref.d) + static_cast<long>(G) * clk.d.P);
  std::vector<double> k(static_cast<std::size_t>(T * B * clk.d.P));
  decoder_clock_inputs(clk.d, B, T, k.data());
  for (int t = 0; t < T; ++t)
    for (int b = 0; b < B; ++b)
      for (int o = 0; o < 3; ++o) {
        const double a = 2 * M_PI * t / (4 << o);
        const double* row = k.data() + (static_cast<long>(t) * B + b) * clk.d.P;
        CHECK(row[2 * o] == Approx(std::sin(a)).margin(1e-12));
        CHECK(row[2 * o + 1] == Approx(std::cos(a)).margin(1e-12));
      }
  // With the clock's columns of W_ih at zero the clocked decoder is the
  // reference one: the clock's inputs come first in each row, then [z ; c].
  auto Lr = decoder_layout(ref.dec.data(), ref.d);
  auto Lc = decoder_layout(clk.dec.data(), clk.d);
  std::copy(ref.dec.data(), Lr.W_ih, clk.dec.data());
  for (int r = 0; r < G; ++r) {
    std::fill_n(Lc.W_ih + static_cast<long>(r) * (clk.d.P + K), clk.d.P, 0.0);
    std::copy_n(Lr.W_ih + static_cast<long>(r) * K, K,
                Lc.W_ih + static_cast<long>(r) * (clk.d.P + K) + clk.d.P);
  }
  std::copy(Lr.W_hh, ref.dec.data() + ref.dec.size(), Lc.W_hh);
  auto z = random_vec(B * ref.d.Z, ref.rng);
  decoder_forward(ref.dec.data(), ref.d, z.data(), ref.c.data(), B, T, ref.ws);
  decoder_forward(clk.dec.data(), clk.d, z.data(), ref.c.data(), B, T, clk.ws);
  double worst = 0;
  for (long i = 0; i < static_cast<long>(T) * B * ref.cfg.D; ++i)
    worst = std::max(worst, std::abs(ref.ws.y_tm[i] - clk.ws.y_tm[i]));
  CHECK(worst < 1e-12);
  // and a clock column that is not zero makes the output move with t.
  Lc.W_ih[0] = 0.5;
  decoder_forward(clk.dec.data(), clk.d, z.data(), ref.c.data(), B, T, clk.ws);
  worst = 0;
  for (long i = 0; i < static_cast<long>(T) * B * ref.cfg.D; ++i)
    worst = std::max(worst, std::abs(ref.ws.y_tm[i] - clk.ws.y_tm[i]));
  CHECK(worst > 1e-6);
}
