// BVH export: its layout, import -> export -> import round trips, and the
// three.js vs Blender reading of position channels below the root.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>

#include "core/base/atomic_file.h"
#include "core/formats/bvh.h"
#include "tests/core/bvh_fixtures.h"
#include "core/motion/kinematics.h"
#include "tests/test_paths.h"

using saae::test::DialectOptions;
using saae::test::dialect_bvh;

namespace {

double max_position_error(const saae::Motion& a, const saae::Motion& b) {
  REQUIRE(a.frames == b.frames);
  REQUIRE(a.joint_count() == b.joint_count());
  const auto pa = saae::world_positions(a);
  const auto pb = saae::world_positions(b);
  double worst = 0;
  for (size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, double((pa[i] - pb[i]).norm()));
  return worst;
}

// A file whose non-root joints carry position channels with constant values
// different from their OFFSETs: the readers that add and those that replace
// then disagree.
std::string non_root_positions_bvh() {
  std::string s =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT Spine\n  {\n    OFFSET 0 10 0\n"
      "    CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "    JOINT Head\n    {\n      OFFSET 0 6 1\n"
      "      CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n"
      "      End Site\n      {\n        OFFSET 0 4 0\n      }\n    }\n  }\n}\n"
      "MOTION\nFrames: 4\nFrame Time: 0.0333333\n";
  for (int f = 0; f < 4; ++f) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%g %g %g %g %g %g  1 12 -2 %g %g %g  0.5 7 0 %g %g %g\n", 0.5 * f, 90.0 + f,
                  -1.0 * f, 10.0 * f, 5.0 - f, 20.0 * f, 30.0 - 3 * f, 2.0 * f, -15.0 + f, 7.0 * f, 11.0, -4.0 * f);
    s += buf;
  }
  return s;
}

}  // namespace

TEST_CASE("BVH export layout: positions on the root only, source orders, ZXY default, End Sites", "[bvh]") {
  const std::string text =
      "HIERARCHY\nROOT r\n{\n OFFSET 4 5 6\n CHANNELS 6 Yrotation Xrotation Zrotation Xposition Yposition Zposition\n"
      " JOINT a\n {\n  OFFSET 1 2 3\n  CHANNELS 3 Xposition Yposition Zposition\n"
      "  JOINT b\n  {\n   OFFSET 0 1 0\n   CHANNELS 3 Xrotation Zrotation Yrotation\n"
      "   End Site\n   {\n    OFFSET 0 2.5 0\n   }\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.0083333\n"
      "10 20 30 1 2 3 7 8 9 5 6 7\n11 21 31 2 3 4 7 8 9 6 7 8\n";
  const auto src = saae::parse_bvh(text, "layout.bvh").motion;
  const auto w = saae::write_bvh(src);
  CHECK(w.warnings.empty());
  CHECK_THAT(w.text, Catch::Contains("ROOT r\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition "
                                     "Yrotation Xrotation Zrotation\n"));
  // The constant position channels of 'a' are folded into its OFFSET, and a
  // joint without rotation channels gets ZXY.
  CHECK_THAT(w.text, Catch::Contains("JOINT a\n  {\n    OFFSET 7 8 9\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"));
  CHECK_THAT(w.text, Catch::Contains("CHANNELS 3 Xrotation Zrotation Yrotation\n      End Site\n      {\n"
                                     "        OFFSET 0 2.5 0\n"));
  CHECK_THAT(w.text, Catch::Contains("Frames: 2\nFrame Time: 0.0083333\n"));
  const auto back = saae::parse_bvh(w.text, "layout-out.bvh").motion;
  CHECK(back.skeleton.channel_count() == 12);
  CHECK(back.skeleton.joints[2].has_end_site);
  CHECK(back.frame_time == src.frame_time);
  CHECK(max_position_error(src, back) < 1e-3);
}

TEST_CASE("BVH round trip: every dialect fixture keeps its world positions", "[bvh]") {
  std::vector<DialectOptions> variants(4);
  variants[1].eol = "\r\n";
  variants[1].sep = "\t";
  variants[2].root_positions = false;
  variants[2].end_sites = false;
  variants[3].eol = "mixed";
  variants[3].exponents = true;
  variants[3].frame_time = ".0083333";
  for (const auto& o : variants) {
    // Arm.L's position channels vary over frames in these fixtures, so the
    // conventional layout must warn about it, and the lossless option keep it.
    const auto src = saae::parse_bvh(dialect_bvh(o), "dialect.bvh").motion;
    const auto flat = saae::write_bvh(src);
    REQUIRE(flat.warnings.size() == 1);
    CHECK_THAT(flat.warnings[0], Catch::Contains("'Arm.L'") && Catch::Contains("first frame's value"));
    saae::BvhWriteOptions keep;
    keep.keep_varying_positions = true;
    const auto w = saae::write_bvh(src, keep);
    CHECK(w.warnings.empty());
    const auto back = saae::parse_bvh(w.text, "dialect-out.bvh").motion;
    CHECK(max_position_error(src, back) < 1e-3);
    // End Site positions survive too.
    std::vector<Eigen::Vector3f> p1, p2;
    std::vector<Eigen::Quaternionf> r1, r2;
    saae::forward_kinematics(src, 1, p1, &r1);
    saae::forward_kinematics(back, 1, p2, &r2);
    CHECK((saae::end_site_position(src, 3, p1, r1) - saae::end_site_position(back, 3, p2, r2)).norm() < 1e-3);
  }
}

TEST_CASE("BVH round trip: a varying non-root translation is flattened to its first frame", "[bvh]") {
  const auto src = saae::parse_bvh(dialect_bvh({}), "dialect.bvh").motion;
  const auto back = saae::parse_bvh(saae::write_bvh(src).text, "flat.bvh").motion;
  for (int f = 0; f < back.frames; ++f) CHECK(back.translation(f, 2).isApprox(src.translation(0, 2)));
  // So the positions below Arm.L move, and the rest stay.
  CHECK(max_position_error(src, back) > 0.1);
}

TEST_CASE("BVH position channels below the root: three.js adds, Blender replaces, our export agrees with both",
          "[bvh]") {
  const std::string text = non_root_positions_bvh();
  int joints = 0;
  const auto adds = saae::test::reference_world_positions(text, true, &joints);
  const auto replaces = saae::test::reference_world_positions(text, false);
  REQUIRE(joints == 3);
  REQUIRE(adds.size() == 12);
  double diff = 0;
  for (size_t i = 0; i < adds.size(); ++i)
    for (int k = 0; k < 3; ++k) diff = std::max(diff, std::abs(adds[i][k] - replaces[i][k]));
  CHECK(diff > 5.0);  // the two readings of the same file differ by centimetres

  // Our import replaces, as Blender and assimp do.
  const auto ours = saae::parse_bvh(text, "nonroot.bvh").motion;
  const auto our_pos = saae::world_positions(ours);
  for (size_t i = 0; i < replaces.size(); ++i)
    for (int k = 0; k < 3; ++k) CHECK(our_pos[i][k] == Approx(replaces[i][k]).margin(1e-3));

  // Our export puts positions on the root only, so both readings agree and
  // equal our import of the original.
  const auto w = saae::write_bvh(ours);
  CHECK(w.warnings.empty());  // the non-root values were constant
  const auto adds2 = saae::test::reference_world_positions(w.text, true);
  const auto replaces2 = saae::test::reference_world_positions(w.text, false);
  REQUIRE(adds2.size() == replaces2.size());
  for (size_t i = 0; i < adds2.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      CHECK(adds2[i][k] == Approx(replaces2[i][k]).margin(1e-9));
      CHECK(adds2[i][k] == Approx(our_pos[i][k]).margin(1e-3));
    }
}

TEST_CASE("BVH save_bvh writes the file that parse reads back", "[bvh]") {
  const auto dir = saae::test::scratch_dir("bvh_save");
  const auto src = saae::parse_bvh(dialect_bvh({}), "dialect.bvh").motion;
  const auto path = (dir / "out.bvh").string();
  const auto warnings = saae::save_bvh(path, src);
  CHECK(warnings.size() == 1);
  CHECK(saae::read_file(path) == saae::write_bvh(src).text);
}

TEST_CASE("BVH round trip on real Bandai-Namco clips", "[bvh][shared]") {
  if (!saae::test::have_bandai()) SAAE_SKIP("../shared/data/bandai-namco is absent");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(saae::test::bandai_dir(1) / "data"))
    if (e.path().extension() == ".bvh") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 3);
  // Three clips keep the test to a fraction of a second.
  for (size_t i : {size_t(0), files.size() / 2, files.size() - 1}) {
    INFO(files[i].string());
    const auto src = saae::load_bvh(files[i].string());
    CHECK(src.warnings.empty());
    REQUIRE(src.motion.frames > 10);
    // The hips carry varying position channels below joint_Root: the
    // conventional layout moves them onto the root without a warning
    // (test_bvh_export_chain.cpp), the lossless option keeps them.
    CHECK(saae::write_bvh(src.motion).warnings.empty());
    saae::BvhWriteOptions keep;
    keep.keep_varying_positions = true;
    const auto w = saae::write_bvh(src.motion, keep);
    const auto back = saae::parse_bvh(w.text, "bandai-out.bvh").motion;
    CHECK(max_position_error(src.motion, back) < 1e-3);
    CHECK(back.frame_time == src.motion.frame_time);
  }
}
