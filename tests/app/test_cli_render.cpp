// saae render and saae bench render, run in-process on a BVH the test writes
// itself (the synthetic walk of the render tests).
#include <catch2/catch.hpp>

#if SAAE_HAVE_RENDER
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/atomic_file.h"
#include "core/bvh.h"
#include "render/image.h"
#include "render/test_motions.h"
#include "test_paths.h"

namespace {

int run(saae::app::CommandFn fn, std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return fn(static_cast<int>(args.size()), argv.data());
}

std::string write_walk(const std::filesystem::path& dir, float unit) {
  const std::string path = (dir / "walk.bvh").string();
  saae::save_bvh(path, saae::test::humanoid_walk(unit, 45));
  return path;
}

}  // namespace

TEST_CASE("saae render writes one frame and a contact sheet of a BVH clip", "[cli][render]") {
  const auto dir = saae::test::scratch_dir("cli-render");
  const std::string bvh = write_walk(dir, 100.0f);
  const std::string one = (dir / "one.png").string(), sheet = (dir / "sheet.png").string();
  REQUIRE(run(saae::app::cmd_render, {"render", bvh, "-o", one, "--frame", "20", "--size", "160x120",
                                      "--trails"}) == 0);
  const saae::Image a = saae::read_png(one);
  CHECK(a.width == 160);
  CHECK(a.height == 120);
  REQUIRE(run(saae::app::cmd_render, {"render", bvh, "-o", sheet, "--sheet", "5", "--columns", "3",
                                      "--size", "64x80"}) == 0);
  const saae::Image s = saae::read_png(sheet);
  CHECK(s.width == 3 * 64);
  CHECK(s.height == 2 * 80);
  // Two inputs side by side, and an explicit camera.
  const std::string two = (dir / "two.png").string();
  REQUIRE(run(saae::app::cmd_render, {"render", bvh, bvh, "-o", two, "--size", "120x90", "--camera",
                                      "90,20,600"}) == 0);
  CHECK(saae::read_png(two).width == 120);
}

TEST_CASE("saae render draws clips of the demo corpus by name", "[cli][render]") {
  const auto dir = saae::test::scratch_dir("cli-render-demo");
  const std::string out = (dir / "demo.png").string();
  REQUIRE(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--clip",
                                      "walk_sad_1", "-o", out, "--size", "160x100"}) == 0);
  CHECK(saae::read_png(out).height == 100);
  const std::string bad = (dir / "bad.png").string();
  CHECK(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "moonwalk_1", "-o", bad}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", "--data", "/no/such/folder", "--clip", "x", "-o", bad}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", "--clip", "walk_happy_1", "-o", bad}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", "-o", bad}) == 2);
  CHECK_FALSE(std::filesystem::exists(bad));
}

TEST_CASE("saae render refuses bad input and writes nothing", "[cli][render]") {
  const auto dir = saae::test::scratch_dir("cli-render-bad");
  const std::string bvh = write_walk(dir, 1.0f);
  const std::string out = (dir / "out.png").string();
  CHECK(run(saae::app::cmd_render, {"render", (dir / "missing.bvh").string(), "-o", out}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", bvh, "-o", out, "--frame", "45"}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", bvh, "-o", out, "--size", "12"}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", bvh, "-o", out, "--camera", "10"}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", (dir / "model.safetensors").string(), "-o", out}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", bvh, "-o", out, "--backend", "vulkan"}) == 2);
  CHECK(run(saae::app::cmd_render, {"render", bvh, "-o", out, "--frame", "1", "--sheet", "4"}) == 2);
  CHECK(run(saae::app::cmd_render, {"render", bvh}) == 2);
  CHECK_FALSE(std::filesystem::exists(out));
  CHECK(run(saae::app::cmd_render, {"render", "--help"}) == 0);
}

TEST_CASE("saae bench render runs a few frames", "[cli][render][bench]") {
  const auto dir = saae::test::scratch_dir("cli-bench-render");
  const std::string bvh = write_walk(dir, 1.0f);
  CHECK(run(saae::app::cmd_bench_render, {"render", bvh, "--size", "64x64", "--frames", "3", "--json"}) == 0);
  CHECK(run(saae::app::cmd_bench_render, {"render", bvh, "--size", "nope"}) == 1);
}
#endif
