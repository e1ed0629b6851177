// app/cli/bench/bench_stats.h: the statistic the benchmarks report, the
// median of repeated timings (robust to the odd slow run on a shared machine).
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace saae::app {

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace saae::app
