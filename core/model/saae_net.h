// core/model/saae_net.h: the SAAE's three networks and its three losses, forward
// and backward, templated on the scalar type.
//
// The model (core/model/saae_model.cpp) instantiates these in float; the gradient
// checks (tests/core/test_gradcheck_*.cpp) instantiate the same code in
// double. Parameter views are carved out of one flat buffer per network in
// PyTorch's order (see SaaeModel in core/model/saae_model.h). Shapes: B rows of the
// batch, T steps, D features, H hidden units, Z latent, C condition, W the
// discriminator's width. Buffers of the Workspace are time-major (T, B, ...).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/model/saae_model.h"
#include "core/nn/gru.h"
#include "core/nn/linear.h"
#include "core/nn/saae_workspace.h"

namespace saae {

struct NetDims {
  int D, H, Z, C, W;
  // The discriminator sees [z ; c] instead of z alone (ModelConfig::disc_labels).
  bool disc_c = false;
  // The encoder reads the frames last to first (ModelConfig::reverse_encoder).
  bool enc_reverse = false;
  // The encoder reads the frames both ways, two GRUs whose last states z is
  // made of (ModelConfig::bidirectional_encoder).
  bool enc_bi = false;
  // Width of the state z is made of: H, or 2H for the bidirectional encoder.
  int He() const { return enc_bi ? 2 * H : H; }
  // The decoder's per-step clock inputs (ModelConfig::clock_inputs): 2 per octave.
  int P = 0;
  // Weight of the reconstruction loss's velocity term (ModelConfig::velocity_loss).
  float vel_w = 0;
  // Weight of its amplitude term (ModelConfig::amplitude_loss).
  float amp_w = 0;
  // Width of the discriminator's input: Z, or Z + C when it sees the labels.
  int Zd() const { return Z + (disc_c ? C : 0); }
};

// ---- parameter layouts ------------------------------------------------------

// Encoder: GRU over [x_t ; c] then z = W_z h_T + b_z. Bidirectional: a
// second GRU (the *_r weights, PyTorch's "_reverse") reads the frames last to
// first, and z = W_z [h_T ; h_T^r] + b_z.
template <class P>
struct EncoderLayout {
  P W_ih, W_hh, b_ih, b_hh, W_ih_r, W_hh_r, b_ih_r, b_hh_r, W_z, b_z;
};
template <class P>
EncoderLayout<P> encoder_layout(P base, const NetDims& d) {
  const long G = 3L * d.H, gru = G * (d.D + d.C) + G * d.H + 2 * G;
  EncoderLayout<P> l;
  l.W_ih = base;
  l.W_hh = l.W_ih + G * (d.D + d.C);
  l.b_ih = l.W_hh + G * d.H;
  l.b_hh = l.b_ih + G;
  l.W_ih_r = l.W_ih + (d.enc_bi ? gru : 0);
  l.W_hh_r = l.W_ih_r + G * (d.D + d.C);
  l.b_ih_r = l.W_hh_r + G * d.H;
  l.b_hh_r = l.b_ih_r + G;
  l.W_z = l.W_ih + (d.enc_bi ? 2 : 1) * gru;
  l.b_z = l.W_z + static_cast<long>(d.Z) * d.He();
  return l;
}
inline long encoder_param_count(const NetDims& d) {
  const long G = 3L * d.H;
  return (d.enc_bi ? 2 : 1) * (G * (d.D + d.C) + G * d.H + 2 * G) +
         static_cast<long>(d.Z) * d.He() + d.Z;
}

// Decoder: h_0 = tanh(W_0 [z ; c] + b_0), GRU with input [k_t ; z ; c], y_t = W_y h_t + b_y,
// where k_t (P values) is the clock (decoder_clock_inputs; P = 0 in the reference).
template <class P>
struct DecoderLayout {
  P W_0, b_0, W_ih, W_hh, b_ih, b_hh, W_y, b_y;
};
template <class P>
DecoderLayout<P> decoder_layout(P base, const NetDims& d) {
  const long G = 3L * d.H, K = d.Z + d.C;
  DecoderLayout<P> l;
  l.W_0 = base;
  l.b_0 = l.W_0 + d.H * K;
  l.W_ih = l.b_0 + d.H;
  l.W_hh = l.W_ih + G * (d.P + K);
  l.b_ih = l.W_hh + G * d.H;
  l.b_hh = l.b_ih + G;
  l.W_y = l.b_hh + G;
  l.b_y = l.W_y + static_cast<long>(d.D) * d.H;
  return l;
}
inline long decoder_param_count(const NetDims& d) {
  const long G = 3L * d.H, K = d.Z + d.C;
  return d.H * K + d.H + G * (d.P + K) + G * d.H + 2 * G + static_cast<long>(d.D) * d.H + d.D;
}

// Discriminator: Linear(Zd,W) - LeakyReLU(0.2) - Linear(W,W) - LeakyReLU(0.2) - Linear(W,1),
// Zd = Z, or Z + C when it judges codes together with their labels.
template <class P>
struct DiscLayout {
  P W1, b1, W2, b2, W3, b3;
};
template <class P>
DiscLayout<P> disc_layout(P base, const NetDims& d) {
  DiscLayout<P> l;
  l.W1 = base;
  l.b1 = l.W1 + static_cast<long>(d.W) * d.Zd();
  l.W2 = l.b1 + d.W;
  l.b2 = l.W2 + static_cast<long>(d.W) * d.W;
  l.W3 = l.b2 + d.W;
  l.b3 = l.W3 + d.W;
  return l;
}
inline long disc_param_count(const NetDims& d) {
  return static_cast<long>(d.W) * d.Zd() + d.W + static_cast<long>(d.W) * d.W + d.W + d.W + 1;
}

inline constexpr double leaky_slope = 0.2;

// ---- encoder ------------------------------------------------------------------

// x (B,T,D) batch-major as the caller holds it, c (B,C) -> ws.z (B,Z).
// Keeps ws.x_tm (the frames in order, the reconstruction's target), ws.x_rev
// (last frame first, what the GRU read when d.enc_reverse, and the second
// GRU when d.enc_bi) and ws.enc (with d.enc_bi also ws.enc_r and
// ws.enc_last) for encoder_backward.
template <class S>
void encoder_forward(const S* enc, const NetDims& d, const S* x, const S* c, int B, int T,
                     WorkspaceT<S>& ws) {
  auto L = encoder_layout(enc, d);
  // The frames time-major (T, B, D), so each step's rows are one contiguous slab.
  for (int b = 0; b < B; ++b)
    for (int t = 0; t < T; ++t)
      std::copy_n(x + (static_cast<long>(b) * T + t) * d.D, d.D,
                  ws.x_tm.data() + (static_cast<long>(t) * B + b) * d.D);
  const S* x_enc = ws.x_tm.data();
  if (d.enc_reverse || d.enc_bi) {
    const long slab = static_cast<long>(B) * d.D;
    for (int t = 0; t < T; ++t)
      std::copy_n(ws.x_tm.data() + static_cast<long>(T - 1 - t) * slab, slab,
                  ws.x_rev.data() + t * slab);
    if (d.enc_reverse) x_enc = ws.x_rev.data();
  }
  // The condition is copied too, so that every buffer the products read is
  // aligned alike (core/base/aligned.h) and the step is reproducible.
  if (d.C > 0) std::copy_n(c, static_cast<long>(B) * d.C, ws.c_in.data());
  std::fill_n(ws.enc.h.data(), static_cast<long>(B) * d.H, S(0));  // h_0 = 0
  gru_forward<S>(ws.enc, x_enc, ws.c_in.data(), {L.W_ih, L.W_hh, L.b_ih, L.b_hh, d.D, d.C, d.H}, B,
                 T);
  const S* h_last = ws.enc.h.data() + static_cast<long>(T) * B * d.H;  // (B,H)
  if (d.enc_bi) {
    std::fill_n(ws.enc_r.h.data(), static_cast<long>(B) * d.H, S(0));
    gru_forward<S>(ws.enc_r, ws.x_rev.data(), ws.c_in.data(),
                   {L.W_ih_r, L.W_hh_r, L.b_ih_r, L.b_hh_r, d.D, d.C, d.H}, B, T);
    // [h_T ; h_T^r] (B,2H), row by row.
    const S* h_last_r = ws.enc_r.h.data() + static_cast<long>(T) * B * d.H;
    for (int b = 0; b < B; ++b) {
      std::copy_n(h_last + static_cast<long>(b) * d.H, d.H, ws.enc_last.data() + 2L * b * d.H);
      std::copy_n(h_last_r + static_cast<long>(b) * d.H, d.H,
                  ws.enc_last.data() + (2L * b + 1) * d.H);
    }
    h_last = ws.enc_last.data();
  }
  linear_forward<S>(ws.z.data(), h_last, {L.W_z, L.b_z, d.He(), d.Z}, B);
}

// dz (B,Z) -> adds dL/d(encoder parameters) into genc. Uses the caches of
// the last encoder_forward.
template <class S>
void encoder_backward(S* genc, const S* dz, const S* enc, const NetDims& d, int B, int T,
                      WorkspaceT<S>& ws) {
  auto L = encoder_layout(enc, d);
  auto gL = encoder_layout(genc, d);
  const long BH = static_cast<long>(B) * d.H;
  S* dhT = ws.dH.data();  // (B,H): dL/dh_T, the only state the (first) GRU emits
  if (!d.enc_bi) {
    std::fill_n(dhT, BH, S(0));
    linear_backward<S>(dhT, {gL.W_z, gL.b_z}, dz, ws.enc.h.data() + static_cast<long>(T) * B * d.H,
                       {L.W_z, L.b_z, d.H, d.Z}, B);
  } else {
    // dL/d[h_T ; h_T^r] (B,2H), then split into the two GRUs' dL/dh_T.
    std::fill_n(ws.d_enc_last.data(), 2 * BH, S(0));
    linear_backward<S>(ws.d_enc_last.data(), {gL.W_z, gL.b_z}, dz, ws.enc_last.data(),
                       {L.W_z, L.b_z, d.He(), d.Z}, B);
    for (int b = 0; b < B; ++b) {
      std::copy_n(ws.d_enc_last.data() + 2L * b * d.H, d.H, dhT + static_cast<long>(b) * d.H);
      std::copy_n(ws.d_enc_last.data() + (2L * b + 1) * d.H, d.H,
                  ws.dhT_r.data() + static_cast<long>(b) * d.H);
    }
  }
  gru_backward<S>({gL.W_ih, gL.W_hh, gL.b_ih, gL.b_hh}, nullptr, nullptr, nullptr, nullptr, dhT,
                  ws.enc, d.enc_reverse ? ws.x_rev.data() : ws.x_tm.data(), ws.c_in.data(),
                  {L.W_ih, L.W_hh, L.b_ih, L.b_hh, d.D, d.C, d.H}, B, T, ws);
  if (d.enc_bi)
    gru_backward<S>({gL.W_ih_r, gL.W_hh_r, gL.b_ih_r, gL.b_hh_r}, nullptr, nullptr, nullptr,
                    nullptr, ws.dhT_r.data(), ws.enc_r, ws.x_rev.data(), ws.c_in.data(),
                    {L.W_ih_r, L.W_hh_r, L.b_ih_r, L.b_hh_r, d.D, d.C, d.H}, B, T, ws);
}

// ---- decoder ------------------------------------------------------------------

// The clock (T, B, P) time-major: for octave k, sin and cos of 2 pi t / p_k
// with p_k = decoder_clock_period(k), the same for every row of the batch.
template <class S>
void decoder_clock_inputs(const NetDims& d, int B, int T, S* out) {
  for (int t = 0; t < T; ++t) {
    S* row = out + static_cast<long>(t) * B * d.P;
    for (int k = 0; k < d.P / 2; ++k) {
      const double a =
          2.0 * 3.14159265358979323846 * t / static_cast<double>(decoder_clock_period(k));
      row[2 * k] = static_cast<S>(std::sin(a));
      row[2 * k + 1] = static_cast<S>(std::cos(a));
    }
    for (int b = 1; b < B; ++b) std::copy_n(row, d.P, row + static_cast<long>(b) * d.P);
  }
}

// z (B,Z), c (B,C) -> ws.y_tm (T,B,D) time-major. Keeps ws.zc and ws.dec.
template <class S>
void decoder_forward(const S* dec, const NetDims& d, const S* z, const S* c, int B, int T,
                     WorkspaceT<S>& ws) {
  auto L = decoder_layout(dec, d);
  const int K = d.Z + d.C;
  for (int b = 0; b < B; ++b) {
    std::copy_n(z + static_cast<long>(b) * d.Z, d.Z, ws.zc.data() + static_cast<long>(b) * K);
    if (d.C > 0) std::copy_n(c + static_cast<long>(b) * d.C, d.C, ws.zc.data() + static_cast<long>(b) * K + d.Z);
  }
  S* h0 = ws.dec.h.data();  // (B,H) slab 0 of the GRU's states
  linear_forward<S>(h0, ws.zc.data(), {L.W_0, L.b_0, K, d.H}, B);
  MapR<S>(h0, B, d.H).array() = MapR<S>(h0, B, d.H).array().tanh();
  if (d.P > 0) decoder_clock_inputs(d, B, T, ws.clock.data());
  gru_forward<S>(ws.dec, d.P > 0 ? ws.clock.data() : nullptr, ws.zc.data(),
                 {L.W_ih, L.W_hh, L.b_ih, L.b_hh, d.P, K, d.H}, B, T);
  linear_forward<S>(ws.y_tm.data(), ws.dec.h.data() + static_cast<long>(B) * d.H, {L.W_y, L.b_y, d.H, d.D},
                    static_cast<long>(T) * B);
}

// dy (T,B,D) in ws.dy -> adds dL/d(decoder parameters) into gdec and writes
// dL/dz (B,Z) into dz. Uses the caches of the last decoder_forward.
template <class S>
void decoder_backward(S* gdec, S* dz, const S* dec, const NetDims& d, int B, int T, WorkspaceT<S>& ws) {
  auto L = decoder_layout(dec, d);
  auto gL = decoder_layout(gdec, d);
  const int K = d.Z + d.C;
  const long TB = static_cast<long>(T) * B;
  const S* Hs = ws.dec.h.data() + static_cast<long>(B) * d.H;  // h_1..h_T (T*B, H)
  std::fill_n(ws.dH.data(), TB * d.H, S(0));
  linear_backward<S>(ws.dH.data(), {gL.W_y, gL.b_y}, ws.dy.data(), Hs, {L.W_y, L.b_y, d.H, d.D}, TB);
  std::fill_n(ws.dzc.data(), static_cast<long>(B) * K, S(0));
  S* dh0 = ws.dh.data();
  gru_backward<S>({gL.W_ih, gL.W_hh, gL.b_ih, gL.b_hh}, nullptr, ws.dzc.data(), dh0, ws.dH.data(),
                  nullptr, ws.dec, d.P > 0 ? ws.clock.data() : nullptr, ws.zc.data(),
                  {L.W_ih, L.W_hh, L.b_ih, L.b_hh, d.P, K, d.H}, B, T, ws);
  // Through h_0 = tanh(W_0 [z;c] + b_0); dh0 is reused in place as the pre-activation gradient.
  MapR<S>(dh0, B, d.H).array() *= S(1) - CMapR<S>(ws.dec.h.data(), B, d.H).array().square();
  linear_backward<S>(ws.dzc.data(), {gL.W_0, gL.b_0}, dh0, ws.zc.data(), {L.W_0, L.b_0, K, d.H}, B);
  if (dz)
    for (int b = 0; b < B; ++b)
      std::copy_n(ws.dzc.data() + static_cast<long>(b) * K, d.Z, dz + static_cast<long>(b) * d.Z);
}

// ---- discriminator ------------------------------------------------------------

// ws.dz_in (N,Zd) -> ws.d_logit (N). Keeps ws.d_h1, ws.d_h2.
template <class S>
void disc_forward(const S* disc, const NetDims& d, int N, WorkspaceT<S>& ws) {
  auto L = disc_layout(disc, d);
  linear_forward<S>(ws.d_h1.data(), ws.dz_in.data(), {L.W1, L.b1, d.Zd(), d.W}, N);
  leaky_relu_forward(ws.d_h1.data(), static_cast<long>(N) * d.W, S(leaky_slope));
  linear_forward<S>(ws.d_h2.data(), ws.d_h1.data(), {L.W2, L.b2, d.W, d.W}, N);
  leaky_relu_forward(ws.d_h2.data(), static_cast<long>(N) * d.W, S(leaky_slope));
  linear_forward<S>(ws.d_logit.data(), ws.d_h2.data(), {L.W3, L.b3, d.W, 1}, N);
}

// ws.d_dl (N) -> adds dL/d(D parameters) into gdisc (when not null) and
// writes dL/d(input) into ws.d_dz (N,Zd) when want_dz.
template <class S>
void disc_backward(S* gdisc, bool want_dz, const S* disc, const NetDims& d, int N, WorkspaceT<S>& ws) {
  auto L = disc_layout(disc, d);
  DiscLayout<S*> gL{};
  if (gdisc) gL = disc_layout(gdisc, d);
  const long NW = static_cast<long>(N) * d.W;
  std::fill_n(ws.d_dh2.data(), NW, S(0));
  linear_backward<S>(ws.d_dh2.data(), {gL.W3, gL.b3}, ws.d_dl.data(), ws.d_h2.data(), {L.W3, L.b3, d.W, 1}, N);
  leaky_relu_backward(ws.d_dh2.data(), ws.d_h2.data(), NW, S(leaky_slope));
  std::fill_n(ws.d_dh1.data(), NW, S(0));
  linear_backward<S>(ws.d_dh1.data(), {gL.W2, gL.b2}, ws.d_dh2.data(), ws.d_h1.data(), {L.W2, L.b2, d.W, d.W}, N);
  leaky_relu_backward(ws.d_dh1.data(), ws.d_h1.data(), NW, S(leaky_slope));
  if (want_dz) std::fill_n(ws.d_dz.data(), static_cast<long>(N) * d.Zd(), S(0));
  linear_backward<S>(want_dz ? ws.d_dz.data() : nullptr, {gL.W1, gL.b1}, ws.d_dh1.data(), ws.dz_in.data(),
                     {L.W1, L.b1, d.Zd(), d.W}, N);
}

// Row n of the discriminator's input: z (Z), then c (C) when it sees the labels.
template <class S>
void disc_input_row(const NetDims& d, S* row, const S* z, const S* c) {
  std::copy_n(z, d.Z, row);
  if (d.disc_c && d.C > 0) std::copy_n(c, d.C, row + d.Z);
}

// ---- losses -----------------------------------------------------------------

// Stable softplus log(1 + e^x) and logistic sigmoid.
template <class S>
S softplus(S x) {
  return std::max(x, S(0)) + std::log1p(std::exp(-std::abs(x)));
}
template <class S>
S sigmoid(S x) {
  return x >= 0 ? S(1) / (S(1) + std::exp(-x)) : std::exp(x) / (S(1) + std::exp(x));
}

// L_rec = mean over B,T,D of (y - x)^2 with y = Dec(Enc(x)), returned.
// With a velocity weight w (d.vel_w > 0) the loss trained is L_rec plus
// w times the mean over B, the T-1 steps and D of ((y_t - y_t-1) -
// (x_t - x_t-1))^2, written into *velocity_term when not null. With an
// amplitude weight a (d.amp_w > 0) it adds a times the mean over B and D of
// (s_y - s_x)^2 + (r_y - r_x)^2, s the feature's standard deviation over the
// window's T frames and r the root mean square of its T-1 frame-to-frame
// steps (each sqrt(. + 1e-4)), written into *amplitude_term: a term blind to
// phase, so that a motion whose phase the decoder cannot tell (a wave's, a
// tremor's) keeps its size instead of averaging out to the still mean. Writes the
// gradient of that sum w.r.t. y into ws.dy (T,B,D) when want_grad. Needs
// ws.x_tm and ws.y_tm.
template <class S>
S rec_loss(const NetDims& d, int B, int T, bool want_grad, WorkspaceT<S>& ws,
           S* velocity_term = nullptr, S* amplitude_term = nullptr) {
  const long n = static_cast<long>(T) * B * d.D;
  double sum = 0;
  const S scale = S(2) / static_cast<S>(n);
  for (long i = 0; i < n; ++i) {
    const S e = ws.y_tm[i] - ws.x_tm[i];
    sum += static_cast<double>(e) * e;
    if (want_grad) ws.dy[i] = scale * e;
  }
  double vsum = 0;
  if (d.vel_w > 0 && T > 1) {
    // Time-major: step t's row of B*D values follows step t-1's.
    const long row = static_cast<long>(B) * d.D, nv = n - row;
    const S vscale = S(2) * static_cast<S>(d.vel_w) / static_cast<S>(nv);
    for (long i = row; i < n; ++i) {
      const S v = (ws.y_tm[i] - ws.x_tm[i]) - (ws.y_tm[i - row] - ws.x_tm[i - row]);
      vsum += static_cast<double>(v) * v;
      if (want_grad) {
        ws.dy[i] += vscale * v;
        ws.dy[i - row] -= vscale * v;
      }
    }
    vsum *= static_cast<double>(d.vel_w) / static_cast<double>(nv);
  }
  double asum = 0;
  if (d.amp_w > 0 && T > 1) {
    // Per window and feature (column j of a time-major row of B*D values):
    // its spread and its speed over the T frames, generated against real.
    // Each pass walks the rows in memory order; every column still sums
    // its frames first to last.
    const long row = static_cast<long>(B) * d.D;
    const double eps = 1e-4, w = static_cast<double>(d.amp_w) / static_cast<double>(row);
    ws.amp_sums.assign(static_cast<std::size_t>(6 * row), 0.0);
    double *my = ws.amp_sums.data(), *mx = my + row, *vy = mx + row, *vx = vy + row, *ey = vx + row,
           *ex = ey + row;
    for (int t = 0; t < T; ++t)
      for (long j = 0; j < row; ++j) {
        my[j] += ws.y_tm[t * row + j];
        mx[j] += ws.x_tm[t * row + j];
      }
    for (long j = 0; j < row; ++j) {
      my[j] /= T;
      mx[j] /= T;
    }
    for (int t = 0; t < T; ++t)
      for (long j = 0; j < row; ++j) {
        const long i = t * row + j;
        const double cy = ws.y_tm[i] - my[j], cx = ws.x_tm[i] - mx[j];
        vy[j] += cy * cy;
        vx[j] += cx * cx;
        if (t == 0) continue;
        const double sy = double(ws.y_tm[i]) - ws.y_tm[i - row],
                     sx = double(ws.x_tm[i]) - ws.x_tm[i - row];
        ey[j] += sy * sy;
        ex[j] += sx * sx;
      }
    // vy, ey become the gradient's factors: d/dy_t of the spread is
    // (y_t - mean) / (T spread), of the speed the steps either side of t
    // over ((T - 1) speed).
    for (long j = 0; j < row; ++j) {
      const double spread_y = std::sqrt(vy[j] / T + eps), spread_x = std::sqrt(vx[j] / T + eps);
      const double speed_y = std::sqrt(ey[j] / (T - 1) + eps),
                   speed_x = std::sqrt(ex[j] / (T - 1) + eps);
      asum += w * ((spread_y - spread_x) * (spread_y - spread_x) +
                   (speed_y - speed_x) * (speed_y - speed_x));
      vy[j] = 2 * w * (spread_y - spread_x) / (T * spread_y);
      ey[j] = 2 * w * (speed_y - speed_x) / ((T - 1) * speed_y);
    }
    if (want_grad)
      for (int t = 0; t < T; ++t)
        for (long j = 0; j < row; ++j) {
          const long i = t * row + j;
          ws.dy[i] += static_cast<S>(vy[j] * (ws.y_tm[i] - my[j]));
          if (t == 0) continue;
          const double step = double(ws.y_tm[i]) - ws.y_tm[i - row];
          ws.dy[i] += static_cast<S>(ey[j] * step);
          ws.dy[i - row] -= static_cast<S>(ey[j] * step);
        }
  }
  if (amplitude_term) *amplitude_term = static_cast<S>(asum);
  if (velocity_term) *velocity_term = static_cast<S>(vsum);
  return static_cast<S>(sum / static_cast<double>(n));
}

// Phase 1: L_rec and its gradient w.r.t. encoder and decoder (genc, gdec are
// overwritten). Leaves the encoder's output in ws.z.
template <class S>
S ae_loss_grad(S* genc, S* gdec, const S* enc, const S* dec, const NetDims& d, const S* x, const S* c, int B,
               int T, WorkspaceT<S>& ws) {
  encoder_forward(enc, d, x, c, B, T, ws);
  decoder_forward(dec, d, ws.z.data(), c, B, T, ws);
  const S loss = rec_loss(d, B, T, true, ws);
  std::fill_n(genc, encoder_param_count(d), S(0));
  std::fill_n(gdec, decoder_param_count(d), S(0));
  decoder_backward(gdec, ws.dz.data(), dec, d, B, T, ws);
  encoder_backward(genc, ws.dz.data(), enc, d, B, T, ws);
  return loss;
}

// Phase 2: L_D = BCE(D(z_real), 1) + BCE(D(z_fake), 0), each a mean over B;
// its gradient w.r.t. D into gdisc (overwritten). acc (if not null) gets the
// fraction of real logits > 0 and fake logits < 0. When the discriminator
// sees the labels, both z_real[b] and z_fake[b] are judged with c[b] (B,C):
// a prior sample paired with the labels of the window it competes with, so
// that what D can tell apart is only how the codes of each label differ
// from p(z).
template <class S>
S disc_loss_grad(S* gdisc, const S* disc, const NetDims& d, const S* z_real, const S* z_fake, const S* c,
                 int B, WorkspaceT<S>& ws, S* acc) {
  const int Zd = d.Zd();
  for (int b = 0; b < B; ++b) {
    const S* cb = c ? c + static_cast<long>(b) * d.C : nullptr;
    disc_input_row(d, ws.dz_in.data() + static_cast<long>(b) * Zd, z_real + static_cast<long>(b) * d.Z, cb);
    disc_input_row(d, ws.dz_in.data() + static_cast<long>(B + b) * Zd, z_fake + static_cast<long>(b) * d.Z, cb);
  }
  disc_forward(disc, d, 2 * B, ws);
  double lr = 0, lf = 0;
  int correct = 0;
  for (int b = 0; b < B; ++b) {
    const S l = ws.d_logit[b], f = ws.d_logit[B + b];
    lr += softplus(-l);  // BCE(l, 1)
    lf += softplus(f);   // BCE(f, 0)
    ws.d_dl[b] = (sigmoid(l) - S(1)) / S(B);
    ws.d_dl[B + b] = sigmoid(f) / S(B);
    correct += (l > 0) + (f < 0);
  }
  if (acc) *acc = static_cast<S>(correct) / static_cast<S>(2 * B);
  std::fill_n(gdisc, disc_param_count(d), S(0));
  disc_backward(gdisc, false, disc, d, 2 * B, ws);
  return static_cast<S>(lr / B + lf / B);
}

// Phase 3: L_G = BCE(D(z), 1) for z = ws.z from the last encoder_forward
// (whose caches are still in ws, the condition in ws.c_in); its gradient
// w.r.t. the encoder only into genc (overwritten).
template <class S>
S gen_loss_grad_cached(S* genc, const S* enc, const S* disc, const NetDims& d, int B, int T,
                       WorkspaceT<S>& ws) {
  const int Zd = d.Zd();
  for (int b = 0; b < B; ++b)
    disc_input_row(d, ws.dz_in.data() + static_cast<long>(b) * Zd, ws.z.data() + static_cast<long>(b) * d.Z,
                   ws.c_in.data() + static_cast<long>(b) * d.C);
  disc_forward(disc, d, B, ws);
  double loss = 0;
  for (int b = 0; b < B; ++b) {
    const S l = ws.d_logit[b];
    loss += softplus(-l);
    ws.d_dl[b] = (sigmoid(l) - S(1)) / S(B);
  }
  disc_backward<S>(nullptr, true, disc, d, B, ws);
  // Only the code's columns of dL/d(input) reach the encoder; the labels are data.
  const S* dz = ws.d_dz.data();
  if (Zd != d.Z) {
    for (int b = 0; b < B; ++b)
      std::copy_n(ws.d_dz.data() + static_cast<long>(b) * Zd, d.Z, ws.dz.data() + static_cast<long>(b) * d.Z);
    dz = ws.dz.data();
  }
  std::fill_n(genc, encoder_param_count(d), S(0));
  encoder_backward(genc, dz, enc, d, B, T, ws);
  return static_cast<S>(loss / B);
}

}  // namespace saae

// ---- workspace sizing -------------------------------------------------------

namespace saae {

inline NetDims net_dims(const ModelConfig& c) {
  NetDims d{c.D, c.H, c.Z, c.C(), c.disc_width};
  d.disc_c = c.disc_labels && c.C() > 0;
  d.enc_reverse = c.reverse_encoder;
  d.enc_bi = c.bidirectional_encoder;
  d.P = c.clock_inputs();
  d.vel_w = c.velocity_loss;
  d.amp_w = c.amplitude_loss;
  return d;
}

template <class S>
void WorkspaceT<S>::reserve(const ModelConfig& config, int B, int T) {
  const NetDims d = net_dims(config);
  // Every field that sizes a buffer: a reversed encoder needs x_rev, a clock dec.gi and clock.
  const std::array<int, 8> dims{d.D, d.H,    d.Z, d.C,
                                d.W, d.Zd(), d.P, (d.enc_reverse ? 1 : 0) + (d.enc_bi ? 2 : 0)};
  if (dims != this->dims) {  // another model: start from scratch
    *this = WorkspaceT<S>{};
    this->dims = dims;
  }
  if (B <= cap_B && T <= cap_T) return;
  B = std::max(B, cap_B);
  T = std::max(T, cap_T);
  const long b = B, tb = static_cast<long>(T) * B, G = 3L * d.H;
  auto grow = [](AlignedVector<S>& v, long n) {
    if (v.size() < static_cast<std::size_t>(n)) v.resize(static_cast<std::size_t>(n));
  };
  // The bidirectional encoder's second GRU has buffers of its own.
  for (GruBuffers<S>* g : {&enc, &dec, d.enc_bi ? &enc_r : nullptr}) {
    if (!g) continue;
    grow(g->h, tb * d.H + b * d.H);
    grow(g->gates, tb * G);
    grow(g->ghn, tb * d.H);
    grow(g->gc, b * G);
    grow(g->gh, b * G);
  }
  grow(enc.gi, tb * G);
  grow(x_tm, tb * d.D);
  if (d.enc_reverse || d.enc_bi) grow(x_rev, tb * d.D);
  if (d.enc_bi) {
    grow(enc_r.gi, tb * G);
    grow(enc_last, 2 * b * d.H);
    grow(d_enc_last, 2 * b * d.H);
    grow(dhT_r, b * d.H);
  }
  if (d.P > 0) {
    grow(dec.gi, tb * G);
    grow(clock, tb * d.P);
  }
  grow(c_in, b * d.C);
  grow(z, b * d.Z);
  grow(zc, b * (d.Z + d.C));
  grow(y_tm, tb * d.D);
  grow(dgi, tb * G);
  grow(dgh, tb * G);
  grow(dh, b * d.H);
  grow(dH, tb * d.H);
  grow(dsum, b * G);
  grow(dy, tb * d.D);
  grow(dzc, b * (d.Z + d.C));
  grow(dz, b * d.Z);
  grow(dz_in, 2 * b * d.Zd());
  grow(d_h1, 2 * b * d.W);
  grow(d_h2, 2 * b * d.W);
  grow(d_logit, 2 * b);
  grow(d_dl, 2 * b);
  grow(d_dh1, 2 * b * d.W);
  grow(d_dh2, 2 * b * d.W);
  grow(d_dz, 2 * b * d.Zd());
  g_enc.assign(static_cast<std::size_t>(encoder_param_count(d)), S(0));
  g_dec.assign(static_cast<std::size_t>(decoder_param_count(d)), S(0));
  g_disc.assign(static_cast<std::size_t>(disc_param_count(d)), S(0));
  cap_B = B;
  cap_T = T;
}

}  // namespace saae
