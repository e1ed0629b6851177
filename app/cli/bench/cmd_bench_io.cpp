// saae bench io --data DIR: BVH parsing speed. Every .bvh under DIR is read
// into memory first; the parse of those buffers is timed on its own (the
// figure the parser is judged by) and read + parse is reported beside it.
// --peer also times three.js's BVHLoader on the same files in the same
// command (tools/node/bvh-bench.mjs under Node), the reference a web viewer
// would use, and reports the ratio.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli/bench/bench_peer.h"
#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/formats/bvh.h"

namespace saae::app {

namespace {

std::string default_node_tools() {
#ifdef SAAE_NODE_TOOLS_DIR
  return SAAE_NODE_TOOLS_DIR;
#else
  return "";
#endif
}

}  // namespace

int cmd_bench_io(int argc, char** argv) {
  CLI::App cli{"Time BVH parsing of every .bvh under a folder (from memory buffers)."};
  cli.name("saae bench io");
  std::string dir;
  bool json = false, peer = false;
  int repeat = 3;
  std::string node_tools = default_node_tools();
  cli.add_option("--data", dir, "Folder searched recursively for .bvh files")->required();
  cli.add_flag("--json", json, "Print the figures as JSON");
  cli.add_option("--repeat", repeat, "Parse every buffer this many times; the fastest pass counts")
      ->check(CLI::Range(1, 1000));
  cli.add_flag("--peer", peer,
               "Also time three.js's BVHLoader (Node) on the same files, same repeats");
  cli.add_option("--node-tools", node_tools,
                 "Folder of bvh-bench.mjs with three.js in node_modules");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  using clock = std::chrono::steady_clock;
  auto seconds = [](clock::time_point a, clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  std::vector<std::string> paths;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    std::fprintf(stderr, "saae bench io: error: %s is not a folder\n", dir.c_str());
    return 1;
  }
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec))
    if (it->is_regular_file() && it->path().extension() == ".bvh") paths.push_back(it->path().string());
  std::sort(paths.begin(), paths.end());
  if (paths.empty()) {
    std::fprintf(stderr, "saae bench io: error: no .bvh files under %s\n", dir.c_str());
    return 1;
  }
  std::vector<std::string> buffers;
  size_t bytes = 0;
  long long frames = 0;
  double read_s = 0, best_parse = 1e300, first_parse = 0;
  try {
    const auto t0 = clock::now();
    for (const auto& p : paths) {
      buffers.push_back(read_file(p));
      bytes += buffers.back().size();
    }
    read_s = seconds(t0, clock::now());
    for (int rep = 0; rep < repeat; ++rep) {
      long long n = 0;
      const auto t1 = clock::now();
      for (size_t i = 0; i < buffers.size(); ++i) n += parse_bvh(buffers[i], paths[i]).motion.frames;
      const double s = seconds(t1, clock::now());
      if (rep == 0) first_parse = s;
      best_parse = std::min(best_parse, s);
      frames = n;
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "saae bench io: error: %s\n", e.what());
    return 1;
  }
  const double mb = static_cast<double>(bytes) / 1e6;
  const double read_parse = read_s + first_parse;
  nlohmann::json ref;
  if (peer) {
    try {
      const std::string script = (std::filesystem::path(node_tools) / "bvh-bench.mjs").string();
      if (!std::filesystem::exists(script))
        throw Error("'" + script + "' not found (pass --node-tools DIR)");
      ref = run_peer_command("node " + shell_quote(script) + " " + shell_quote(dir) + " --repeat " +
                             std::to_string(repeat));
      if (ref["bytes"].get<std::size_t>() != bytes)
        throw Error("three.js read " + std::to_string(ref["bytes"].get<std::size_t>()) +
                    " bytes, saae " + std::to_string(bytes) + ": not the same files");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "saae bench io: error: %s\n", e.what());
      return 1;
    }
  }
  if (json) {
    nlohmann::json j;
    j["files"] = paths.size();
    j["bytes"] = bytes;
    j["frames"] = frames;
    j["repeat"] = repeat;
    j["seconds"] = best_parse;
    j["mb_per_s"] = mb / best_parse;
    j["read_seconds"] = read_s;
    j["read_parse_seconds"] = read_parse;
    j["read_parse_mb_per_s"] = mb / read_parse;
    if (peer) {
      j["peer_seconds"] = ref["seconds"];
      j["peer_mb_per_s"] = ref["mb_per_s"];
      j["speedup"] = ref["seconds"].get<double>() / best_parse;
    }
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%zu files, %.1f MB, %lld frames\n", paths.size(), mb, frames);
    std::printf("parse: %.3f s (best of %d), %.1f MB/s\n", best_parse, repeat, mb / best_parse);
    std::printf("read + parse: %.3f s, %.1f MB/s\n", read_parse, mb / read_parse);
    if (peer)
      std::printf("three.js BVHLoader: %.3f s (best of %d), %.1f MB/s; saae is %.2fx faster\n",
                  ref["seconds"].get<double>(), repeat, ref["mb_per_s"].get<double>(),
                  ref["seconds"].get<double>() / best_parse);
  }
  return 0;
}

}  // namespace saae::app
