#include "core/path/path_fit.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "core/data/features.h"
#include "core/eval/metrics.h"
#include "core/motion/foot_contacts.h"
#include "core/motion/kinematics.h"

namespace saae {

namespace {

constexpr double kTurnDegreesPerSecond = 25;
constexpr double kStraightDegreesPerSecond = 8;
constexpr float kTravelSmoothSeconds = 0.35f;

// The root's ground track (y = 0), frame by frame.
std::vector<Eigen::Vector3f> root_track(const std::vector<Eigen::Vector3f>& world, int joints,
                                        int root, int frames) {
  std::vector<Eigen::Vector3f> t(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    const Eigen::Vector3f& p = world[static_cast<std::size_t>(f) * joints + root];
    t[static_cast<std::size_t>(f)] = Eigen::Vector3f(p.x(), 0, p.z());
  }
  return t;
}

// Speed per frame (units per second) of a low-passed track.
std::vector<double> track_speed(const std::vector<Eigen::Vector3f>& track, float fps) {
  const std::vector<Eigen::Vector3f> q = smooth_track(track, fps, kTravelSmoothSeconds);
  const int F = static_cast<int>(q.size());
  std::vector<double> v(static_cast<std::size_t>(F), 0.0);
  for (int f = 0; f < F; ++f) {
    const int a = std::max(0, f - 1), b = std::min(F - 1, f + 1);
    if (b > a)
      v[static_cast<std::size_t>(f)] =
          (q[static_cast<std::size_t>(b)] - q[static_cast<std::size_t>(a)]).norm() * fps / (b - a);
  }
  return v;
}

// Which frames move: faster than a fifth of the clip's fastest.
std::vector<bool> moving_frames(const std::vector<double>& speed) {
  const double top = speed.empty() ? 0 : *std::max_element(speed.begin(), speed.end());
  std::vector<bool> moving(speed.size(), false);
  for (std::size_t f = 0; f < speed.size(); ++f) moving[f] = top > 0 && speed[f] > 0.2 * top;
  return moving;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The top of the trunk: a joint named Head, else the highest in the rest pose.
int head_joint(const Skeleton& skeleton) {
  for (int j = 0; j < skeleton.joint_count(); ++j)
    if (lower(skeleton.joints[static_cast<std::size_t>(j)].name).find("head") != std::string::npos)
      return j;
  const Motion rest = make_rest_motion(skeleton, 1, 1.0f);
  const std::vector<Eigen::Vector3f> p = world_positions(rest);
  int best = 0;
  for (int j = 1; j < skeleton.joint_count(); ++j)
    if (p[static_cast<std::size_t>(j)].y() > p[static_cast<std::size_t>(best)].y()) best = j;
  return best;
}

// Runs of true frames, each widened by `pad` frames either side (merged
// where they then meet).
std::vector<std::pair<int, int>> runs_of(const std::vector<bool>& on, int pad) {
  std::vector<std::pair<int, int>> out;
  const int F = static_cast<int>(on.size());
  for (int f = 0; f < F;) {
    if (!on[static_cast<std::size_t>(f)]) {
      ++f;
      continue;
    }
    int g = f;
    while (g + 1 < F && on[static_cast<std::size_t>(g + 1)]) ++g;
    const int a = std::max(0, f - pad), b = std::min(F - 1, g + pad);
    if (!out.empty() && a <= out.back().second + 1)
      out.back().second = b;
    else
      out.emplace_back(a, b);
    f = g + 1;
  }
  return out;
}

// Foot skating over runs of frames, weighted by their lengths.
double skating_over(const Motion& m, const std::vector<std::pair<int, int>>& runs) {
  double sum = 0, frames = 0;
  for (const auto& [a, b] : runs) {
    if (b - a + 1 < 4) continue;
    const Plausibility p = plausibility(motion_frames(m, a, b - a + 1));
    sum += p.foot_skating * (b - a + 1);
    frames += b - a + 1;
  }
  return frames > 0 ? sum / frames : 0;
}

}  // namespace

int body_root(const Skeleton& skeleton) {
  std::vector<int> children(static_cast<std::size_t>(skeleton.joint_count()), 0);
  for (const Joint& j : skeleton.joints)
    if (j.parent >= 0) ++children[static_cast<std::size_t>(j.parent)];
  for (int j = 0; j < skeleton.joint_count(); ++j)
    if (children[static_cast<std::size_t>(j)] > 1) return j;
  return 0;
}

double clip_pace(const Motion& m) {
  if (m.frames < 2) return 0;
  const int root = body_root(m.skeleton);
  const std::vector<double> speed =
      track_speed(root_track(world_positions(m), m.joint_count(), root, m.frames), m.fps());
  const std::vector<bool> moving = moving_frames(speed);
  std::vector<double> v;
  for (std::size_t f = 0; f < speed.size(); ++f)
    if (moving[f]) v.push_back(speed[f]);
  return quantile(v, 0.5);
}

PathFit measure_path_fit(const Motion& m, const std::vector<PathPoint>& path,
                         std::optional<float> floor) {
  PathFit fit;
  const Skeleton& sk = m.skeleton;
  fit.body_height = rest_height(sk);
  const GroundPath curve = catmull_rom_path(path, std::max(1e-6, fit.body_height / 200));
  fit.path_length = curve.length;
  fit.seconds = m.duration();
  if (m.frames == 0) return fit;
  const int J = m.joint_count(), F = m.frames, root = body_root(sk), head = head_joint(sk);
  const float fps = m.fps();
  const std::vector<Eigen::Vector3f> world = world_positions(m);
  const std::vector<Eigen::Vector3f> track = root_track(world, J, root, F);
  std::vector<double> dist(static_cast<std::size_t>(F));
  for (int f = 0; f < F; ++f) {
    const Eigen::Vector3f& p = track[static_cast<std::size_t>(f)];
    dist[static_cast<std::size_t>(f)] = distance_to_path(curve, Eigen::Vector2d(p.x(), p.z()));
  }
  fit.median_distance = quantile(dist, 0.5);
  fit.max_distance = *std::max_element(dist.begin(), dist.end());
  fit.end_distance =
      (Eigen::Vector2d(track.back().x(), track.back().z()) - curve.points.back()).norm();
  fit.pace = clip_pace(m);

  // Heading of the root, unwrapped and low-passed, and its rate.
  std::vector<float> heading(static_cast<std::size_t>(F));
  std::vector<Eigen::Quaternionf> rot;
  std::vector<Eigen::Vector3f> pos;
  for (int f = 0; f < F; ++f) {
    forward_kinematics(m, f, pos, &rot);
    float h = heading_of(rot[static_cast<std::size_t>(root)]);
    if (f > 0) {
      const float prev = heading[static_cast<std::size_t>(f - 1)];
      h = prev + static_cast<float>(std::remainder(static_cast<double>(h - prev), 2.0 * M_PI));
    }
    heading[static_cast<std::size_t>(f)] = h;
  }
  const std::vector<float> smooth = smooth_values(heading, fps, 0.2f);
  const std::vector<bool> moving = moving_frames(track_speed(track, fps));
  std::vector<bool> turning(static_cast<std::size_t>(F), false),
      straight(static_cast<std::size_t>(F), false);
  std::vector<double> rate(static_cast<std::size_t>(F), 0.0);
  for (int f = 0; f < F; ++f) {
    const int a = std::max(0, f - 1), b = std::min(F - 1, f + 1);
    if (b > a)
      rate[static_cast<std::size_t>(f)] =
          (smooth[static_cast<std::size_t>(b)] - smooth[static_cast<std::size_t>(a)]) * fps /
          (b - a) * 180 / M_PI;
    const double r = std::abs(rate[static_cast<std::size_t>(f)]);
    turning[static_cast<std::size_t>(f)] = r > kTurnDegreesPerSecond;
    straight[static_cast<std::size_t>(f)] =
        moving[static_cast<std::size_t>(f)] && r < kStraightDegreesPerSecond;
    fit.turn_frames += turning[static_cast<std::size_t>(f)] ? 1 : 0;
  }
  const int pad = static_cast<int>(std::lround(0.25 * fps));
  fit.turn_skating = skating_over(m, runs_of(turning, pad));
  fit.moving_skating = skating_over(m, runs_of(straight, 0));

  // The trunk's sideways lean: the pelvis-to-head line's angle from the
  // vertical towards the body's left, signed into the turn (a turn to the
  // left raises the heading).
  double out_sum = 0, straight_sum = 0;
  int out_n = 0, straight_n = 0;
  for (int f = 0; f < F; ++f) {
    const std::size_t i = static_cast<std::size_t>(f);
    const Eigen::Vector3f trunk = world[i * J + head] - world[i * J + root];
    const double h = heading[i];
    const Eigen::Vector3d left(std::cos(h), 0, -std::sin(h));
    const double side = trunk.cast<double>().dot(left), up = trunk.y();
    const double lean_left = std::atan2(side, std::max(1e-9, up)) * 180 / M_PI;
    if (turning[i]) {
      out_sum += rate[i] > 0 ? -lean_left : lean_left;
      ++out_n;
    } else if (straight[i]) {
      straight_sum += std::abs(lean_left);
      ++straight_n;
    }
  }
  fit.turn_lean_out = out_n > 0 ? out_sum / out_n : 0;
  fit.straight_lean = straight_n > 0 ? straight_sum / straight_n : 0;

  const float ground = floor.value_or(0.0f);
  double lowest = 1e30;
  for (const Leg& leg : find_legs(sk))
    for (int f = 0; f < F; ++f)
      for (int j : {leg.ankle, leg.toe})
        lowest = std::min(
            lowest, static_cast<double>(world[static_cast<std::size_t>(f) * J + j].y() - ground));
  fit.lowest_foot = lowest < 1e29 ? lowest : 0;
  return fit;
}

}  // namespace saae
