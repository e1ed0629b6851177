// saae demo-corpus OUT_DIR: write the built-in procedural corpus as BVH
// files and a labels.csv, so that it can be opened by any tool (and loaded
// back with `saae dataset OUT_DIR`).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/data/demo_corpus.h"
#include "core/base/error.h"

namespace saae::app {

int cmd_demo_corpus(int argc, char** argv) {
  CLI::App cli{"Write the built-in demo corpus (6 activities x 6 emotions, procedural) as BVH + labels.csv."};
  cli.name("saae demo-corpus");
  std::string dir;
  DemoCorpusOptions options;
  cli.add_option("OUT_DIR", dir, "Folder to write (created if needed)")->required();
  cli.add_option("--seed", options.seed, "Seed of the corpus (the studio's built-in corpus is seed 1)");
  cli.add_option("--takes", options.takes, "Takes per activity and emotion")->check(CLI::Range(1, 100));
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    const int n = save_demo_corpus(dir, options);
    std::printf("wrote %d clips and labels.csv to %s (seed %llu)\n", n, dir.c_str(),
                static_cast<unsigned long long>(options.seed));
  } catch (const Error& e) {
    std::fprintf(stderr, "saae demo-corpus: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace saae::app
