#include "app/commands.h"

#include <array>

namespace saae::app {

// Function-local constant tables: no registration through static
// initialisers, so the order here is the order `saae --help` lists.
std::span<const Command> commands() {
  static constexpr std::array<Command, 4> table{{
      {"info", "Describe a BVH file (joints, frames, rate; --json)", cmd_info},
      {"convert", "Convert a BVH file to the conventional layout (--fps resamples)", cmd_convert},
      {"experiment", "Reproduce the SAAE paper's comparison (experiment paper --data DIR --out DIR)", cmd_experiment},
      {"bench", "Benchmarks (saae bench --help lists them)", cmd_bench},
  }};
  return table;
}

std::span<const Command> benchmarks() {
  static constexpr std::array<Command, 2> table{{
      {"io", "BVH parse speed over a folder (--data DIR)", cmd_bench_io},
      {"parzen", "Parzen log-likelihood, 10,000 x 10,000 windows of 64 x 136", cmd_bench_parzen},
  }};
  return table;
}

}  // namespace saae::app
