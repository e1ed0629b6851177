// saae info, saae convert and saae bench io, run in-process with their
// stdout and stderr captured.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>
#include <vector>

#include "app/cli/commands.h"
#include "core/base/atomic_file.h"
#include "core/formats/bvh.h"
#include "tests/core/bvh_fixtures.h"
#include "core/motion/kinematics.h"
#include "tests/app/run_command.h"
#include "tests/test_paths.h"

namespace {

using Run = saae::test::Run;
using saae::test::run;

std::string write_fixture(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const auto p = (dir / name).string();
  saae::write_file_atomic(p, text);
  return p;
}

const char* kMalformed =
    "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n}\n"
    "MOTION\nFrames: 2\nFrame Time: 0.04\n1 2 3\n4 oops 6\n";

}  // namespace

TEST_CASE("saae info --json reports the BVH's structure", "[cli][bvh]") {
  const auto dir = saae::test::scratch_dir("cli_info_json");
  saae::test::DialectOptions o;
  o.frames = 8;
  const auto path = write_fixture(dir, "walk.bvh", saae::test::dialect_bvh(o));
  const Run r = run(saae::app::cmd_info, {"info", path, "--json"}, dir);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["joints"] == 6);
  CHECK(j["frames"] == 8);
  CHECK(j["frame_time"].get<double>() == Approx(0.0333333));
  CHECK(j["channels"] == 24);
  CHECK(j["root"] == "Hips");
  CHECK(j["rotation_orders"] == nlohmann::json({"ZXY", "XYZ", "ZYX", "YZX", "YXZ", "XZY"}));
}

TEST_CASE("saae info prints the joint tree and timing as text", "[cli][bvh]") {
  const auto dir = saae::test::scratch_dir("cli_info_text");
  const auto path = write_fixture(dir, "walk.bvh", saae::test::dialect_bvh({}));
  const Run r = run(saae::app::cmd_info, {"info", path}, dir);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("      mixamorig:Hand#1") && Catch::Contains("frames: 5") &&
                        Catch::Contains("30.000 fps") && Catch::Contains("duration: 0.167 s"));
}

TEST_CASE("saae info refuses a malformed file with file:line:col and exit 1", "[cli][bvh]") {
  const auto dir = saae::test::scratch_dir("cli_info_bad");
  const auto path = write_fixture(dir, "bad.bvh", kMalformed);
  const Run r = run(saae::app::cmd_info, {"info", path, "--json"}, dir);
  CHECK(r.code == 1);
  CHECK(r.out.empty());
  CHECK_THAT(r.err, Catch::Contains(path + ":11:3: non-numeric value 'oops'"));
  CHECK(run(saae::app::cmd_info, {"info"}, dir).code == 2);
  CHECK(run(saae::app::cmd_info, {"info", "--help"}, dir).code == 0);
}

TEST_CASE("saae info --lenient reads a truncated file with a warning", "[cli][bvh]") {
  const auto dir = saae::test::scratch_dir("cli_info_lenient");
  std::string text = saae::test::dialect_bvh({});
  text.replace(text.find("Frames: 5"), 9, "Frames: 7");
  const auto path = write_fixture(dir, "cut.bvh", text);
  CHECK(run(saae::app::cmd_info, {"info", path, "--json"}, dir).code == 1);
  const Run r = run(saae::app::cmd_info, {"info", path, "--json", "--lenient"}, dir);
  REQUIRE(r.code == 0);
  CHECK(nlohmann::json::parse(r.out)["frames"] == 5);
  CHECK_THAT(r.err, Catch::Contains("kept the 5 complete frames"));
}

TEST_CASE("saae convert writes the conventional layout, resamples with --fps", "[cli][bvh]") {
  const auto dir = saae::test::scratch_dir("cli_convert");
  saae::test::DialectOptions o;
  o.eol = "\r\n";
  o.frames = 10;
  o.frame_time = "0.0333333333";
  const auto in = write_fixture(dir, "in.bvh", saae::test::dialect_bvh(o));
  const auto out = (dir / "out.bvh").string();
  Run r = run(saae::app::cmd_convert, {"convert", in, out, "--keep-positions"}, dir);
  REQUIRE(r.code == 0);
  const auto a = saae::load_bvh(in).motion;
  const auto b = saae::load_bvh(out).motion;
  CHECK(b.frames == 10);
  CHECK(b.skeleton.joints[0].channels.size() == 6);
  CHECK(b.skeleton.joints[1].channels.size() == 3);
  const auto pa = saae::world_positions(a), pb = saae::world_positions(b);
  REQUIRE(pa.size() == pb.size());
  for (size_t i = 0; i < pa.size(); ++i) CHECK((pa[i] - pb[i]).norm() < 1e-3f);

  r = run(saae::app::cmd_convert, {"convert", in, out, "--fps", "60"}, dir);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.err, Catch::Contains("'Arm.L'"));  // the flattening warning
  const auto c = saae::load_bvh(out).motion;
  CHECK(c.frames == 20);
  CHECK(c.fps() == Approx(60).epsilon(1e-4));
  CHECK(run(saae::app::cmd_convert, {"convert", in, out, "--fps", "-3"}, dir).code == 2);
}

TEST_CASE("saae convert refuses a malformed file and leaves OUT untouched", "[cli][bvh]") {
  const auto dir = saae::test::scratch_dir("cli_convert_bad");
  const auto in = write_fixture(dir, "bad.bvh", kMalformed);
  const auto out = write_fixture(dir, "keep.bvh", "previous contents");
  const Run r = run(saae::app::cmd_convert, {"convert", in, out}, dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains(in + ":11:3:"));
  CHECK(saae::read_file(out) == "previous contents");
}

TEST_CASE("saae bench io reports files, bytes, frames and MB/s as JSON", "[cli][bvh]") {
  const auto dir = saae::test::scratch_dir("cli_bench_io");
  std::filesystem::create_directories(dir / "data" / "sub");
  saae::test::DialectOptions o;
  o.frames = 20;
  const auto t1 = saae::test::dialect_bvh(o);
  o.frames = 30;
  const auto t2 = saae::test::dialect_bvh(o);
  write_fixture(dir / "data", "a.bvh", t1);
  write_fixture(dir / "data" / "sub", "b.bvh", t2);
  write_fixture(dir / "data", "notes.txt", "not a clip");
  const Run r = run(saae::app::cmd_bench, {"bench", "io", "--data", (dir / "data").string(), "--json", "--repeat", "2"}, dir);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["files"] == 2);
  CHECK(j["bytes"] == t1.size() + t2.size());
  CHECK(j["frames"] == 50);
  CHECK(j["mb_per_s"].get<double>() > 0);
  CHECK(j["seconds"].get<double>() > 0);
  CHECK(j["read_parse_mb_per_s"].get<double>() > 0);
  CHECK(run(saae::app::cmd_bench, {"bench", "io", "--data", (dir / "missing").string()}, dir).code == 1);
}
