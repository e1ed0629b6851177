// app/cli/bench/bench_peer.h: running a reference implementation (the
// PyTorch peer, three.js) from a benchmark, in the same invocation, so that a
// ratio is measured under the same load on a shared machine.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace saae::app {

// `s` in single quotes for the shell, with any single quote inside escaped.
std::string shell_quote(const std::string& s);

// Runs the shell command `cmd` (stderr joined to stdout) and returns its last
// output line that starts with '{', parsed as JSON. Throws saae::Error with
// the command and its output if it fails or prints no such line.
nlohmann::json run_peer_command(const std::string& cmd);

}  // namespace saae::app
