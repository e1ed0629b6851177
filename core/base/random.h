// core/base/random.h: the random draws that must give the same result on every
// standard library, for splits and corpora that a seed reproduces anywhere.
//
// std::uniform_int_distribution and std::shuffle are free to differ between
// libraries; these use only mt19937_64's raw output, whose sequence the
// standard fixes.
#pragma once

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace saae {

// A number in [0, n), n > 0: rejection sampling, unbiased and identical on
// every standard library.
inline std::uint64_t uniform_below(std::mt19937_64& g, std::uint64_t n) {
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
  std::uint64_t x;
  do x = g();
  while (x >= limit);
  return x % n;
}

// Fisher-Yates with uniform_below.
template <class T>
void shuffle_portable(std::vector<T>& v, std::mt19937_64& g) {
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[uniform_below(g, i)]);
}

}  // namespace saae
