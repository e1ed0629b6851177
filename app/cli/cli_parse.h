// app/cli/cli_parse.h: how every `saae` command parses its arguments.
//
// CLI11 reports --help and usage errors by exception; every command turns
// them into the same exit codes (0 after --help, 2 on a usage error), so
// the rule lives here once.
#pragma once

#include <CLI/CLI.hpp>

namespace saae::app {

// Parses argv into `cli`. Returns -1 when the command should go on, or the
// exit code to return at once: 0 after --help (or --version), 2 after a
// usage error, which CLI11 has already printed.
inline int parse_or_exit(CLI::App& cli, int argc, char** argv) {
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? 0 : 2;
  }
  return -1;
}

}  // namespace saae::app
