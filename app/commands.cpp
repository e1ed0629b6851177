#include "app/commands.h"

#include <array>
#include <cstdio>

namespace saae::app {

#if !SAAE_HAVE_RENDER
// Built with SAAE_BUILD_STUDIO=OFF: the commands that draw exist (so --help
// lists them) but explain why they cannot run.
int cmd_render(int, char**) {
  std::fprintf(stderr, "saae render: this saae was built without the renderer (SAAE_BUILD_STUDIO=OFF)\n");
  return 1;
}
int cmd_bench_render(int, char**) {
  std::fprintf(stderr, "saae bench render: this saae was built without the renderer (SAAE_BUILD_STUDIO=OFF)\n");
  return 1;
}
#endif

// Function-local constant tables: no registration through static
// initialisers, so the order here is the order `saae --help` lists.
std::span<const Command> commands() {
  static constexpr std::array<Command, 4> table{{
      {"info", "Describe a BVH file (joints, frames, rate; --json)", cmd_info},
      {"convert", "Convert a BVH file to the conventional layout (--fps resamples)", cmd_convert},
      {"render", "Render a BVH frame or a contact sheet of the clip to PNG (headless)", cmd_render},
      {"bench", "Benchmarks (saae bench --help lists them)", cmd_bench},
  }};
  return table;
}

std::span<const Command> benchmarks() {
  static constexpr std::array<Command, 2> table{{
      {"io", "BVH parse speed over a folder (--data DIR)", cmd_bench_io},
      {"render", "Renderer ms per frame, headless (demo walk or IN.bvh; --size 512x512 --frames N)", cmd_bench_render},
  }};
  return table;
}

}  // namespace saae::app
