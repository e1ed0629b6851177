// Tests of the BVH export of a moving joint below a static chain from the
// root (Bandai Namco's still joint_Root above its moving Hips): the default
// export carries the joint's motion on the root's position channels, exactly,
// and warns as before wherever that rule does not apply.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/formats/bvh.h"
#include "core/motion/kinematics.h"
#include "tests/test_paths.h"

namespace {

struct RigOptions {
  bool root_rotates = false;   // the root's rotation varies over frames
  bool second_child = false;   // the root has a second, static child
};

// Root (static: translated and turned 30 degrees about Y) -> Base (static,
// turned 45 degrees about X) -> Hips (moving: position and rotation
// channels) -> Spine, LegL, LegR. Frames are smooth and all different.
std::string static_chain_bvh(const RigOptions& o) {
  std::string s =
      "HIERARCHY\nROOT Root\n{\n  OFFSET 0 0 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT Base\n  {\n    OFFSET 0 1 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    JOINT Hips\n    {\n      OFFSET 0 0 0\n"
      "      CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "      JOINT Spine\n      {\n        OFFSET 0 10 0\n        CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "        End Site\n        {\n          OFFSET 0 5 0\n        }\n      }\n"
      "      JOINT LegL\n      {\n        OFFSET 3 -2 0\n        CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "        End Site\n        {\n          OFFSET 0 -9 0\n        }\n      }\n"
      "      JOINT LegR\n      {\n        OFFSET -3 -2 0\n        CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "        End Site\n        {\n          OFFSET 0 -9 0\n        }\n      }\n"
      "    }\n  }\n";
  if (o.second_child)
    s += "  JOINT Prop\n  {\n    OFFSET 4 0 4\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
         "    End Site\n    {\n      OFFSET 1 0 0\n    }\n  }\n";
  s += "}\nMOTION\nFrames: 12\nFrame Time: 0.0333333\n";
  for (int f = 0; f < 12; ++f) {
    char buf[512];
    const double a = 0.4 * f;
    std::snprintf(buf, sizeof buf,
                  "5 0 -2 %g 0 30  0 45 0  %g %g %g %g %g %g  %g 0 0  0 %g 0  0 0 %g",
                  o.root_rotates ? 10.0 * f : 0.0, 20.0 * a, 90.0 + 3 * std::sin(a), -7.0 * a,
                  15 * std::sin(a), 10 * std::cos(a), 40.0 * a, 12 * std::sin(2 * a), 30 * std::sin(a),
                  -30 * std::sin(a));
    s += buf;
    if (o.second_child) s += "  0 0 0";
    s += '\n';
  }
  return s;
}

// Largest world-position difference over joints [first, joints) and frames.
double max_error_from(const saae::Motion& a, const saae::Motion& b, int first) {
  REQUIRE(a.frames == b.frames);
  REQUIRE(a.joint_count() == b.joint_count());
  const auto pa = saae::world_positions(a);
  const auto pb = saae::world_positions(b);
  const int J = a.joint_count();
  double worst = 0;
  for (int f = 0; f < a.frames; ++f)
    for (int j = first; j < J; ++j) worst = std::max(worst, double((pa[f * J + j] - pb[f * J + j]).norm()));
  return worst;
}

}  // namespace

TEST_CASE("BVH export carries a moving hips below a static root chain on the root, exactly", "[bvh]") {
  const auto src = saae::parse_bvh(static_chain_bvh({}), "chain.bvh").motion;
  // The source really moves the hips, so a flattened export would be far off.
  REQUIRE((src.translation(11, 2) - src.translation(0, 2)).norm() > 50);
  const auto w = saae::write_bvh(src);
  CHECK(w.warnings.empty());
  const auto back = saae::parse_bvh(w.text, "chain-out.bvh").motion;
  // Hips (2) and everything below it keep their world positions.
  CHECK(max_error_from(src, back, 2) < 1e-3);
  // The hips have no position channels; the static chain travels with them:
  // Root moves by the hips' displacement turned by the chain's constant
  // rotation, from a start under the hips on the first frame.
  CHECK(back.skeleton.joints[2].channels.size() == 3);
  const Eigen::Quaternionf chain = src.rotation(0, 0) * src.rotation(0, 1);
  const auto src_world = saae::world_positions(src);
  const int J = src.joint_count();
  Eigen::Vector3f shift = src_world[2] - src.translation(0, 0);
  shift.y() = 0;
  REQUIRE(shift.norm() > 10);  // the source's root is far from its hips
  for (int f : {0, 5, 11}) {
    const Eigen::Vector3f want =
        src.translation(f, 0) + chain * (src.translation(f, 2) - src.translation(0, 2)) + shift;
    CHECK((back.translation(f, 0) - want).norm() < 1e-3);
  }
  // So the root stays on the ground under the hips on every frame, where the
  // source kept it at the origin.
  const auto back_world = saae::world_positions(back);
  for (int f = 0; f < back.frames; ++f) {
    const Eigen::Vector3f d = back_world[f * J + 2] - back_world[f * J + 0];
    CHECK(std::hypot(d.x(), d.z()) < 1e-3);
  }
  CHECK(std::abs(back_world[0].y() - src.translation(0, 0).y()) < 1e-4);  // on the source root's ground
}

TEST_CASE("BVH export still flattens and warns when the root has two children or rotates", "[bvh]") {
  for (const RigOptions o : {RigOptions{false, true}, RigOptions{true, false}}) {
    INFO("second_child " << o.second_child << " root_rotates " << o.root_rotates);
    const auto src = saae::parse_bvh(static_chain_bvh(o), "chain.bvh").motion;
    const auto w = saae::write_bvh(src);
    REQUIRE(w.warnings.size() == 1);
    CHECK_THAT(w.warnings[0], Catch::Contains("'Hips'"));
    const auto back = saae::parse_bvh(w.text, "chain-out.bvh").motion;
    // Flattened: the hips stand at their first frame's translation.
    for (int f = 0; f < back.frames; ++f)
      CHECK((back.translation(f, 2) - src.translation(0, 2)).norm() < 1e-4);
    CHECK(max_error_from(src, back, 2) > 10);
  }
}

TEST_CASE("BVH default export of real Bandai-Namco clips keeps the whole-body motion", "[bvh][shared]") {
  if (!saae::test::have_bandai()) SAAE_SKIP("../shared/data/bandai-namco is absent");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(saae::test::bandai_dir(1) / "data"))
    if (e.path().extension() == ".bvh") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 2);
  for (size_t i : {size_t(0), files.size() - 1}) {
    INFO(files[i].string());
    const auto src = saae::load_bvh(files[i].string()).motion;
    REQUIRE(src.skeleton.joints[0].name == "joint_Root");
    REQUIRE(src.skeleton.joints[1].name == "Hips");
    const auto w = saae::write_bvh(src);
    CHECK(w.warnings.empty());
    const auto back = saae::parse_bvh(w.text, "bandai-out.bvh").motion;
    CHECK(max_error_from(src, back, 1) < 1e-3);  // Hips and every joint below it
    CHECK(back.skeleton.joints[1].channels.size() == 3);
    // The root bone stays with the body: on the ground under the hips on
    // every frame (the source's OFFSET put it 4.6 m behind them).
    const auto world = saae::world_positions(back);
    const int J = back.joint_count();
    double worst = 0;
    for (int f = 0; f < back.frames; ++f) {
      const Eigen::Vector3f d = world[f * J + 1] - world[f * J];
      worst = std::max(worst, std::hypot(double(d.x()), double(d.z())));
    }
    CHECK(worst < 1e-2);
  }
}

// Found by fuzz_bvh (UBSan: reference binding to a null pointer): a file
// with `Frames: 0` whose root is a static chain made the exporter read the
// first frame of an empty motion.
TEST_CASE("BVH export of a static chain with no frames writes an empty motion", "[bvh][fuzz]") {
  const std::string text =
      "HIERARCHY\r\nROOT Hips\r\n{\r\n\tOFFSET 1 2 3\r\n"
      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\r\n"
      "\tJOINT Chest\r\n\t{\r\n\t\tOFFSET 0 10 0.5\r\n\t\tCHANNELS 3 Xrotation Yrotation Zrotation\r\n"
      "\t\tJOINT Foot\r\n\t\t{\r\n\t\t\tOFFSET 0 -9 1\r\n\t\t\tCHANNELS 3 Xrotation Zrotation Yrotation\r\n"
      "\t\t\tEnd Site\r\n\t\t\t{\r\n\t\t\t\tOFFSET 0 0 3\r\n\t\t\t}\r\n\t\t}\r\n\t}\r\n}\r\n"
      "MOTION\r\nFrames: 0\r\nFrame Time: 0.0333333\r\n3 10.2266864 6.86626029\r\n";
  const auto src = saae::parse_bvh(text, "fuzz-frames0.bvh");
  REQUIRE(src.motion.frames == 0);
  const auto w = saae::write_bvh(src.motion);
  const auto back = saae::parse_bvh(w.text, "fuzz-frames0-out.bvh").motion;
  CHECK(back.frames == 0);
  CHECK(back.joint_count() == 3);
  CHECK(back.skeleton.joints[2].name == "Foot");
}
