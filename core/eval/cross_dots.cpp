#include "core/eval/cross_dots.h"

#include <Eigen/Core>
#include <algorithm>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

namespace saae {

#if defined(__AVX2__) && defined(__FMA__)

namespace {

constexpr long kMr = 6;    // rows of A per register tile
constexpr long kNr = 16;   // rows of B per register tile (two 8-float registers)
constexpr long kKc = 256;  // depth per packed chunk: a B panel (16 KB) stays in L1

// The 6 x 16 tile at c (row stride ldc) continues its sums over kc more
// depth values from the packed panels a (kc x 6) and b (kc x 16); `first`
// starts the sums at zero. Twelve accumulators, two B loads and six
// broadcasts per depth value keep both FMA pipes busy.
void tile_6x16(long kc, const float* __restrict a, const float* __restrict b, float* c, long ldc,
               bool first) {
  __m256 acc[kMr][2];
  for (long i = 0; i < kMr; ++i) {
    acc[i][0] = first ? _mm256_setzero_ps() : _mm256_loadu_ps(c + i * ldc);
    acc[i][1] = first ? _mm256_setzero_ps() : _mm256_loadu_ps(c + i * ldc + 8);
  }
  for (long k = 0; k < kc; ++k) {
    const __m256 b0 = _mm256_loadu_ps(b), b1 = _mm256_loadu_ps(b + 8);
    for (long i = 0; i < kMr; ++i) {
      const __m256 x = _mm256_broadcast_ss(a + i);
      acc[i][0] = _mm256_fmadd_ps(x, b0, acc[i][0]);
      acc[i][1] = _mm256_fmadd_ps(x, b1, acc[i][1]);
    }
    a += kMr;
    b += kNr;
  }
  for (long i = 0; i < kMr; ++i) {
    _mm256_storeu_ps(c + i * ldc, acc[i][0]);
    _mm256_storeu_ps(c + i * ldc + 8, acc[i][1]);
  }
}

// Packs rows [0, rows) of the depth chunk [p0, p0 + kc) of M (row stride ld)
// in panels of `width` rows, depth-major inside a panel; rows past the end
// of the last panel are zeros.
void pack_panels(const float* M, long ld, long rows, long p0, long kc, long width, float* out) {
  for (long r0 = 0; r0 < rows; r0 += width) {
    float* panel = out + r0 * kc;
    const long w = std::min(width, rows - r0);
    for (long r = 0; r < w; ++r) {
      const float* src = M + (r0 + r) * ld + p0;
      for (long k = 0; k < kc; ++k) panel[k * width + r] = src[k];
    }
    for (long r = w; r < width; ++r)
      for (long k = 0; k < kc; ++k) panel[k * width + r] = 0.0f;
  }
}

// Every depth chunk of M's rows in panels of `width` rows; chunk p0's
// panels start at rows_padded * p0, as every chunk before it is kKc deep.
void pack_all(const float* M, long ld, long rows, long d, long width, PackedRows& out) {
  out.rows = M;
  out.ld = ld;
  out.m = rows;
  out.d = d;
  const long padded = (rows + width - 1) / width * width;
  out.panels.resize(static_cast<std::size_t>(std::max(0L, padded * d)));
  for (long p0 = 0; p0 < d && rows > 0; p0 += kKc)
    pack_panels(M, ld, rows, p0, std::min(kKc, d - p0), width, out.panels.data() + padded * p0);
}

// The product over one depth chunk of kc values from A's panels (mp rows
// padded) and B's (np padded), onto C; `first` starts the sums.
void chunk_product(const float* a_chunk, const float* b_chunk, long m, long n, long kc, bool first, float* C,
                   long ldc) {
  for (long j = 0; j < n; j += kNr) {
    const float* bp = b_chunk + j * kc;
    for (long i = 0; i < m; i += kMr) {
      const float* ap = a_chunk + i * kc;
      if (i + kMr <= m && j + kNr <= n) {
        tile_6x16(kc, ap, bp, C + i * ldc + j, ldc, first);
        continue;
      }
      // An edge tile runs in a full local tile holding the valid part of
      // C, so its sums continue in the same order as the inner tiles'.
      float edge[kMr * kNr] = {};
      const long mi = std::min(kMr, m - i), nj = std::min(kNr, n - j);
      if (!first)
        for (long r = 0; r < mi; ++r) std::copy_n(C + (i + r) * ldc + j, nj, edge + r * kNr);
      tile_6x16(kc, ap, bp, edge, kNr, first);
      for (long r = 0; r < mi; ++r) std::copy_n(edge + r * kNr, nj, C + (i + r) * ldc + j);
    }
  }
}

bool zero_depth(long m, long n, long d, float* C, long ldc) {
  if (m <= 0 || n <= 0) return true;
  if (d > 0) return false;
  for (long i = 0; i < m; ++i) std::fill_n(C + i * ldc, n, 0.0f);
  return true;
}

}  // namespace

void pack_rows(const float* A, long lda, long m, long d, PackedRows& out) {
  pack_all(A, lda, m, d, kMr, out);
}

void pack_rows_b(const float* B, long ldb, long n, long d, PackedRows& out) {
  pack_all(B, ldb, n, d, kNr, out);
}

void cross_dots(const PackedRows& A, const float* B, long ldb, float* C, long ldc, long n,
                CrossDotsScratch& scratch) {
  const long m = A.m, d = A.d;
  if (zero_depth(m, n, d, C, ldc)) return;
  const long mp = (m + kMr - 1) / kMr * kMr, np = (n + kNr - 1) / kNr * kNr;
  scratch.b.resize(static_cast<std::size_t>(np * kKc));
  for (long p0 = 0; p0 < d; p0 += kKc) {
    const long kc = std::min(kKc, d - p0);
    pack_panels(B, ldb, n, p0, kc, kNr, scratch.b.data());
    chunk_product(A.panels.data() + mp * p0, scratch.b.data(), m, n, kc, p0 == 0, C, ldc);
  }
}

void cross_dots(const PackedRows& A, const PackedRows& B, float* C, long ldc) {
  const long m = A.m, n = B.m, d = A.d;
  if (zero_depth(m, n, d, C, ldc)) return;
  const long mp = (m + kMr - 1) / kMr * kMr, np = (n + kNr - 1) / kNr * kNr;
  for (long p0 = 0; p0 < d; p0 += kKc)
    chunk_product(A.panels.data() + mp * p0, B.panels.data() + np * p0, m, n, std::min(kKc, d - p0), p0 == 0,
                  C, ldc);
}

void cross_dots(const float* A, long lda, const float* B, long ldb, float* C, long ldc, long m,
                long n, long d, CrossDotsScratch& scratch) {
  PackedRows packed;
  packed.panels = std::move(scratch.a);  // reuse the scratch's allocation
  pack_rows(A, lda, m, d, packed);
  cross_dots(packed, B, ldb, C, ldc, n, scratch);
  scratch.a = std::move(packed.panels);
}

#else

// Without the register tile nothing is packed: a PackedRows is where its rows are.
void pack_rows(const float* A, long lda, long m, long d, PackedRows& out) {
  out.rows = A;
  out.ld = lda;
  out.m = m;
  out.d = d;
}

void pack_rows_b(const float* B, long ldb, long n, long d, PackedRows& out) {
  pack_rows(B, ldb, n, d, out);
}

void cross_dots(const float* A, long lda, const float* B, long ldb, float* C, long ldc, long m,
                long n, long d, CrossDotsScratch&);

void cross_dots(const PackedRows& A, const float* B, long ldb, float* C, long ldc, long n,
                CrossDotsScratch& scratch) {
  cross_dots(A.rows, A.ld, B, ldb, C, ldc, A.m, n, A.d, scratch);
}

void cross_dots(const PackedRows& A, const PackedRows& B, float* C, long ldc) {
  CrossDotsScratch unused;
  cross_dots(A.rows, A.ld, B.rows, B.ld, C, ldc, A.m, B.m, A.d, unused);
}

void cross_dots(const float* A, long lda, const float* B, long ldb, float* C, long ldc, long m,
                long n, long d, CrossDotsScratch&) {
  using Rows = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using CRows = Eigen::Map<const Rows, 0, Eigen::OuterStride<> >;
  Eigen::Map<Rows, 0, Eigen::OuterStride<> > out(C, m, n, Eigen::OuterStride<>(ldc));
  out.noalias() = CRows(A, m, d, Eigen::OuterStride<>(lda)) *
                  CRows(B, n, d, Eigen::OuterStride<>(ldb)).transpose();
}

#endif

}  // namespace saae
