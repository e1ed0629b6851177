// saae bench train / decode: exit codes and the JSON they print (tiny sizes,
// so the test takes well under a second; the figures themselves are not
// asserted, since speed is measured by running the benchmark, not in tests).
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "tests/test_paths.h"

namespace {
int run(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return saae::app::cmd_bench(static_cast<int>(args.size()), argv.data());
}

// Runs the benchmark with stdout redirected to a file and returns its last line.
std::string run_capture(std::vector<std::string> args, int& rc) {
  const auto path = saae::test::scratch_dir("bench_model") / "out.txt";
  std::fflush(stdout);
  const int saved = dup(STDOUT_FILENO);  // restore the real stdout afterwards
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  REQUIRE(saved >= 0);
  REQUIRE(fd >= 0);
  dup2(fd, STDOUT_FILENO);
  close(fd);
  rc = run(std::move(args));
  std::fflush(stdout);
  dup2(saved, STDOUT_FILENO);
  close(saved);
  FILE* f = std::fopen(path.c_str(), "r");
  REQUIRE(f != nullptr);
  std::string last, line;
  for (int ch; (ch = std::fgetc(f)) != EOF;) {
    if (ch == '\n') {
      if (!line.empty()) last = line;
      line.clear();
    } else {
      line += static_cast<char>(ch);
    }
  }
  std::fclose(f);
  return last;
}
}  // namespace

TEST_CASE("saae bench train reports a step time as JSON", "[cli][bench]") {
  int rc = -1;
  const std::string out =
      run_capture({"bench", "train", "--config", "tiny", "--steps", "3", "--warmup", "1", "--threads", "1", "--json"}, rc);
  REQUIRE(rc == 0);
  const auto j = nlohmann::json::parse(out);
  CHECK(j["ms_per_step"].get<double>() > 0);
  CHECK(j["steps"] == 3);
  CHECK(j["threads"] == 1);
  CHECK(j["flops_per_step"].get<double>() > 0);
  CHECK(std::isfinite(j["L_rec"].get<double>()));
}

TEST_CASE("saae bench train and decode reject bad options", "[cli][bench]") {
  CHECK(run({"bench", "train", "--config", "huge"}) == 2);
  CHECK(run({"bench", "train", "--steps", "0"}) == 2);
  CHECK(run({"bench", "decode", "--reps", "x"}) == 2);
  CHECK(run({"bench", "train", "--help"}) == 0);
  // A missing peer script is bad input: exit 1 with a message, not a crash.
  CHECK(run({"bench", "train", "--config", "tiny", "--steps", "1", "--warmup", "0", "--threads", "1", "--peer",
             "--peer-script", "/nonexistent/torch_saae.py"}) == 1);
}
