// core/synthesis/ground_path.h: a path on the ground for a clip to follow:
// the points a user gives, the smooth curve through them, and the curve the
// body's root travels along.
//
// Points are (x, z) on the ground plane (Y up), in the data's units. The
// curve through them is a centripetal Catmull-Rom spline (Yuksel et al.
// 2011): unlike the uniform one it never loops or cusps between points that
// are unevenly spaced, and it passes through every point. It is sampled
// densely and uniformly by arc length, so that "the point s units along
// the path" is a table look-up.
//
// A body does not turn on the spot at a sharp corner: a walker rounds it
// over a step or two. So the curve the root travels is the drawn curve
// low-passed along its length by a Gaussian whose deviation is a corner
// radius (round_corners): a gentle curve is left as it is, a 90-degree
// corner is cut by about half a deviation. Headings are yaws about +Y as
// core/data/features.h measures them: a body facing +Z has heading 0, one
// facing +X heading pi/2.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace saae {

// A point on the ground: world x and z.
struct PathPoint {
  float x = 0;
  float z = 0;
};

// A curve sampled uniformly by arc length: points[i] lies `spacing` * i
// units along it (the last one at `length`), heading[i] is its direction
// there (unwrapped, so that it changes continuously).
struct GroundPath {
  std::vector<Eigen::Vector2d> points;  // (x, z)
  std::vector<double> heading;          // radians, atan2(dx, dz)
  double spacing = 1;
  double length = 0;
};

// The centripetal Catmull-Rom curve through `points`, sampled every
// `spacing` units (> 0). Consecutive repeated points are dropped. Throws
// saae::Error when fewer than two distinct points remain.
GroundPath catmull_rom_path(const std::vector<PathPoint>& points, double spacing);

// The curve low-passed along its length by a Gaussian of deviation
// `radius` units (past its ends it continues straight on along its end
// directions, so the ends stay where they are and keep their headings),
// resampled uniformly again.
// radius <= 0 returns it as it is.
GroundPath round_corners(const GroundPath& path, double radius);

// The point `s` units along the path; past its ends the path goes on
// straight along its first or last direction.
Eigen::Vector2d path_point(const GroundPath& path, double s);
// The heading at `s` (held past the ends).
double path_heading(const GroundPath& path, double s);

// The horizontal distance from (x, z) to the nearest point of the path.
double distance_to_path(const GroundPath& path, const Eigen::Vector2d& p);

// `text` read whole as a number; NaN when it is not one (or has more after
// it). The path's points and the clip plan's fields (core/synthesis/clip_plan.h)
// are read with it.
double whole_number(const std::string& text);

// Reads "x,z x,z ...": points separated by spaces (or ';'), each two numbers
// joined by a comma. Throws saae::Error naming the point that is wrong, and
// when fewer than two points are given.
std::vector<PathPoint> parse_path_points(const std::string& text);

// Reads a path file: JSON, either {"points": [[x, z], ...]} or the bare
// array, each point [x, z] or {"x": .., "z": ..}. Throws saae::Error naming
// the file (and line:col for bad JSON).
std::vector<PathPoint> read_path_file(const std::string& file);
// The same from JSON text; `name` is used in messages.
std::vector<PathPoint> parse_path_json(const std::string& text, const std::string& name);
// The points as the JSON that read_path_file reads.
std::string path_to_json(const std::vector<PathPoint>& points);

// "--path" as the command line takes it: a file when `arg` names one that
// exists or ends in ".json", else points in text.
std::vector<PathPoint> path_from_argument(const std::string& arg);

}  // namespace saae
