// Dialects the BVH reader must accept, each checked against the values the
// generator wrote.
#include <catch2/catch.hpp>

#include "core/formats/bvh.h"
#include "tests/core/bvh_fixtures.h"
#include "core/motion/kinematics.h"

using saae::test::DialectOptions;
using saae::test::dialect_bvh;
using saae::test::dialect_value;

namespace {

double rot_distance(const Eigen::Quaternionf& a, const Eigen::Quaternionf& b) {
  return 1.0 - std::abs(static_cast<double>(a.dot(b)));
}

// Checks every joint of every frame against the generator's values.
void check_dialect_motion(const saae::Motion& m, const DialectOptions& o) {
  REQUIRE(m.joint_count() == 6);
  REQUIRE(m.frames == o.frames);
  const auto& sk = m.skeleton;
  CHECK(sk.joints[0].name == "Hips");
  CHECK(sk.joints[2].name == "Arm.L");
  CHECK(sk.joints[3].name == "mixamorig:Hand#1");
  CHECK(sk.joints[3].parent == 2);
  CHECK(sk.joints[4].parent == 0);
  CHECK(sk.rotation_order_name(0) == "ZXY");
  CHECK(sk.rotation_order_name(1) == "XYZ");
  CHECK(sk.rotation_order_name(2) == "ZYX");
  CHECK(sk.rotation_order_name(3) == "YZX");
  CHECK(sk.rotation_order_name(4) == "YXZ");
  CHECK(sk.rotation_order_name(5) == "XZY");
  CHECK(sk.joints[3].has_end_site == o.end_sites);
  if (o.end_sites) CHECK(sk.joints[5].end_site.isApprox(Eigen::Vector3f(0, 0, 3)));
  const int base = o.root_positions ? 3 : 0;
  // Rotation channel indices per joint in file order.
  const std::array<std::array<int, 3>, 6> rot_idx{{{base + 0, base + 1, base + 2},
                                                   {base + 3, base + 4, base + 5},
                                                   {base + 6, base + 7, base + 8},
                                                   {base + 12, base + 13, base + 14},
                                                   {base + 15, base + 16, base + 17},
                                                   {base + 18, base + 19, base + 20}}};
  for (int f = 0; f < m.frames; ++f) {
    for (int j = 0; j < 6; ++j) {
      std::array<float, 3> deg;
      for (int k = 0; k < 3; ++k) deg[k] = static_cast<float>(dialect_value(f, rot_idx[j][k], false));
      const Eigen::Quaternionf want = saae::euler_to_quat(deg, sk.rotation_order(j));
      CHECK(rot_distance(m.rotation(f, j), want) < 1e-6);
    }
    // Root: positions replace the OFFSET when present.
    if (o.root_positions) {
      for (int k = 0; k < 3; ++k)
        CHECK(m.translation(f, 0)[k] == Approx(dialect_value(f, k, true)).margin(1e-5));
    } else {
      CHECK(m.translation(f, 0).isApprox(Eigen::Vector3f(1, 2, 3)));
    }
    // Arm.L has position channels after its rotations: they replace OFFSET.
    for (int k = 0; k < 3; ++k)
      CHECK(m.translation(f, 2)[k] == Approx(dialect_value(f, base + 9 + k, true)).margin(1e-5));
    CHECK(m.translation(f, 1).isApprox(Eigen::Vector3f(0, 10, 0.5f)));
    CHECK(m.translation(f, 5).isApprox(Eigen::Vector3f(0, -9, 1)));
  }
}

}  // namespace

TEST_CASE("BVH dialect: LF, spaces, End Sites, root positions", "[bvh]") {
  DialectOptions o;
  auto r = saae::parse_bvh(dialect_bvh(o), "lf.bvh");
  check_dialect_motion(r.motion, o);
  CHECK(r.warnings.empty());
  CHECK(r.motion.frame_time == Approx(0.0333333));
}

TEST_CASE("BVH dialect: CRLF, tabs, trailing spaces, no final newline", "[bvh]") {
  DialectOptions o;
  o.eol = "\r\n";
  o.sep = "\t";
  o.trailing_spaces = true;
  o.final_newline = false;
  auto r = saae::parse_bvh(dialect_bvh(o), "crlf.bvh");
  check_dialect_motion(r.motion, o);
  CHECK(r.warnings.empty());
}

TEST_CASE("BVH dialect: mixed line endings, blank lines, exponents, Frame Time .0083333", "[bvh]") {
  DialectOptions o;
  o.eol = "mixed";
  o.exponents = true;
  o.frame_time = ".0083333";
  o.frames_sep = " \t  \t";
  o.frames = 7;
  auto r = saae::parse_bvh(dialect_bvh(o), "mixed.bvh");
  check_dialect_motion(r.motion, o);
  CHECK(r.motion.frame_time == Approx(0.0083333f));
  CHECK(r.motion.fps() == Approx(120.0).epsilon(1e-4));
}

TEST_CASE("BVH dialect: root without position channels, no End Sites", "[bvh]") {
  DialectOptions o;
  o.root_positions = false;
  o.end_sites = false;
  auto r = saae::parse_bvh(dialect_bvh(o), "noroot.bvh");
  check_dialect_motion(r.motion, o);
  CHECK(r.motion.skeleton.channel_count() == 21);
}

TEST_CASE("BVH dialect: all variants give the same world positions", "[bvh]") {
  DialectOptions a;
  DialectOptions b;
  b.eol = "mixed";
  b.sep = "\t \t";
  b.exponents = true;
  b.trailing_spaces = true;
  b.final_newline = false;
  const auto pa = saae::world_positions(saae::parse_bvh(dialect_bvh(a), "a.bvh").motion);
  const auto pb = saae::world_positions(saae::parse_bvh(dialect_bvh(b), "b.bvh").motion);
  REQUIRE(pa.size() == pb.size());
  for (size_t i = 0; i < pa.size(); ++i) CHECK((pa[i] - pb[i]).norm() < 1e-4f);
}

TEST_CASE("BVH dialect: partial position channels take the missing axes from OFFSET", "[bvh]") {
  const std::string text =
      "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Zposition Yrotation\n"
      " JOINT c\n {\n  OFFSET 1 2 3\n  CHANNELS 4 Yposition Zrotation Xrotation Yrotation\n"
      "  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.04\n"
      "5 6 90 -7 30 0 0\n";
  auto r = saae::parse_bvh(text, "partial.bvh");
  const auto& m = r.motion;
  CHECK(m.translation(0, 0).isApprox(Eigen::Vector3f(5, 0, 6)));
  CHECK(m.translation(0, 1).isApprox(Eigen::Vector3f(1, -7, 3)));
  // Root: 90 degrees about Y only.
  CHECK(rot_distance(m.rotation(0, 0), Eigen::Quaternionf(Eigen::AngleAxisf(float(M_PI / 2), Eigen::Vector3f::UnitY()))) < 1e-6);
  // Child: 30 degrees about Z then zero about X and Y.
  CHECK(rot_distance(m.rotation(0, 1), Eigen::Quaternionf(Eigen::AngleAxisf(float(M_PI / 6), Eigen::Vector3f::UnitZ()))) < 1e-6);
  CHECK(m.frame_time == Approx(0.04));
}

TEST_CASE("BVH frames: more lines than declared are ignored with a warning", "[bvh]") {
  DialectOptions o;
  o.extra_lines = 3;
  auto r = saae::parse_bvh(dialect_bvh(o), "extra.bvh");
  check_dialect_motion(r.motion, o);
  REQUIRE(r.warnings.size() == 1);
  CHECK_THAT(r.warnings[0], Catch::Contains("extra.bvh:") && Catch::Contains("3 frame lines beyond Frames: 5"));
}

TEST_CASE("BVH frames: lenient reading keeps the complete frames of a truncated file", "[bvh]") {
  DialectOptions o;
  o.frames = 6;
  std::string text = dialect_bvh(o);
  // Declare 9 frames and cut the last line in half.
  text.replace(text.find("Frames: 6"), 9, "Frames: 9");
  text.resize(text.size() - 40);
  CHECK_THROWS_WITH(saae::parse_bvh(text, "cut.bvh"), Catch::Contains("frame 6 has"));
  saae::BvhReadOptions lenient;
  lenient.lenient = true;
  auto r = saae::parse_bvh(text, "cut.bvh", lenient);
  CHECK(r.motion.frames == 5);
  REQUIRE(r.warnings.size() == 1);
  CHECK_THAT(r.warnings[0], Catch::Contains("kept the 5 complete frames"));
  DialectOptions five = o;
  five.frames = 5;
  check_dialect_motion(r.motion, five);

  // A whole-line shortfall: 6 lines for 9 declared.
  std::string whole = dialect_bvh(o);
  whole.replace(whole.find("Frames: 6"), 9, "Frames: 9");
  CHECK_THROWS_WITH(saae::parse_bvh(whole, "short.bvh"),
                    Catch::Contains("declares 9 frames but the file ends after 6"));
  auto r2 = saae::parse_bvh(whole, "short.bvh", lenient);
  CHECK(r2.motion.frames == 6);
  CHECK_THAT(r2.warnings.at(0), Catch::Contains("kept the 6 complete frames"));
}
