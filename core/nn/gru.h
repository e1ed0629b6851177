// core/nn/gru.h: a GRU layer over a whole sequence, forward and backward.
//
// PyTorch's gate convention (rows of W_ih and W_hh are stacked [r; u; n]):
//   r = sigm(W_ir x + b_ir + W_hr h + b_hr);  u = sigm(W_iu x + b_iu + W_hu h + b_hu)
//   n = tanh(W_in x + b_in + r * (W_hn h + b_hn));  h' = n + u * (h - n)
// The input of step t is [xs_t ; xc]: a per-step part xs (Is columns, the
// encoder's frames) and a constant part xc (Ic columns, the condition c, or
// the decoder's whole [z ; c]); W_ih's columns are laid out the same way.
// Splitting the input this way lets the constant part be projected once
// instead of at every step, and spares building [x_t ; c] at all.
//
// Speed: the per-step inputs are projected for all T*B rows in one GEMM, and
// the weight gradients are single GEMMs over the stacked (T*B) rows, e.g.
// dW_hh = sum_t dgh_t^T h_{t-1} = dgh^T H_prev. Only the recurrent products
// h_{t-1} W_hh^T (forward) and dgh_t W_hh (backward) run step by step, on
// per-thread row blocks (core/base/parallel.h).
#pragma once

#include <cassert>

#include "core/nn/linear.h"
#include "core/base/parallel.h"
#include "core/nn/saae_workspace.h"

namespace saae {

template <class S>
struct GruParams {
  const S* W_ih;  // (3H, Is+Ic) columns [xs ; xc]
  const S* W_hh;  // (3H, H)
  const S* b_ih;  // (3H)
  const S* b_hh;  // (3H)
  int Is, Ic, H;
  int I() const { return Is + Ic; }
};
template <class S>
struct GruGrads {
  S* W_ih;  // (3H, Is+Ic)
  S* W_hh;  // (3H, H)
  S* b_ih;  // (3H)
  S* b_hh;  // (3H)
};

// Rows per thread below which splitting the batch is not worth a thread.
inline constexpr int gru_min_rows_per_thread = 8;

// Forward over T steps for B rows. cache.h must hold B*H values of h_0 in
// its first slab (zeros for the encoder); on return it holds h_0..h_T
// (T+1, B, H), with the gates (T, B, 3H) and W_hn h + b_hn (T, B, H) kept for
// backward. xs (T, B, Is) time-major, or null when Is = 0; xc (B, Ic), or
// null when Ic = 0. The buffers must be reserved for (B, T).
template <class S>
void gru_forward(GruBuffers<S>& cache, const S* xs, const S* xc, const GruParams<S>& p, int B, int T) {
  const int H = p.H, G = 3 * H, I = p.I();
  // The constant input's projection (B, 3H), with b_ih folded in.
  MapR<S> GC(cache.gc.data(), B, G);
  GC.rowwise() = CMapRowV<S>(p.b_ih, G);
  if (p.Ic > 0)
    GC.noalias() += CMapR<S>(xc, B, p.Ic) * CMapRS<S>(p.W_ih + p.Is, G, p.Ic, Eigen::OuterStride<>(I)).transpose();
  // The per-step input's projection for all T*B rows at once (T, B, 3H),
  // plus the constant part.
  if (p.Is > 0) {
    const long TB = static_cast<long>(T) * B;
    MapR<S> GI(cache.gi.data(), TB, G);
    CMapR<S> X(xs, TB, p.Is);
    CMapRS<S> Ws(p.W_ih, G, p.Is, Eigen::OuterStride<>(I));
    for_row_blocks(TB, gemm_split_rows(TB, G, p.Is), [&](long r0, long r1) {
      GI.middleRows(r0, r1 - r0).noalias() = X.middleRows(r0, r1 - r0) * Ws.transpose();
      for (long r = r0; r < r1; ++r) GI.row(r) += GC.row(r % B);
    });
  }
  CMapR<S> Whh(p.W_hh, G, H);
  CMapRowV<S> bhh(p.b_hh, G);
  for_row_blocks(B, gru_min_rows_per_thread, [&](long b0, long b1) {
    const long nb = b1 - b0;
    MapR<S> GH(cache.gh.data() + static_cast<long>(b0) * G, nb, G);  // (nb, 3H) this thread's rows
    for (int t = 0; t < T; ++t) {
      const long slab = static_cast<long>(t) * B;
      CMapR<S> Hp(cache.h.data() + (slab + b0) * H, nb, H);  // h_{t-1}
      MapR<S> Hn(cache.h.data() + (slab + B + b0) * H, nb, H);  // h_t
      const S* gi = p.Is > 0 ? cache.gi.data() + (slab + b0) * G : cache.gc.data() + static_cast<long>(b0) * G;
      CMapR<S> GI(gi, nb, G);
      MapR<S> Gt(cache.gates.data() + (slab + b0) * G, nb, G);
      MapR<S> GHN(cache.ghn.data() + (slab + b0) * H, nb, H);
      GH.noalias() = Hp * Whh.transpose();
      GH.rowwise() += bhh;
      Gt.leftCols(2 * H).array() = (GH.leftCols(2 * H) + GI.leftCols(2 * H)).array().logistic();
      GHN = GH.rightCols(H);
      Gt.rightCols(H).array() =
          (GI.rightCols(H).array() + Gt.leftCols(H).array() * GHN.array()).tanh();
      Hn.array() = Gt.rightCols(H).array() +
                   Gt.middleCols(H, H).array() * (Hp.array() - Gt.rightCols(H).array());
    }
  });
}

// Backward of gru_forward. dH (T, B, H): dL/dh_1..h_T (null when only the
// last state is used); dhT (B, H): extra dL/dh_T (may be null). Adds the
// parameter gradients into g, dL/dxs into dxs (T, B, Is) and dL/dxc into dxc
// (B, Ic) when those are not null, and writes dL/dh_0 into dh0 (B, H) when it
// is not null. Scratch: ws.dgi, ws.dgh, ws.dh, ws.dsum.
template <class S>
void gru_backward(const GruGrads<S>& g, S* dxs, S* dxc, S* dh0, const S* dH, const S* dhT,
                  const GruBuffers<S>& cache, const S* xs, const S* xc, const GruParams<S>& p, int B,
                  int T, WorkspaceT<S>& ws) {
  const int H = p.H, G = 3 * H, I = p.I();
  const long TB = static_cast<long>(T) * B;
  CMapR<S> Whh(p.W_hh, G, H);
  for_row_blocks(B, gru_min_rows_per_thread, [&](long b0, long b1) {
    const long nb = b1 - b0;
    MapR<S> dh(ws.dh.data() + static_cast<long>(b0) * H, nb, H);  // running dL/dh_t, this thread's rows
    const long last = static_cast<long>(T - 1) * B + b0;
    if (dH)
      dh = CMapR<S>(dH + last * H, nb, H);
    else
      dh.setZero();
    if (dhT) dh += CMapR<S>(dhT + static_cast<long>(b0) * H, nb, H);
    for (int t = T - 1; t >= 0; --t) {
      const long row = static_cast<long>(t) * B + b0;
      CMapR<S> Hp(cache.h.data() + row * H, nb, H);  // h_{t-1}
      CMapR<S> Gt(cache.gates.data() + row * G, nb, G);
      CMapR<S> GHN(cache.ghn.data() + row * H, nb, H);
      MapR<S> dGI(ws.dgi.data() + row * G, nb, G);
      MapR<S> dGH(ws.dgh.data() + row * G, nb, G);
      // One fused pass per row (plain arithmetic, which the compiler vectorises):
      // dn_pre = dh (1-u) (1-n^2); du_pre = dh (h-n) u (1-u); dr_pre = dn_pre ghn r (1-r);
      // dgi = [dr; du; dn], dgh = [dr; du; r dn], and dh <- dh u before the recurrent product.
      for (long i = 0; i < nb; ++i) {
        // The buffers never overlap; saying so lets the loop vectorise.
        const S* __restrict gt = Gt.data() + i * G;
        const S* __restrict hp = Hp.data() + i * H;
        const S* __restrict ghn = GHN.data() + i * H;
        S* __restrict di = dGI.data() + i * G;
        S* __restrict dg = dGH.data() + i * G;
        S* __restrict d = dh.data() + i * H;
#pragma omp simd
        for (int j = 0; j < H; ++j) {
          const S r = gt[j], u = gt[H + j], n = gt[2 * H + j], dj = d[j];
          const S dn = dj * (S(1) - u) * (S(1) - n * n);
          const S du = dj * (hp[j] - n) * u * (S(1) - u);
          const S dr = dn * ghn[j] * r * (S(1) - r);
          di[j] = dr;
          di[H + j] = du;
          di[2 * H + j] = dn;
          dg[j] = dr;
          dg[H + j] = du;
          dg[2 * H + j] = dn * r;
          d[j] = dj * u;
        }
      }
      dh.noalias() += dGH * Whh;
      if (t > 0 && dH) dh += CMapR<S>(dH + (row - B) * H, nb, H);
    }
  });
  if (dh0) MapR<S>(dh0, B, H) = CMapR<S>(ws.dh.data(), B, H);
  // Weight gradients as single products over the stacked T*B rows, split
  // over the rows of the result (the gate units).
  CMapR<S> dGI(ws.dgi.data(), TB, G), dGH(ws.dgh.data(), TB, G);
  CMapR<S> Hprev(cache.h.data(), TB, H);
  MapR<S> gWhh(g.W_hh, G, H);
  MapRS<S> gWs(g.W_ih, G, p.Is, Eigen::OuterStride<>(I));
  for_row_blocks(G, gemm_split_rows(G, H + p.Is, TB), [&](long r0, long r1) {
    const long n = r1 - r0;
    gWhh.middleRows(r0, n).noalias() += dGH.middleCols(r0, n).transpose() * Hprev;
    add_column_sums(g.b_hh, ws.dgh.data(), TB, G, r0, r1);
    add_column_sums(g.b_ih, ws.dgi.data(), TB, G, r0, r1);
    if (p.Is > 0) gWs.middleRows(r0, n).noalias() += dGI.middleCols(r0, n).transpose() * CMapR<S>(xs, TB, p.Is);
  });
  if (p.Is > 0 && dxs) {
    MapR<S> dX(dxs, TB, p.Is);
    CMapRS<S> Ws(p.W_ih, G, p.Is, Eigen::OuterStride<>(I));
    for_row_blocks(TB, gemm_split_rows(TB, p.Is, G), [&](long r0, long r1) {
      dX.middleRows(r0, r1 - r0).noalias() += dGI.middleRows(r0, r1 - r0) * Ws;
    });
  }
  if (p.Ic > 0) {
    MapR<S> dS(ws.dsum.data(), B, G);  // sum_t dgi_t: the constant input sees every step
    dS = CMapR<S>(ws.dgi.data(), B, G);
    for (int t = 1; t < T; ++t) dS += CMapR<S>(ws.dgi.data() + static_cast<long>(t) * B * G, B, G);
    MapRS<S>(g.W_ih + p.Is, G, p.Ic, Eigen::OuterStride<>(I)).noalias() +=
        dS.transpose() * CMapR<S>(xc, B, p.Ic);
    if (dxc)
      MapR<S>(dxc, B, p.Ic).noalias() += dS * CMapRS<S>(p.W_ih + p.Is, G, p.Ic, Eigen::OuterStride<>(I));
  }
}

}  // namespace saae
