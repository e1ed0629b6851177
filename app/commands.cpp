#include "app/commands.h"

#include <array>

namespace saae::app {

// Function-local constant tables: no registration through static
// initialisers, so the order here is the order `saae --help` lists.
std::span<const Command> commands() {
  static constexpr std::array<Command, 3> table{{
      {"info", "Describe a BVH or glTF file (joints, frames, rate; --json)", cmd_info},
      {"convert", "Convert BVH <-> glTF (.glb/.gltf) or BVH to the conventional layout (--fps)", cmd_convert},
      {"bench", "Benchmarks (saae bench --help lists them)", cmd_bench},
  }};
  return table;
}

std::span<const Command> benchmarks() {
  static constexpr std::array<Command, 4> table{{
      {"io", "BVH parse speed over a folder (--data DIR)", cmd_bench_io},
      {"gltf", "glTF export and import speed, in memory (--data DIR or a synthetic clip)", cmd_bench_gltf},
      {"train", "SAAE training step speed, optionally against the PyTorch peer (--peer)", cmd_bench_train},
      {"decode", "SAAE decoding speed for one clip and a batch (--peer)", cmd_bench_decode},
  }};
  return table;
}

}  // namespace saae::app
