// core/eval/cross_dots.h: the dot products of every row of one matrix with
// every row of another, C = A B^T in float: the inner loop of the Parzen
// estimate.
//
// Both operands are row-major with the shared dimension contiguous, as the
// windows are stored, and the products are large (the Parzen benchmark's
// 10,000 x 10,000 x 8,704 is 1.7 TFLOP), so this is a blocked GEMM: depth
// chunks of 256 values, A packed in panels of 6 rows and B in panels of
// 16 rows, and a 6 x 16 register tile of fused multiply-adds when the build
// targets AVX2 and FMA (measured 15-20% faster than Eigen's GEMM on the same
// blocks, whose packing is generic). Other targets use Eigen's product.
#pragma once

#include <vector>

namespace saae {

// Packing buffers, kept by the caller so that a loop over blocks allocates
// once per thread.
struct CrossDotsScratch {
  std::vector<float> a, b;
};

// A's rows packed once, every depth chunk of them, for several products
// with different B: the Parzen estimate multiplies each block of test rows
// with every block of generated rows, and packing took a quarter of the
// time of a 256 x 256 x 8,704 product when both sides were packed per call.
// Holds a pointer to A, which must outlive it.
struct PackedRows {
  const float* rows = nullptr;
  long ld = 0, m = 0, d = 0;
  std::vector<float> panels;
};
void pack_rows(const float* A, long lda, long m, long d, PackedRows& out);
// The same for the second operand, B, when it too is used several times.
void pack_rows_b(const float* B, long ldb, long n, long d, PackedRows& out);

// C (m, n) with row stride ldc = A (m, d) with row stride lda times the
// transpose of B (n, d) with row stride ldb. C is overwritten. Each C(i, j)
// is accumulated in float in the same order whatever m, n and the position
// of the block, so results do not depend on how a caller splits its rows.
void cross_dots(const float* A, long lda, const float* B, long ldb, float* C, long ldc, long m,
                long n, long d, CrossDotsScratch& scratch);
// The same with A packed by pack_rows (m and d are its own): the same sums
// in the same order.
void cross_dots(const PackedRows& A, const float* B, long ldb, float* C, long ldc, long n,
                CrossDotsScratch& scratch);
// And with both packed (A by pack_rows, B by pack_rows_b, of the same depth).
void cross_dots(const PackedRows& A, const PackedRows& B, float* C, long ldc);

}  // namespace saae
