// saae generate --path and saae eval-path, run in-process on a tiny model
// trained for one epoch on the demo corpus.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "core/base/atomic_file.h"
#include "core/formats/bvh.h"
#include "core/path/path_fit.h"
#include "core/synthesis/ground_path.h"
#include "tests/app/run_command.h"
#include "tests/test_paths.h"

namespace {

using saae::test::Run;
using saae::test::run;

std::string tiny_model(const std::filesystem::path& dir) {
  const std::string model = (dir / "tiny.safetensors").string();
  const Run r = run(saae::app::cmd_train,
                    {"train", "--data", "demo", "--model", "csaae", "--config", "tiny", "--epochs",
                     "1", "--min-steps", "0", "--threads", "1", "--seed", "4", "--out", model},
                    dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  return model;
}

}  // namespace

TEST_CASE("saae generate --path writes a clip that ends at the path's end", "[cli][path]") {
  const auto dir = saae::test::scratch_dir("cli_path");
  const std::string model = tiny_model(dir);
  const std::string out = (dir / "path.bvh").string();
  const std::string points = "0,0 0,200 200,200";
  Run r = run(
      saae::app::cmd_generate,
      {"generate", model, "--activity", "walk", "--emotion", "happy", "--path", points, "-o", out},
      dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.find("path of") != std::string::npos);
  const saae::Motion m = saae::load_bvh(out).motion;
  const saae::PathFit fit = saae::measure_path_fit(m, saae::parse_path_points(points));
  CHECK(fit.end_distance <= 0.10 * fit.body_height);

  // The same path from a file, and a cap that stops it short.
  const std::string file = (dir / "route.json").string();
  saae::write_file_atomic(file, saae::path_to_json(saae::parse_path_points(points)));
  const std::string from_file = (dir / "file.bvh").string();
  r = run(saae::app::cmd_generate,
          {"generate", model, "--activity", "walk", "--emotion", "happy", "--path", file, "-o",
           from_file},
          dir);
  REQUIRE(r.code == 0);
  CHECK(saae::read_file(from_file) == saae::read_file(out));
  const std::string capped = (dir / "capped.bvh").string();
  r = run(saae::app::cmd_generate,
          {"generate", model, "--activity", "walk", "--emotion", "happy", "--path", points,
           "--frames", "40", "-o", capped},
          dir);
  REQUIRE(r.code == 0);
  CHECK(saae::load_bvh(capped).motion.frames <= 40);
  CHECK(r.err.find("the cap stopped the clip") != std::string::npos);

  // Bad paths are refused naming what is wrong.
  r = run(saae::app::cmd_generate,
          {"generate", model, "--activity", "walk", "--emotion", "happy", "--path", "0,0 5,q", "-o",
           out},
          dir);
  CHECK(r.code == 1);
  CHECK(r.err.find("--path point 2 '5,q'") != std::string::npos);
  r = run(saae::app::cmd_generate,
          {"generate", model, "--activity", "walk", "--emotion", "happy", "--path", points,
           "--loop", "-o", out},
          dir);
  CHECK(r.code == 1);
  CHECK(r.err.find("--loop and --path") != std::string::npos);
  const std::string missing = (dir / "missing.json").string();
  r = run(
      saae::app::cmd_generate,
      {"generate", model, "--activity", "walk", "--emotion", "happy", "--path", missing, "-o", out},
      dir);
  CHECK(r.code == 1);
  CHECK(r.err.find(missing) != std::string::npos);
}

TEST_CASE("saae eval-path reports each clip along its three paths", "[cli][path]") {
  const auto dir = saae::test::scratch_dir("cli_eval_path");
  const std::string model = tiny_model(dir);
  const Run r = run(
      saae::app::cmd_eval_path,
      {"eval-path", model, "--data", "demo", "--activities", "walk", "--emotions", "happy"}, dir);
  INFO(r.err);
  // A model trained for one epoch need not pass; it must be measured.
  REQUIRE((r.code == 0 || r.code == 2));
  for (const char* path :
       {"| walk/happy | straight |", "| walk/happy | curve |", "| walk/happy | corners |"})
    CHECK(r.out.find(path) != std::string::npos);
  const Run help = run(saae::app::cmd_eval_path, {"eval-path", "--help"}, dir);
  CHECK(help.code == 0);
  CHECK(help.out.find("--bvh-dir") != std::string::npos);
}
