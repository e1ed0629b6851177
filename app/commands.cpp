#include "app/commands.h"

#include <array>

namespace saae::app {

// Function-local constant tables: no registration through static
// initialisers, so the order here is the order `saae --help` lists.
std::span<const Command> commands() {
  static constexpr std::array<Command, 7> table{{
      {"info", "Describe a BVH or glTF file (joints, frames, rate; --json)", cmd_info},
      {"convert", "Convert BVH <-> glTF (.glb/.gltf) or BVH to the conventional layout (--fps)", cmd_convert},
      {"train", "Train a model on a dataset folder or the demo corpus (--out MODEL.safetensors)", cmd_train},
      {"generate", "Generate a BVH clip for an activity and emotion from a model", cmd_generate},
      {"restyle", "Restyle a BVH clip to another emotion or activity with a model", cmd_restyle},
      {"encode", "Print the latent codes of a BVH clip (one per window; --json)", cmd_encode},
      {"bench", "Benchmarks (saae bench --help lists them)", cmd_bench},
  }};
  return table;
}

std::span<const Command> benchmarks() {
  static constexpr std::array<Command, 2> table{{
      {"io", "BVH parse speed over a folder (--data DIR)", cmd_bench_io},
      {"gltf", "glTF export and import speed, in memory (--data DIR or a synthetic clip)", cmd_bench_gltf},
  }};
  return table;
}

}  // namespace saae::app
