// saae retarget, and --character on generate: clips and folders onto other
// rigs, the joint map printed, saved, corrected and read back, run
// in-process with their output captured.
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli/commands.h"
#include "core/base/atomic_file.h"
#include "core/character/character.h"
#include "core/data/dataset.h"
#include "core/data/demo_corpus.h"
#include "core/formats/bvh.h"
#include "core/formats/gltf.h"
#include "core/motion/kinematics.h"
#include "tests/app/run_command.h"
#include "tests/core/retarget/retarget_fixtures.h"
#include "tests/test_paths.h"

namespace {

using saae::test::run;
namespace fs = std::filesystem;

saae::Motion demo_motion(const std::string& name) {
  saae::DemoCorpusOptions o;
  o.takes = 1;
  for (auto& m : saae::demo_motions(o))
    if (m.name == name) return m.motion;
  FAIL("no demo clip " << name);
  return {};
}

// A target rig as a BVH file: the demo skeleton renamed to Mixamo's names
// and scaled to 0.8, standing in its rest pose.
std::string mixamo_target(const fs::path& dir) {
  const saae::Motion walk = demo_motion("walk_sad_1");
  saae::test::KnownRig k;
  k.a_pose_degrees = 0;  // BVH keeps no rest rotations
  const saae::Character c = saae::test::known_character(walk.skeleton, k);
  const saae::Motion rest = saae::rest_motion(c, 2, walk.frame_time);
  const std::string path = (dir / "mixamo.bvh").string();
  saae::save_bvh(path, rest);
  return path;
}

}  // namespace

TEST_CASE("saae retarget puts a BVH clip on another rig, as BVH and as glTF", "[cli][retarget]") {
  const auto dir = saae::test::scratch_dir("cli_retarget_clip");
  const std::string src = (dir / "walk.bvh").string();
  const saae::Motion walk = demo_motion("walk_sad_1");
  saae::save_bvh(src, walk);
  const std::string target = mixamo_target(dir), out = (dir / "out.bvh").string(),
                    glb = (dir / "out.glb").string();
  auto r = run(saae::app::cmd_retarget, {"retarget", src, "--to", target, "-o", out}, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.err, Catch::Contains("21 matched") && Catch::Contains("2 of 2 feet planted"));
  const saae::Motion m = saae::load_bvh(out).motion;
  CHECK(m.frames == walk.frames);
  CHECK(m.skeleton.find("mixamorig:LeftUpLeg") >= 0);
  // Travel scaled by the legs' ratio, 0.8.
  const auto a = saae::world_positions(walk), b = saae::world_positions(m);
  const int J = walk.joint_count(), F = walk.frames;
  const float travel_s = (a[(F - 1) * J] - a[0]).norm(), travel_t = (b[(F - 1) * J] - b[0]).norm();
  CHECK(travel_t == Approx(0.8f * travel_s).epsilon(0.05));

  r = run(saae::app::cmd_retarget, {"retarget", src, "--to", target, "-o", glb}, dir);
  REQUIRE(r.code == 0);
  CHECK(saae::load_gltf(glb).frames == walk.frames);
}

TEST_CASE("saae retarget prints and saves the joint map, and reads a corrected one",
          "[cli][retarget]") {
  const auto dir = saae::test::scratch_dir("cli_retarget_map");
  const std::string src = (dir / "walk.bvh").string();
  saae::save_bvh(src, demo_motion("walk_sad_1"));
  const std::string target = mixamo_target(dir), map = (dir / "map.json").string();
  auto r = run(saae::app::cmd_retarget, {"retarget", src, "--to", target, "--print-map"}, dir);
  REQUIRE(r.code == 0);
  const nlohmann::json printed = nlohmann::json::parse(r.out);
  CHECK(printed["format"] == "saae-joint-map");
  CHECK(printed["pairs"].size() == 21);
  bool thigh = false;
  for (const auto& p : printed["pairs"])
    thigh = thigh || (p["source"] == "UpperLeg_L" && p["target"] == "mixamorig:LeftUpLeg");
  CHECK(thigh);

  // A corrected map: the head left out, so it keeps its rest under the neck.
  nlohmann::json fixed = printed;
  fixed["pairs"] = nlohmann::json::array();
  for (const auto& p : printed["pairs"])
    if (p["role"] != "head") fixed["pairs"].push_back(p);
  saae::write_file_atomic(map, fixed.dump(2));
  const std::string out = (dir / "out.bvh").string();
  r = run(saae::app::cmd_retarget, {"retarget", src, "--to", target, "--map", map, "-o", out}, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.err, Catch::Contains("20 matched"));
  const saae::Motion m = saae::load_bvh(out).motion;
  const int head = m.skeleton.find("mixamorig:Head");
  REQUIRE(head >= 0);
  for (int f = 0; f < m.frames; f += 10)
    CHECK(m.rotation(f, head).angularDistance(Eigen::Quaternionf::Identity()) < 1e-3f);

  // A map naming a joint the target lacks: exit 1, the file and the name said.
  fixed["pairs"][0]["target"] = "mixamorig:Tail";
  saae::write_file_atomic(map, fixed.dump(2));
  r = run(saae::app::cmd_retarget, {"retarget", src, "--to", target, "--map", map, "-o", out}, dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("map.json") && Catch::Contains("mixamorig:Tail"));
  CHECK(saae::load_bvh(out).motion.frames > 0);  // the earlier output is left as it was
}

TEST_CASE("saae retarget refuses a missing or unreadable target, naming it", "[cli][retarget]") {
  const auto dir = saae::test::scratch_dir("cli_retarget_errors");
  const std::string src = (dir / "walk.bvh").string();
  saae::save_bvh(src, demo_motion("walk_sad_1"));
  auto r =
      run(saae::app::cmd_retarget,
          {"retarget", src, "--to", (dir / "nobody.glb").string(), "-o", (dir / "o.bvh").string()},
          dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("nobody.glb"));
  saae::write_file_atomic(
      (dir / "stick.bvh").string(),
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n End Site\n "
      "{\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n0 0 0\n");
  r = run(saae::app::cmd_retarget,
          {"retarget", src, "--to", (dir / "stick.bvh").string(), "-o", (dir / "o.bvh").string()},
          dir);
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("stick.bvh") && Catch::Contains("hips"));
  CHECK(!fs::exists(dir / "o.bvh"));
}

TEST_CASE("saae retarget of a folder writes every clip with its labels", "[cli][retarget]") {
  const auto dir = saae::test::scratch_dir("cli_retarget_folder");
  saae::DemoCorpusOptions o;
  o.takes = 1;
  o.seconds = 1.0f;
  const int clips = saae::save_demo_corpus((dir / "corpus").string(), o);
  const std::string target = mixamo_target(dir), out = (dir / "on-mixamo").string();
  auto r = run(saae::app::cmd_retarget,
               {"retarget", (dir / "corpus").string(), "--to", target, "-o", out}, dir);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const saae::DatasetListing before = saae::list_dataset_folder((dir / "corpus").string());
  const saae::DatasetListing after = saae::list_dataset_folder(out);
  REQUIRE(after.entries.size() == static_cast<size_t>(clips));
  for (size_t i = 0; i < after.entries.size(); ++i) {
    CHECK(fs::path(after.entries[i].path).stem() == fs::path(before.entries[i].path).stem());
    CHECK(after.activities[after.entries[i].activity] ==
          before.activities[before.entries[i].activity]);
    CHECK(after.emotions[after.entries[i].emotion] == before.emotions[before.entries[i].emotion]);
  }
  CHECK(saae::load_bvh(after.entries[0].path).motion.skeleton.find("mixamorig:Hips") >= 0);
}
