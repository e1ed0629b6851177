// app/cli/saae_main.cpp: entry point of the `saae` command line. It only
// dispatches to a subcommand; every command lives in its own app/cmd_*.cpp.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string_view>

#include "app/cli/commands.h"

namespace {

void print_usage(FILE* out) {
  std::fprintf(out,
               "saae: SAAE Studio command line (sequential adversarial autoencoders for mocap)\n\n"
               "Usage: saae COMMAND [OPTIONS]   (saae COMMAND --help for its options)\n\nCommands:\n");
  for (const auto& c : saae::app::commands())
    std::fprintf(out, "  %-12.*s %.*s\n", static_cast<int>(c.name.size()), c.name.data(),
                 static_cast<int>(c.summary.size()), c.summary.data());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(stderr);
    return 2;
  }
  const std::string_view name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(stdout);
    return 0;
  }
  for (const auto& c : saae::app::commands()) {
    if (c.name == name) {
      try {
        return c.run(argc - 1, argv + 1);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "saae %s: error: %s\n", argv[1], e.what());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "saae: unknown command '%s'\n\n", argv[1]);
  print_usage(stderr);
  return 2;
}
