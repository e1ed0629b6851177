// core/nn/saae_workspace.h: every scratch buffer of the model's passes.
//
// A Workspace is allocated once and reused: each entry point calls
// `reserve(config, B, T)`, which grows the buffers only when a larger batch or
// sequence than before arrives, so a training loop allocates nothing per step.
// Activations are stored time-major, (T, B, ...): the slab of step t is
// contiguous for the recurrent products, and all T slabs together form one
// (T*B, ...) matrix for the batched input projections and weight gradients.
// It is templated on the scalar so the double gradient checks use the same
// code; `Workspace` is the float one the model uses.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "core/base/aligned.h"

namespace saae {

struct ModelConfig;

template <class S>
struct GruBuffers {
  AlignedVector<S> h;      // (T+1, B, H) h_0 .. h_T
  AlignedVector<S> gates;  // (T, B, 3H) r, u, n after their nonlinearities
  AlignedVector<S> ghn;    // (T, B, H) W_hn h_{t-1} + b_hn, needed by dr
  AlignedVector<S> gi;     // (T, B, 3H) input projections of the per-step input, with b_ih
  AlignedVector<S> gc;     // (B, 3H) projection of the constant input (with b_ih when there is no per-step input)
  AlignedVector<S> gh;     // (B, 3H) per-step recurrent projection
};

template <class S>
struct WorkspaceT {
  int cap_B = 0, cap_T = 0;       // sizes the buffers were reserved for
  std::array<int, 8> dims{};  // D, H, Z, C, W, Zd, P, encoder (1 reversed, 2 bidirectional) of the
                              // model they were reserved for
  // Encoder.
  AlignedVector<S> x_tm;  // (T, B, D) the input windows, time-major
  AlignedVector<S> x_rev;  // (T, B, D) the same, last frame first (a reversed encoder's input)
  AlignedVector<S> c_in;  // (B, C) the condition
  GruBuffers<S> enc;
  GruBuffers<S> enc_r;        // the bidirectional encoder's second GRU (last frame first)
  AlignedVector<S> enc_last;  // (B, 2H) its [h_T ; h_T^r]
  AlignedVector<S> z;     // (B, Z) encoder output
  // Decoder.
  AlignedVector<S> zc;    // (B, Z+C) [z ; c]
  AlignedVector<S> clock;  // (T, B, P) the decoder's clock inputs
  GruBuffers<S> dec;
  AlignedVector<S> y_tm;  // (T, B, D) decoder output, time-major
  // Backward scratch shared by encoder and decoder (they run one after the other).
  AlignedVector<S> dgi;   // (T, B, 3H) dL/d input pre-activations [dr; du; dn]
  AlignedVector<S> dgh;   // (T, B, 3H) dL/d recurrent pre-activations [dr; du; r*dn]
  AlignedVector<S> dh;    // (B, H) running dL/dh_t
  AlignedVector<S> dH;    // (T, B, H) dL/d decoder outputs h_1..h_T
  AlignedVector<S> dsum;  // (B, 3H) sum over t of dgi (the constant input's gradient)
  AlignedVector<S> dy;    // (T, B, D) dL/dy
  AlignedVector<S> dzc;   // (B, Z+C)
  AlignedVector<S> dz;    // (B, Z)
  AlignedVector<S> d_enc_last;  // (B, 2H) dL/d[h_T ; h_T^r]
  AlignedVector<S> dhT_r;       // (B, H) its second half, dL/dh_T^r
  // Discriminator over up to 2B codes (phase 2 stacks real over fake).
  AlignedVector<S> dz_in;   // (2B, Zd) its input: z, or [z ; c] when it sees the labels
  AlignedVector<S> d_h1;    // (2B, W) after the first LeakyReLU
  AlignedVector<S> d_h2;    // (2B, W) after the second LeakyReLU
  AlignedVector<S> d_logit; // (2B)
  AlignedVector<S> d_dl;    // (2B) dL/dlogit
  AlignedVector<S> d_dh1;   // (2B, W)
  AlignedVector<S> d_dh2;   // (2B, W)
  AlignedVector<S> d_dz;    // (2B, Zd) dL/d(input) through D
  // Gradients of the three flat parameter buffers.
  AlignedVector<S> g_enc, g_dec, g_disc;
  // (6, B, D) the amplitude term's per-window, per-feature sums, in double
  // (rec_loss sizes it on its first call and reuses it on every step after).
  std::vector<double> amp_sums;

  void reserve(const ModelConfig& config, int B, int T);
};

using Workspace = WorkspaceT<float>;

}  // namespace saae
