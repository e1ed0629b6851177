// Malformed BVH files: each is refused with "name:line:col: message" and no
// result. The texts are small literals so the expected line and column can
// be read off them.
#include <catch2/catch.hpp>

#include <cstdint>

#include "core/formats/bvh.h"
#include "tests/core/bvh_fixtures.h"
#include "core/base/error.h"

namespace {

// A valid two-joint file; cases below edit one thing in it.
// Line numbers:  1 HIERARCHY, 2 ROOT, 3 {, 4 OFFSET, 5 CHANNELS, 6 JOINT,
// 7 {, 8 OFFSET, 9 CHANNELS, 10 End Site, 11 {, 12 OFFSET, 13 }, 14 }, 15 },
// 16 MOTION, 17 Frames, 18 Frame Time, 19.. frames.
std::string base(const std::string& frames_line = "Frames: 2",
                 const std::string& data = "1 2 3 10 20 30 1 2 3\n4 5 6 40 50 60 4 5 6\n") {
  return "HIERARCHY\n"
         "ROOT Hips\n"
         "{\n"
         "  OFFSET 0 0 0\n"
         "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
         "  JOINT Spine\n"
         "  {\n"
         "    OFFSET 0 5 0\n"
         "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
         "    End Site\n"
         "    {\n"
         "      OFFSET 0 3 0\n"
         "    }\n"
         "  }\n"
         "}\n"
         "MOTION\n" +
         frames_line + "\nFrame Time: 0.033333\n" + data;
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  REQUIRE(at != std::string::npos);
  s.replace(at, from.size(), to);
  return s;
}

// The message of the error parse_bvh throws (fails the test if none).
std::string error_of(const std::string& text, bool lenient = false) {
  saae::BvhReadOptions o;
  o.lenient = lenient;
  try {
    saae::parse_bvh(text, "bad.bvh", o);
  } catch (const saae::Error& e) {
    return e.what();
  }
  FAIL("no error thrown");
  return {};
}

}  // namespace

TEST_CASE("BVH errors: the base fixture itself is valid", "[bvh]") {
  auto r = saae::parse_bvh(base(), "good.bvh");
  CHECK(r.motion.frames == 2);
  CHECK(r.motion.joint_count() == 2);
}

TEST_CASE("BVH errors: truncated motion is refused at the end of the file", "[bvh]") {
  const std::string line = "1.5 2.5 3.5 10.5 20.5 30.5 1.5 2.5 3.5\n";
  const std::string msg = error_of(base("Frames: 3", line + line));
  CHECK_THAT(msg, Catch::StartsWith("bad.bvh:21:1: ") && Catch::Contains("declares 3 frames but the file ends after 2"));
}

TEST_CASE("BVH errors: a short frame line", "[bvh]") {
  const std::string msg = error_of(base("Frames: 2", "1 2 3 10 20 30 1 2 3\n4 5 6 40 50 60 4 5\n7 8 9 1 1 1 1 1 1\n"));
  CHECK_THAT(msg, Catch::StartsWith("bad.bvh:20:19: ") && Catch::Contains("frame 2 has 8 values") &&
                      Catch::Contains("9 channels"));
  // Lenient mode does not excuse a short line in the middle of the data.
  CHECK_THAT(error_of(base("Frames: 3", "1 2 3 10 20 30 1 2 3\n4 5 6 40 50 60 4 5\n7 8 9 1 1 1 1 1 1\n"), true),
             Catch::Contains("bad.bvh:20:19"));
}

TEST_CASE("BVH errors: a frame line with too many values", "[bvh]") {
  CHECK_THAT(error_of(base("Frames: 2", "1 2 3 10 20 30 1 2 3 9\n4 5 6 40 50 60 4 5 6\n")),
             Catch::StartsWith("bad.bvh:19:") && Catch::Contains("more values than the 9 channels"));
}

TEST_CASE("BVH errors: a non-numeric token", "[bvh]") {
  CHECK_THAT(error_of(base("Frames: 2", "1 2 3 10 20 30 1 2 3\n4 5 6 4x0 50 60 4 5 6\n")),
             Catch::StartsWith("bad.bvh:20:7: ") && Catch::Contains("non-numeric value '4x0'"));
  CHECK_THAT(error_of(base("Frames: 2", "1 2 3 10 20 30 1 2 3\n4 5 6 nan 50 60 4 5 6\n")),
             Catch::StartsWith("bad.bvh:20:7: "));
  CHECK_THAT(error_of(replaced(base(), "OFFSET 0 5 0", "OFFSET 0 five 0")),
             Catch::StartsWith("bad.bvh:8:14: ") && Catch::Contains("expected a number in OFFSET"));
  CHECK_THAT(error_of(replaced(base(), "Frame Time: 0.033333", "Frame Time: fast")),
             Catch::StartsWith("bad.bvh:18:13: "));
}

TEST_CASE("BVH errors: unbalanced braces", "[bvh]") {
  // A missing closing brace: MOTION arrives inside the root.
  CHECK_THAT(error_of(replaced(base(), "  }\n}\nMOTION", "  }\nMOTION")),
             Catch::StartsWith("bad.bvh:15:1: ") && Catch::Contains("unbalanced braces"));
  // One closing brace too many.
  CHECK_THAT(error_of(replaced(base(), "}\nMOTION", "}\n}\nMOTION")),
             Catch::StartsWith("bad.bvh:16:1: ") && Catch::Contains("unbalanced braces"));
  // The file ends inside the hierarchy.
  CHECK_THAT(error_of(base().substr(0, base().find("  }\n}\n"))), Catch::Contains("unbalanced braces"));
}

TEST_CASE("BVH errors: negative and absurd frame counts", "[bvh]") {
  CHECK_THAT(error_of(base("Frames: -4")), Catch::StartsWith("bad.bvh:17:9: ") && Catch::Contains("negative"));
  CHECK_THAT(error_of(base("Frames: 99999999999")), Catch::StartsWith("bad.bvh:17:9: ") && Catch::Contains("absurd"));
  // Far more frames than the bytes that follow could hold: refused before
  // anything is allocated, also in lenient mode's strict sibling.
  CHECK_THAT(error_of(base("Frames: 5000000")),
             Catch::StartsWith("bad.bvh:17:9: ") && Catch::Contains("cannot fit"));
  CHECK_THAT(error_of(base("Frames: lots")), Catch::Contains("expected a frame count"));
}

TEST_CASE("BVH errors: missing HIERARCHY or MOTION", "[bvh]") {
  CHECK_THAT(error_of(base().substr(10)), Catch::StartsWith("bad.bvh:1:1: ") && Catch::Contains("expected 'HIERARCHY'"));
  CHECK_THAT(error_of(replaced(base(), "MOTION\n", "")),
             Catch::StartsWith("bad.bvh:16:1: ") && Catch::Contains("expected 'MOTION'"));
  CHECK_THAT(error_of(""), Catch::StartsWith("bad.bvh:1:1: "));
}

TEST_CASE("BVH errors: unknown channel names and CHANNELS count mismatches", "[bvh]") {
  CHECK_THAT(error_of(replaced(base(), "3 Zrotation Xrotation", "3 Zrotation Wrotation")),
             Catch::StartsWith("bad.bvh:9:26: ") && Catch::Contains("unknown channel 'Wrotation'"));
  CHECK_THAT(error_of(replaced(base(), "CHANNELS 3 Zrotation", "CHANNELS 4 Zrotation")),
             Catch::StartsWith("bad.bvh:9:") && Catch::Contains("declares 4 channels but lists 3"));
  CHECK_THAT(error_of(replaced(base(), "CHANNELS 3 Zrotation", "CHANNELS 2 Zrotation")),
             Catch::StartsWith("bad.bvh:9:") && Catch::Contains("declares 2 channels but lists more"));
  CHECK_THAT(error_of(replaced(base(), "CHANNELS 3 Zrotation", "CHANNELS 7 Zrotation")),
             Catch::Contains("CHANNELS count 7 is not between 0 and 6"));
  CHECK_THAT(error_of(replaced(base(), "3 Zrotation Xrotation", "3 Zrotation Zrotation")),
             Catch::Contains("listed twice"));
}

TEST_CASE("BVH errors: too many joints are refused", "[bvh]") {
  std::string text = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int i = 0; i < 1100; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n}\n";
  text += "}\nMOTION\nFrames: 0\nFrame Time: 0.03\n";
  CHECK_THAT(error_of(text), Catch::Contains("more than 1024 joints"));
}

TEST_CASE("BVH errors: the message names the file given to load_bvh", "[bvh]") {
  CHECK_THROWS_WITH(saae::load_bvh("/nonexistent/walk.bvh"), Catch::Contains("/nonexistent/walk.bvh"));
}

TEST_CASE("BVH errors: every truncation and random damage parses or throws saae::Error", "[bvh]") {
  // Nothing but a clean result or saae::Error may come out of damaged text:
  // no crash, no other exception, no result whose arrays disagree in size.
  saae::test::DialectOptions o;
  o.frames = 3;
  const std::string good = saae::test::dialect_bvh(o);
  auto check = [](const std::string& text) {
    try {
      const auto r = saae::parse_bvh(text, "damaged.bvh");
      const size_t n = static_cast<size_t>(r.motion.frames) * r.motion.joint_count();
      CHECK(r.motion.rotations.size() == n);
      CHECK(r.motion.translations.size() == n);
    } catch (const saae::Error& e) {
      CHECK_THAT(e.what(), Catch::StartsWith("damaged.bvh:"));
    }
  };
  int refused = 0;
  for (size_t len = 0; len < good.size(); ++len) {
    try {
      saae::parse_bvh(good.substr(0, len), "cut.bvh");
    } catch (const saae::Error&) {
      ++refused;
    }
    check(good.substr(0, len));
  }
  // Cuts inside the hierarchy or a frame line must be refused.
  CHECK(refused > static_cast<int>(good.size()) * 9 / 10);
  std::uint32_t seed = 12345;
  auto next = [&seed]() { return seed = seed * 1664525u + 1013904223u; };
  const char junk[] = {' ', '\n', '\r', '\t', '{', '}', '-', '.', 'e', '9', 'x', '\0'};
  for (int i = 0; i < 400; ++i) {
    std::string t = good;
    for (int k = 0; k < 3; ++k) t[next() % t.size()] = junk[next() % sizeof junk];
    check(t);
  }
}
