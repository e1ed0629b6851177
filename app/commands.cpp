#include "app/commands.h"

#include <array>

namespace saae::app {

// Function-local constant tables: no registration through static
// initialisers, so the order here is the order `saae --help` lists.
std::span<const Command> commands() {
  static constexpr std::array<Command, 1> table{{
      {"bench", "Benchmarks (saae bench --help lists them)", cmd_bench},
  }};
  return table;
}

std::span<const Command> benchmarks() {
  static constexpr std::array<Command, 0> table{};
  return table;
}

}  // namespace saae::app
