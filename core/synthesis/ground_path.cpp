#include "core/synthesis/ground_path.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/base/atomic_file.h"
#include "core/base/error.h"

namespace saae {

namespace {

using Vec2 = Eigen::Vector2d;

// A polyline resampled every `spacing` units of its length, with the
// direction at each sample (central differences, unwrapped).
GroundPath resample(const std::vector<Vec2>& line, double spacing) {
  std::vector<double> along(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i)
    along[i] = along[i - 1] + (line[i] - line[i - 1]).norm();
  GroundPath out;
  out.spacing = spacing;
  out.length = along.back();
  const int n = std::max(2, static_cast<int>(std::ceil(out.length / spacing)) + 1);
  out.spacing = out.length / (n - 1);
  std::size_t seg = 0;
  for (int i = 0; i < n; ++i) {
    const double s = std::min(out.length, i * out.spacing);
    while (seg + 2 < line.size() && along[seg + 1] < s) ++seg;
    const double span = along[seg + 1] - along[seg];
    const double t = span > 0 ? std::clamp((s - along[seg]) / span, 0.0, 1.0) : 0.0;
    out.points.push_back(line[seg] + t * (line[seg + 1] - line[seg]));
  }
  out.heading.resize(out.points.size());
  for (std::size_t i = 0; i < out.points.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(out.points.size() - 1, i + 1);
    const Vec2 d = out.points[b] - out.points[a];
    double h = std::atan2(d.x(), d.y());
    if (i > 0) {
      // Unwrapped: the nearest turn of h to the heading before.
      const double prev = out.heading[i - 1];
      h = prev + std::remainder(h - prev, 2.0 * M_PI);
    }
    out.heading[i] = h;
  }
  return out;
}

// The line and column (from 1) of byte `at` of `text`.
std::string line_col(const std::string& text, std::size_t at) {
  int line = 1, col = 1;
  for (std::size_t i = 0; i < std::min(at, text.size()); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return std::to_string(line) + ":" + std::to_string(col);
}

}  // namespace

double whole_number(const std::string& text) {
  std::size_t used = 0;
  double v = std::nan("");
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  return used > 0 && used == text.size() ? v : std::nan("");
}

GroundPath catmull_rom_path(const std::vector<PathPoint>& given, double spacing) {
  if (!(spacing > 0)) throw Error("a path's sampling must be positive");
  std::vector<Vec2> p;
  for (const PathPoint& q : given) {
    const Vec2 v(q.x, q.z);
    if (!std::isfinite(v.x()) || !std::isfinite(v.y()))
      throw Error("a path point is not a finite number");
    if (p.empty() || (v - p.back()).norm() > 1e-9) p.push_back(v);
  }
  if (p.size() < 2) throw Error("a path needs at least two distinct points");
  // The ends continue the first and last legs, so the curve leaves the
  // first point and reaches the last one heading along them.
  std::vector<Vec2> c;
  c.push_back(2 * p[0] - p[1]);
  c.insert(c.end(), p.begin(), p.end());
  c.push_back(2 * p.back() - p[p.size() - 2]);
  std::vector<Vec2> line;
  for (std::size_t i = 1; i + 2 < c.size(); ++i) {
    const Vec2 &p0 = c[i - 1], &p1 = c[i], &p2 = c[i + 1], &p3 = c[i + 2];
    // Centripetal knots: t_{k+1} = t_k + |P_{k+1} - P_k|^(1/2).
    const auto knot = [](const Vec2& a, const Vec2& b) {
      return std::max(1e-9, std::sqrt((b - a).norm()));
    };
    const double t0 = 0, t1 = t0 + knot(p0, p1), t2 = t1 + knot(p1, p2), t3 = t2 + knot(p2, p3);
    // Enough pieces that each is well under the sampling.
    const int pieces = std::max(8, static_cast<int>(std::ceil(4 * (p2 - p1).norm() / spacing)));
    for (int k = i == 1 ? 0 : 1; k <= pieces; ++k) {
      const double t = t1 + (t2 - t1) * k / pieces;
      // Barry and Goldman's pyramid.
      const Vec2 a1 = (t1 - t) / (t1 - t0) * p0 + (t - t0) / (t1 - t0) * p1;
      const Vec2 a2 = (t2 - t) / (t2 - t1) * p1 + (t - t1) / (t2 - t1) * p2;
      const Vec2 a3 = (t3 - t) / (t3 - t2) * p2 + (t - t2) / (t3 - t2) * p3;
      const Vec2 b1 = (t2 - t) / (t2 - t0) * a1 + (t - t0) / (t2 - t0) * a2;
      const Vec2 b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3;
      line.push_back((t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2);
    }
  }
  return resample(line, spacing);
}

GroundPath round_corners(const GroundPath& path, double radius) {
  if (!(radius > 0) || path.points.size() < 3) return path;
  const int n = static_cast<int>(path.points.size());
  const int reach = static_cast<int>(std::ceil(3 * radius / path.spacing));
  std::vector<double> w(static_cast<std::size_t>(reach) + 1);
  for (int k = 0; k <= reach; ++k) {
    const double u = k * path.spacing / radius;
    w[static_cast<std::size_t>(k)] = std::exp(-0.5 * u * u);
  }
  // Past an end the curve goes on straight along its end's direction, so
  // that the rounded curve leaves and reaches its ends heading as the drawn
  // one does.
  const auto along = [](double h) { return Vec2(std::sin(h), std::cos(h)); };
  const auto at = [&](int i) -> Vec2 {
    if (i < 0) return path.points.front() + i * path.spacing * along(path.heading.front());
    if (i >= n)
      return path.points.back() + (i - (n - 1)) * path.spacing * along(path.heading.back());
    return path.points[static_cast<std::size_t>(i)];
  };
  std::vector<Vec2> line(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    Vec2 sum = Vec2::Zero();
    double total = 0;
    for (int k = -reach; k <= reach; ++k) {
      const double wk = w[static_cast<std::size_t>(std::abs(k))];
      sum += wk * at(i + k);
      total += wk;
    }
    line[static_cast<std::size_t>(i)] = sum / total;
  }
  return resample(line, path.spacing);
}

Eigen::Vector2d path_point(const GroundPath& path, double s) {
  const int n = static_cast<int>(path.points.size());
  if (s <= 0) {
    const double h = path.heading.front();
    return path.points.front() + s * Vec2(std::sin(h), std::cos(h));
  }
  if (s >= path.length) {
    const double h = path.heading.back();
    return path.points.back() + (s - path.length) * Vec2(std::sin(h), std::cos(h));
  }
  const double u = s / path.spacing;
  const int i = std::min(n - 2, static_cast<int>(u));
  const double t = u - i;
  return (1 - t) * path.points[i] + t * path.points[i + 1];
}

double path_heading(const GroundPath& path, double s) {
  const int n = static_cast<int>(path.heading.size());
  if (s <= 0) return path.heading.front();
  if (s >= path.length) return path.heading.back();
  const double u = s / path.spacing;
  const int i = std::min(n - 2, static_cast<int>(u));
  const double t = u - i;
  return (1 - t) * path.heading[i] + t * path.heading[i + 1];
}

double distance_to_path(const GroundPath& path, const Eigen::Vector2d& p) {
  double best = (p - path.points.front()).norm();
  for (std::size_t i = 0; i + 1 < path.points.size(); ++i) {
    const Vec2 a = path.points[i], d = path.points[i + 1] - a;
    const double len2 = d.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * d - p).norm());
  }
  return best;
}

std::vector<PathPoint> parse_path_points(const std::string& text) {
  std::string spaced = text;
  std::replace(spaced.begin(), spaced.end(), ';', ' ');
  std::stringstream ss(spaced);
  std::string item;
  std::vector<PathPoint> out;
  while (ss >> item) {
    const std::string where = "--path point " + std::to_string(out.size() + 1) + " '" + item + "'";
    const auto comma = item.find(',');
    if (comma == std::string::npos || item.find(',', comma + 1) != std::string::npos)
      throw Error(where +
                  ": expected x,z (two numbers joined by a comma, points separated by spaces)");
    const double x = whole_number(item.substr(0, comma)), z = whole_number(item.substr(comma + 1));
    if (!std::isfinite(x) || !std::isfinite(z))
      throw Error(where + ": x and z must be finite numbers");
    out.push_back({static_cast<float>(x), static_cast<float>(z)});
  }
  if (out.size() < 2)
    throw Error(
        "--path needs at least two points x,z (e.g. \"0,0 0,300 300,300\"), or a .json file");
  return out;
}

std::vector<PathPoint> parse_path_json(const std::string& text, const std::string& name) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(name + ":" + line_col(text, e.byte > 0 ? e.byte - 1 : 0) + ": not valid JSON");
  }
  const nlohmann::json* list = &doc;
  if (doc.is_object()) {
    if (!doc.contains("points")) throw Error(name + ": expected {\"points\": [[x, z], ...]}");
    list = &doc["points"];
  }
  if (!list->is_array()) throw Error(name + ": \"points\" must be an array of [x, z]");
  std::vector<PathPoint> out;
  for (const auto& item : *list) {
    const std::string where = name + ": point " + std::to_string(out.size() + 1);
    double x = std::nan(""), z = std::nan("");
    if (item.is_array() && item.size() == 2 && item[0].is_number() && item[1].is_number()) {
      x = item[0].get<double>();
      z = item[1].get<double>();
    } else if (item.is_object() && item.contains("x") && item.contains("z") &&
               item["x"].is_number() && item["z"].is_number()) {
      x = item["x"].get<double>();
      z = item["z"].get<double>();
    } else {
      throw Error(where + ": expected [x, z] or {\"x\": .., \"z\": ..} with numbers");
    }
    if (!std::isfinite(x) || !std::isfinite(z)) throw Error(where + ": x and z must be finite");
    out.push_back({static_cast<float>(x), static_cast<float>(z)});
  }
  if (out.size() < 2) throw Error(name + ": a path needs at least two points");
  return out;
}

std::vector<PathPoint> read_path_file(const std::string& file) {
  return parse_path_json(read_file(file), file);
}

std::string path_to_json(const std::vector<PathPoint>& points) {
  nlohmann::json list = nlohmann::json::array();
  for (const PathPoint& p : points) list.push_back({p.x, p.z});
  return nlohmann::json{{"points", list}}.dump() + "\n";
}

std::vector<PathPoint> path_from_argument(const std::string& arg) {
  std::error_code ec;
  const bool json = arg.size() >= 5 && arg.compare(arg.size() - 5, 5, ".json") == 0;
  if (json || std::filesystem::is_regular_file(arg, ec)) return read_path_file(arg);
  return parse_path_points(arg);
}

}  // namespace saae
