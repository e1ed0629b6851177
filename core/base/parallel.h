// core/base/parallel.h: the model's thread count and its one parallel pattern.
//
// All the model's parallelism is one pattern: split independent rows into one
// contiguous block per thread and let each thread run serial Eigen code on its
// block. The recurrences cannot be split over time, but the rows of a batch
// are, so each thread runs the whole recurrence for its rows and its small
// per-step products stay in its own core's cache; a large product is split
// over the rows of its result. Eigen's own GEMM threads are left off
// (set_threads keeps Eigen at 1): they synchronise by spinning inside every
// product, which on a shared, oversubscribed 2-core machine made a step 4x
// slower instead of 2x faster. With static blocks, the only synchronisation
// is the join at the end of each block loop, and a run is reproducible for a
// given thread count.
#pragma once

#include <omp.h>

#include <algorithm>

namespace saae {

// Runs f(b0, b1) on contiguous row blocks covering [0, B), one per thread
// (omp_get_max_threads(), set by set_threads), with at least `min_rows` rows
// per block; serially when already inside a parallel region.
template <class F>
void for_row_blocks(long B, long min_rows, F&& f) {
  int nt = static_cast<int>(std::min<long>(omp_get_max_threads(), B / std::max(1L, min_rows)));
  if (omp_in_parallel()) nt = 1;
  if (nt <= 1) {
    f(0, B);
    return;
  }
#pragma omp parallel num_threads(nt)
  {
    const int k = omp_get_thread_num();
    f(B * k / nt, B * (k + 1) / nt);
  }
}

}  // namespace saae

namespace saae {

// Rows of a product's result per thread below which splitting it does not pay.
inline constexpr long gemm_min_rows = 32;
// Multiply-adds below which a product runs on one thread: starting and
// joining a team costs microseconds on an idle machine but a scheduler time
// slice (milliseconds) on a loaded one, so only large products are split
// (decoding one clip stays serial: 30 ms instead of 0.5 ms otherwise).
inline constexpr double gemm_min_split_madds = 16e6;

// The row granularity for splitting a product of rows x cols x depth: all the
// rows (no split) when it is too small to pay for the threads.
inline long gemm_split_rows(long rows, long cols, long depth) {
  return static_cast<double>(rows) * cols * depth < gemm_min_split_madds ? rows + 1 : gemm_min_rows;
}

}  // namespace saae
