// saae bench WHAT ...: dispatches to one benchmark of the table in commands.cpp.
#include <cstdio>
#include <string_view>

#include "app/cli/commands.h"

namespace saae::app {

int cmd_bench(int argc, char** argv) {
  auto usage = [](FILE* out) {
    std::fprintf(out, "Usage: saae bench WHAT [OPTIONS]   (saae bench WHAT --help)\n\nBenchmarks:\n");
    for (const auto& b : benchmarks())
      std::fprintf(out, "  %-8.*s %.*s\n", static_cast<int>(b.name.size()), b.name.data(),
                   static_cast<int>(b.summary.size()), b.summary.data());
  };
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string_view what = argv[1];
  if (what == "--help" || what == "-h") {
    usage(stdout);
    return 0;
  }
  for (const auto& b : benchmarks())
    if (b.name == what) return b.run(argc - 1, argv + 1);
  std::fprintf(stderr, "saae bench: unknown benchmark '%s'\n", argv[1]);
  usage(stderr);
  return 2;
}

}  // namespace saae::app
