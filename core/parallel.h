// core/parallel.h: the model's thread count and its one parallel pattern.
//
// Two kinds of parallelism serve the model. Large products (the batched input
// projections and weight gradients over all T*B rows) use Eigen's own OpenMP
// GEMM. The recurrences cannot be split over time, but the rows of a batch are
// independent, so each thread runs the whole recurrence for a contiguous
// block of rows (`for_row_blocks`); its small per-step products then stay in
// its own core's cache instead of being split, and synchronised, 64 times.
#pragma once

#include <omp.h>

#include <Eigen/Core>
#include <algorithm>

namespace saae {

// Runs f(b0, b1) on contiguous row blocks covering [0, B), one per thread,
// with at least `min_rows` rows per block. Eigen does not start threads of
// its own inside an OpenMP parallel region, so products in f run serially.
template <class F>
void for_row_blocks(int B, int min_rows, F&& f) {
  int nt = std::min(Eigen::nbThreads(), B / std::max(1, min_rows));
  if (nt <= 1) {
    f(0, B);
    return;
  }
#pragma omp parallel num_threads(nt)
  {
    const int k = omp_get_thread_num();
    f(static_cast<int>(static_cast<long>(B) * k / nt), static_cast<int>(static_cast<long>(B) * (k + 1) / nt));
  }
}

}  // namespace saae
