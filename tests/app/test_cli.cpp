#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "app/cli/commands.h"

namespace {
int run(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return saae::app::cmd_bench(static_cast<int>(args.size()), argv.data());
}
}  // namespace

TEST_CASE("saae bench rejects an unknown benchmark with a usage error", "[cli]") {
  CHECK(run({"bench", "no-such-benchmark"}) == 2);
  CHECK(run({"bench", "--help"}) == 0);
}
