// saae convert and saae info on glTF paths, run in-process with their stdout
// and stderr captured.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>
#include <vector>

#include "app/cli/commands.h"
#include "core/base/atomic_file.h"
#include "core/formats/bvh.h"
#include "tests/core/bvh_fixtures.h"
#include "core/formats/gltf.h"
#include "core/motion/kinematics.h"
#include "tests/app/run_command.h"
#include "tests/test_paths.h"

namespace {

using Run = saae::test::Run;
using saae::test::run;

// The dialect fixture with its offsets and positions in centimetres (x40),
// so that unit detection has something to detect.
std::string centimetre_bvh(const std::filesystem::path& dir) {
  saae::test::DialectOptions o;
  o.frames = 12;
  saae::Motion m = saae::parse_bvh(saae::test::dialect_bvh(o), "dialect.bvh").motion;
  for (auto& j : m.skeleton.joints) j.offset *= 40.0f, j.end_site *= 40.0f;
  for (auto& t : m.translations) t *= 40.0f;
  saae::BvhWriteOptions keep;
  keep.keep_varying_positions = true;
  const std::string path = (dir / "walk.bvh").string();
  saae::save_bvh(path, m, keep);
  return path;
}

}  // namespace

TEST_CASE("saae convert BVH -> GLB -> BVH keeps positions, in metres", "[cli][gltf]") {
  const auto dir = saae::test::scratch_dir("cli_gltf_convert");
  const std::string bvh = centimetre_bvh(dir), glb = (dir / "walk.glb").string(), gltf = (dir / "walk.gltf").string(),
                    back = (dir / "back.bvh").string();
  Run r = run(saae::app::cmd_convert, {"convert", bvh, glb}, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("12 frames"));
  r = run(saae::app::cmd_convert, {"convert", bvh, gltf, "--no-mesh"}, dir);
  REQUIRE(r.code == 0);
  CHECK(saae::inspect_gltf(gltf).meshes == 0);
  r = run(saae::app::cmd_convert, {"convert", glb, back, "--keep-positions"}, dir);
  REQUIRE(r.code == 0);
  const auto a = saae::world_positions(saae::load_bvh(bvh).motion);
  const auto b = saae::world_positions(saae::load_bvh(back).motion);
  REQUIRE(a.size() == b.size());
  float worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] * 0.01f - b[i]).norm());
  CHECK(worst < 1e-3f);
  // An explicit --scale is used and stated.
  r = run(saae::app::cmd_convert, {"convert", bvh, glb, "--scale", "0.001"}, dir);
  REQUIRE(r.code == 0);
  CHECK(saae::inspect_gltf(glb).source_units == "millimetres");
  CHECK(run(saae::app::cmd_convert, {"convert", bvh, glb, "--scale", "-1"}, dir).code == 2);
}

TEST_CASE("saae info describes a glTF file, as text and as JSON", "[cli][gltf]") {
  const auto dir = saae::test::scratch_dir("cli_gltf_info");
  const std::string bvh = centimetre_bvh(dir), glb = (dir / "walk.glb").string();
  REQUIRE(run(saae::app::cmd_convert, {"convert", bvh, glb}, dir).code == 0);
  Run r = run(saae::app::cmd_info, {"info", glb, "--json"}, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["format"] == "glTF");
  CHECK(j["joints"] == 6);
  CHECK(j["frames"] == 12);
  CHECK(j["frame_time"].get<double>() == Approx(0.0333333));
  CHECK(j["source_units"] == "centimetres");
  CHECK(j["rotation_orders"] == nlohmann::json({"ZXY", "XYZ", "ZYX", "YZX", "YXZ", "XZY"}));
  CHECK(j["animations"] == 1);
  CHECK(j["vertices"].get<int>() > 0);
  r = run(saae::app::cmd_info, {"info", glb}, dir);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("source units: centimetres") && Catch::Contains("frames: 12"));
}

TEST_CASE("saae convert and info refuse a broken glTF with exit 1 and leave OUT untouched", "[cli][gltf]") {
  const auto dir = saae::test::scratch_dir("cli_gltf_bad");
  const std::string bad = (dir / "bad.glb").string(), out = (dir / "out.bvh").string();
  // A GLB header that declares 65535 bytes, followed by a few.
  static constexpr char header[] = "glTF\x02\0\0\0\xff\xff\0\0 not really a glTF file";
  saae::write_file_atomic(bad, std::string_view(header, sizeof header - 1));
  saae::write_file_atomic(out, "keep me");
  Run r = run(saae::app::cmd_convert, {"convert", bad, out}, dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains(bad) && Catch::Contains("truncated GLB"));
  CHECK(saae::read_file(out) == "keep me");
  r = run(saae::app::cmd_info, {"info", bad}, dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains(bad));
}

TEST_CASE("saae bench gltf round-trips its clips and reports figures", "[cli][gltf]") {
  const auto dir = saae::test::scratch_dir("cli_gltf_bench");
  centimetre_bvh(dir);
  const Run r = run(saae::app::cmd_bench_gltf, {"gltf", "--data", dir.string(), "--repeat", "1", "--json"}, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["clips"] == 1);
  CHECK(j["frames"] == 12);
  CHECK(j["glb_bytes"].get<int>() > 1000);
  CHECK(run(saae::app::cmd_bench_gltf, {"gltf", "--data", (dir / "none").string()}, dir).code == 1);
}
