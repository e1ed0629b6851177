// core/base/parallel_for.h: a parallel loop over independent items that reports the
// failure of the first failing item.
//
// OpenMP regions must not let exceptions escape, so each item's error is
// caught and kept; after the loop the error of the smallest failing index is
// rethrown, so the message a user sees does not depend on thread timing.
#pragma once

#include <omp.h>

#include <exception>
#include <string>
#include <vector>

#include "core/base/error.h"

namespace saae {

// Runs body(i) for every i in [0, n), on `threads` threads (0: OpenMP's
// default). Throws saae::Error with the message of the first failing item.
template <class F>
void parallel_for(int n, int threads, F&& body) {
  std::vector<std::string> errors(n);
  std::vector<char> failed(n, 0);
  const int nt = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt) if (n > 1)
  for (int i = 0; i < n; ++i) {
    try {
      body(i);
    } catch (const std::exception& e) {
      errors[i] = e.what();
      failed[i] = 1;
    }
  }
  for (int i = 0; i < n; ++i)
    if (failed[i]) throw Error(errors[i]);
}

}  // namespace saae
