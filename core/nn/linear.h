// core/nn/linear.h: the dense layer and LeakyReLU, forward and backward.
//
// Conventions shared by all layers (llm.c style): matrices are row-major, a
// weight W is (out, in) as in PyTorch, activations are (N, features) with one
// row per sample, and backward ADDS into gradient buffers that the caller has
// zeroed, so a parameter used twice accumulates both contributions. Templated
// on the scalar so the double gradient checks run the model's own code.
#pragma once

#include <Eigen/Core>

#include "core/base/parallel.h"

namespace saae {

template <class S>
using MatR = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <class S>
using MapR = Eigen::Map<MatR<S>>;
template <class S>
using CMapR = Eigen::Map<const MatR<S>>;
// A block of columns of a row-major matrix (e.g. the [x] part of W_ih [x ; c]).
template <class S>
using MapRS = Eigen::Map<MatR<S>, 0, Eigen::OuterStride<>>;
template <class S>
using CMapRS = Eigen::Map<const MatR<S>, 0, Eigen::OuterStride<>>;
template <class S>
using MapRowV = Eigen::Map<Eigen::Matrix<S, 1, Eigen::Dynamic>>;
template <class S>
using CMapRowV = Eigen::Map<const Eigen::Matrix<S, 1, Eigen::Dynamic>>;

// out[c] += sum over rows of M[r, c] for columns [c0, c1) of a row-major
// (rows, ld) matrix. Walks rows, so the inner loop is contiguous and
// vectorises (Eigen's colwise().sum() on a row-major block strides instead).
template <class S>
void add_column_sums(S* out, const S* M, long rows, long ld, long c0, long c1) {
  for (long r = 0; r < rows; ++r) {
    const S* row = M + r * ld;
    for (long c = c0; c < c1; ++c) out[c] += row[c];
  }
}

template <class S>
struct LinearParams {
  const S* W;  // (out, in)
  const S* b;  // (out)
  int in, out;
};
template <class S>
struct LinearGrads {
  S* W;  // (out, in)
  S* b;  // (out)
};

// y (N,out) = x (N,in) W^T + b
template <class S>
void linear_forward(S* y, const S* x, const LinearParams<S>& p, long N) {
  MapR<S> Y(y, N, p.out);
  CMapR<S> X(x, N, p.in), W(p.W, p.out, p.in);
  for_row_blocks(N, gemm_split_rows(N, p.out, p.in), [&](long r0, long r1) {
    Y.middleRows(r0, r1 - r0).noalias() = X.middleRows(r0, r1 - r0) * W.transpose();
    Y.middleRows(r0, r1 - r0).rowwise() += CMapRowV<S>(p.b, p.out);
  });
}

// dx (N,in) += dy W (when dx is not null); dW += dy^T x; db += colsum(dy)
// (when g.W is not null). The cache of a linear layer is its input x.
template <class S>
void linear_backward(S* dx, const LinearGrads<S>& g, const S* dy, const S* x,
                     const LinearParams<S>& p, long N) {
  CMapR<S> dY(dy, N, p.out), W(p.W, p.out, p.in), X(x, N, p.in);
  if (dx) {
    MapR<S> dX(dx, N, p.in);
    for_row_blocks(N, gemm_split_rows(N, p.in, p.out), [&](long r0, long r1) {
      dX.middleRows(r0, r1 - r0).noalias() += dY.middleRows(r0, r1 - r0) * W;
    });
  }
  if (g.W) {
    MapR<S> dW(g.W, p.out, p.in);
    // Split over the output features: rows of dW, columns of dY.
    const long min_rows = gemm_split_rows(p.out, p.in, N) > p.out ? p.out + 1 : 8;
    for_row_blocks(p.out, min_rows, [&](long r0, long r1) {
      dW.middleRows(r0, r1 - r0).noalias() += dY.middleCols(r0, r1 - r0).transpose() * X;
      add_column_sums(g.b, dy, N, p.out, r0, r1);
    });
  }
}

// LeakyReLU with slope `a` for negative inputs, in place on n values.
template <class S>
void leaky_relu_forward(S* x, long n, S a) {
  for (long i = 0; i < n; ++i) x[i] = x[i] > 0 ? x[i] : a * x[i];
}
// d (n) *= slope at the forward output y (y > 0 exactly where its input was,
// since a > 0), as PyTorch's backward does.
template <class S>
void leaky_relu_backward(S* d, const S* y, long n, S a) {
  for (long i = 0; i < n; ++i) d[i] = y[i] > 0 ? d[i] : a * d[i];
}

}  // namespace saae
