// The ground path: the Catmull-Rom curve through a user's points, its
// rounded corners, and reading points from text and JSON.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/synthesis/ground_path.h"
#include "tests/test_paths.h"

using saae::GroundPath;
using saae::PathPoint;

TEST_CASE("a ground path passes through its points at their distances along it", "[path]") {
  const GroundPath line = saae::catmull_rom_path({{0, 0}, {0, 300}}, 1.0);
  CHECK(line.length == Approx(300).epsilon(1e-6));
  CHECK(line.heading.front() == Approx(0).margin(1e-9));  // along +Z: heading 0
  CHECK(saae::path_point(line, 120).y() == Approx(120).epsilon(1e-6));
  // Past the end it goes on straight.
  CHECK(saae::path_point(line, 310).y() == Approx(310).epsilon(1e-6));

  // Along +X the heading is pi/2, as features.h measures a body's.
  const GroundPath east = saae::catmull_rom_path({{0, 0}, {100, 0}}, 1.0);
  CHECK(east.heading.front() == Approx(M_PI / 2));

  // A curve through uneven points passes through each of them.
  const std::vector<PathPoint> pts{{0, 0}, {50, 200}, {60, 210}, {300, 100}};
  const GroundPath c = saae::catmull_rom_path(pts, 0.5);
  for (const PathPoint& p : pts) CHECK(saae::distance_to_path(c, {p.x, p.z}) < 0.3);
  // It is longer than the straight legs between them would be only a bit,
  // and never shorter (a centripetal curve does not cusp or loop).
  double legs = 0;
  for (std::size_t i = 1; i < pts.size(); ++i)
    legs += std::hypot(pts[i].x - pts[i - 1].x, pts[i].z - pts[i - 1].z);
  CHECK(c.length >= legs - 1e-6);
  CHECK(c.length < 1.2 * legs);
  // The headings change continuously, unwrapped.
  for (std::size_t i = 1; i < c.heading.size(); ++i)
    CHECK(std::abs(c.heading[i] - c.heading[i - 1]) < 0.5);
}

TEST_CASE("round_corners cuts a sharp corner by about half its radius and keeps the ends",
          "[path]") {
  const GroundPath corner = saae::catmull_rom_path({{0, 0}, {0, 300}, {300, 300}}, 1.0);
  const GroundPath round = saae::round_corners(corner, 40.0);
  CHECK((round.points.front() - corner.points.front()).norm() < 1.0);
  CHECK((round.points.back() - corner.points.back()).norm() < 1.0);
  // The corner is cut: the rounded curve passes 0.15 to 0.8 radii from
  // the corner point (0.56 would be a Gaussian's cut of a sharp right
  // angle; the Catmull-Rom curve already rounds it a little).
  const double cut = saae::distance_to_path(round, {0, 300});
  CHECK(cut > 0.15 * 40);
  CHECK(cut < 0.8 * 40);
  // It turns the 90 degrees gradually: no sample-to-sample jump over 2 degrees.
  for (std::size_t i = 1; i < round.heading.size(); ++i)
    CHECK(std::abs(round.heading[i] - round.heading[i - 1]) < 2 * M_PI / 180);
  // (The drawn curve itself swings a little past the corner's 90 degrees
  // before it straightens, as a spline through a corner does.)
  CHECK(round.heading.back() - round.heading.front() == Approx(M_PI / 2).margin(0.1));
  // A straight path is left as it is.
  const GroundPath line = saae::catmull_rom_path({{0, 0}, {0, 300}}, 1.0);
  CHECK(saae::round_corners(line, 40.0).length == Approx(300).epsilon(1e-3));
}

TEST_CASE("path points are read from text and JSON, and bad ones are named", "[path]") {
  const auto p = saae::parse_path_points("0,0  10.5,-3;20,4");
  REQUIRE(p.size() == 3);
  CHECK(p[1].x == 10.5f);
  CHECK(p[1].z == -3.0f);
  const auto refused = [](const std::string& text, const std::string& says) {
    try {
      saae::parse_path_points(text);
      FAIL("accepted " + text);
    } catch (const saae::Error& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(says) != std::string::npos);
    }
  };
  refused("0,0 1,x", "point 2 '1,x'");
  refused("0,0 1,2,3", "point 2");
  refused("0,0", "at least two points");
  CHECK_THROWS_AS(saae::catmull_rom_path({{1, 1}, {1, 1}}, 1.0), saae::Error);

  const auto dir = saae::test::scratch_dir("ground_path_json");
  const std::string file = (dir / "path.json").string();
  saae::write_file_atomic(file, saae::path_to_json(p));
  const auto back = saae::path_from_argument(file);
  REQUIRE(back.size() == 3);
  CHECK(back[2].x == 20.0f);
  CHECK(back[2].z == 4.0f);
  CHECK(saae::parse_path_json("[{\"x\": 1, \"z\": 2}, [3, 4]]", "p").at(1).z == 4.0f);
  const std::string bad = (dir / "bad.json").string();
  saae::write_file_atomic(bad, "{\"points\": [[0, 0],\n  [1, ]]}");
  try {
    saae::read_path_file(bad);
    FAIL("bad JSON accepted");
  } catch (const saae::Error& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).find(bad + ":2:") != std::string::npos);
  }
  try {
    saae::parse_path_json("{\"points\": [[0, 0], [1, \"a\"]]}", "p.json");
    FAIL("a string coordinate accepted");
  } catch (const saae::Error& e) {
    CHECK(std::string(e.what()).find("p.json: point 2") != std::string::npos);
  }
}
