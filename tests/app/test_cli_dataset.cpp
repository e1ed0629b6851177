// saae dataset, saae demo-corpus and saae bench dataset, run in-process
// with their stdout and stderr captured.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>
#include <vector>

#include "app/cli/commands.h"
#include "core/base/atomic_file.h"
#include "core/data/demo_corpus.h"
#include "tests/app/run_command.h"
#include "tests/test_paths.h"

namespace {

using Output = saae::test::Run;
inline Output run_command(saae::app::CommandFn fn, std::vector<std::string> args, const std::filesystem::path& dir) {
  return saae::test::run(fn, std::move(args), dir);
}

}  // namespace

TEST_CASE("saae dataset demo describes the built-in corpus", "[cli][dataset]") {
  const auto dir = saae::test::scratch_dir("cli-dataset-demo");
  const Output j = run_command(saae::app::cmd_dataset, {"dataset", "demo", "--json"}, dir);
  REQUIRE(j.code == 0);
  const auto v = nlohmann::json::parse(j.out);
  CHECK(v["clips"] == 108);
  CHECK(v["frames"] == saae::make_demo_corpus().total_frames());
  CHECK(v["joints"] == 21);
  CHECK(v["fps"].get<double>() == Approx(30));
  CHECK(v["activities"].size() == 6);
  CHECK(v["emotions"][2] == "sad");
  REQUIRE(v["table"].size() == 6);
  for (const auto& row : v["table"]) CHECK(row == nlohmann::json({3, 3, 3, 3, 3, 3}));
  const Output t = run_command(saae::app::cmd_dataset, {"dataset", "demo"}, dir);
  CHECK(t.code == 0);
  CHECK_THAT(t.out, Catch::Contains("clips: 108") && Catch::Contains("walk") && Catch::Contains("tired"));
  const Output slow = run_command(saae::app::cmd_dataset, {"dataset", "demo", "--json", "--fps", "15"}, dir);
  REQUIRE(slow.code == 0);
  CHECK(nlohmann::json::parse(slow.out)["fps"].get<double>() == Approx(15));
}

TEST_CASE("saae demo-corpus writes a folder that saae dataset reads back", "[cli][dataset]") {
  const auto dir = saae::test::scratch_dir("cli-demo-corpus");
  const std::string out = (dir / "corpus").string();
  const Output w = run_command(saae::app::cmd_demo_corpus, {"demo-corpus", out, "--seed", "3", "--takes", "1"}, dir);
  REQUIRE(w.code == 0);
  CHECK_THAT(w.out, Catch::Contains("36 clips"));
  CHECK(std::filesystem::exists(dir / "corpus" / "labels.csv"));
  const Output r = run_command(saae::app::cmd_dataset, {"dataset", out, "--json"}, dir);
  REQUIRE(r.code == 0);
  const auto v = nlohmann::json::parse(r.out);
  CHECK(v["layout"] == "labels.csv");
  CHECK(v["clips"] == 36);
  CHECK(v["frames"] == saae::make_demo_corpus({.seed = 3, .takes = 1}).total_frames());
  CHECK(v["activities"] == nlohmann::json(saae::demo_activities()));
}

TEST_CASE("saae dataset and demo-corpus report bad input and usage errors", "[cli][dataset]") {
  const auto dir = saae::test::scratch_dir("cli-dataset-errors");
  const Output missing = run_command(saae::app::cmd_dataset, {"dataset", (dir / "nope").string()}, dir);
  CHECK(missing.code == 1);
  CHECK_THAT(missing.err, Catch::Contains("nope") && Catch::Contains("not a folder"));
  CHECK(run_command(saae::app::cmd_dataset, {"dataset"}, dir).code == 2);
  CHECK(run_command(saae::app::cmd_dataset, {"dataset", "demo", "--fps", "-3"}, dir).code == 2);
  CHECK(run_command(saae::app::cmd_dataset, {"dataset", "--help"}, dir).code == 0);
  // A plain file where the folder should go.
  saae::write_file_atomic((dir / "file").string(), "x");
  const Output blocked = run_command(saae::app::cmd_demo_corpus, {"demo-corpus", (dir / "file").string()}, dir);
  CHECK(blocked.code == 1);
  CHECK_THAT(blocked.err, Catch::Contains("file"));
  CHECK(run_command(saae::app::cmd_demo_corpus, {"demo-corpus"}, dir).code == 2);
}

TEST_CASE("saae bench dataset reports load time and memory", "[cli][bench]") {
  const auto dir = saae::test::scratch_dir("cli-bench-dataset");
  const Output b = run_command(saae::app::cmd_bench, {"bench", "dataset", "--data", "demo", "--json"}, dir);
  REQUIRE(b.code == 0);
  const auto v = nlohmann::json::parse(b.out);
  CHECK(v["clips"] == 108);
  CHECK(v["seconds"].get<double>() > 0);
  CHECK(v["peak_rss_mb"].get<double>() > v["features_mb"].get<double>());
}
