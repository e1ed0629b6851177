// Gradient checks of the layers (linear, GRU over a sequence, discriminator)
// in double by central differences: the templated code the model runs in float.
#include <catch2/catch.hpp>

#include "core/model/saae_net.h"
#include "tests/core/gradcheck_util.h"

using namespace saae;
using saae::test::gradcheck;
using saae::test::random_vec;

namespace {
double dot(const double* a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < b.size(); ++i) s += a[i] * b[i];
  return s;
}
}  // namespace

TEST_CASE("gradcheck linear layer", "[gradcheck]") {
  std::mt19937_64 rng(1);
  const int N = 4, I = 5, O = 3;
  auto x = random_vec(N * I, rng), W = random_vec(O * I, rng), b = random_vec(O, rng), R = random_vec(N * O, rng);
  std::vector<double> y(N * O);
  auto loss = [&] {
    linear_forward<double>(y.data(), x.data(), {W.data(), b.data(), I, O}, N);
    return dot(y.data(), R);
  };
  std::vector<double> dx(N * I, 0.0), dW(O * I, 0.0), db(O, 0.0);
  loss();
  linear_backward<double>(dx.data(), {dW.data(), db.data()}, R.data(), x.data(), {W.data(), b.data(), I, O}, N);
  CHECK(gradcheck(x, dx, loss) < 1e-8);
  CHECK(gradcheck(W, dW, loss) < 1e-8);
  CHECK(gradcheck(b, db, loss) < 1e-8);
}

TEST_CASE("gradcheck GRU over a sequence", "[gradcheck]") {
  std::mt19937_64 rng(2);
  const ModelConfig cfg = saae::test::check_config();
  const int B = 3, T = 5, Is = 3, Ic = 2, H = cfg.H, G = 3 * H;
  WorkspaceT<double> ws;
  ws.reserve(cfg, B, T);
  auto W_ih = random_vec(G * (Is + Ic), rng, 0.8), W_hh = random_vec(G * H, rng, 0.8);
  auto b_ih = random_vec(G, rng, 0.5), b_hh = random_vec(G, rng, 0.5);
  auto xs = random_vec(T * B * Is, rng), xc = random_vec(B * Ic, rng), h0 = random_vec(B * H, rng, 0.9);
  auto RH = random_vec(T * B * H, rng), RT = random_vec(B * H, rng);
  auto loss = [&] {
    std::copy(h0.begin(), h0.end(), ws.enc.h.begin());
    gru_forward<double>(ws.enc, xs.data(), xc.data(), {W_ih.data(), W_hh.data(), b_ih.data(), b_hh.data(), Is, Ic, H},
                        B, T);
    // Every output state h_1..h_T feeds the loss, and h_T once more.
    return dot(ws.enc.h.data() + B * H, RH) + dot(ws.enc.h.data() + T * B * H, RT);
  };
  loss();
  std::vector<double> gW_ih(W_ih.size(), 0.0), gW_hh(W_hh.size(), 0.0), gb_ih(G, 0.0), gb_hh(G, 0.0);
  std::vector<double> dxs(xs.size(), 0.0), dxc(xc.size(), 0.0), dh0(h0.size(), 0.0);
  gru_backward<double>({gW_ih.data(), gW_hh.data(), gb_ih.data(), gb_hh.data()}, dxs.data(), dxc.data(), dh0.data(),
                       RH.data(), RT.data(), ws.enc, xs.data(), xc.data(),
                       {W_ih.data(), W_hh.data(), b_ih.data(), b_hh.data(), Is, Ic, H}, B, T, ws);
  CHECK(gradcheck(W_ih, gW_ih, loss) < 1e-7);
  CHECK(gradcheck(W_hh, gW_hh, loss) < 1e-7);
  CHECK(gradcheck(b_ih, gb_ih, loss) < 1e-7);
  CHECK(gradcheck(b_hh, gb_hh, loss) < 1e-7);
  CHECK(gradcheck(xs, dxs, loss) < 1e-7);
  CHECK(gradcheck(xc, dxc, loss) < 1e-7);
  CHECK(gradcheck(h0, dh0, loss) < 1e-7);
}

TEST_CASE("gradcheck discriminator", "[gradcheck]") {
  std::mt19937_64 rng(3);
  const ModelConfig cfg = saae::test::check_config();
  const NetDims d = net_dims(cfg);
  const int N = 5;
  WorkspaceT<double> ws;
  ws.reserve(cfg, N, 1);  // room for 2N codes
  auto disc = random_vec(disc_param_count(d), rng, 0.7);
  auto z = random_vec(N * d.Z, rng, 1.5), R = random_vec(N, rng);
  auto loss = [&] {
    std::copy(z.begin(), z.end(), ws.dz_in.begin());
    disc_forward(disc.data(), d, N, ws);
    return dot(ws.d_logit.data(), R);
  };
  loss();
  std::copy(R.begin(), R.end(), ws.d_dl.begin());
  std::vector<double> gdisc(disc.size(), 0.0);
  disc_backward(gdisc.data(), true, disc.data(), d, N, ws);
  std::vector<double> dz(ws.d_dz.begin(), ws.d_dz.begin() + N * d.Z);
  CHECK(gradcheck(disc, gdisc, loss) < 1e-7);
  CHECK(gradcheck(z, dz, loss) < 1e-7);
}
