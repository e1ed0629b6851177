// core/synthesis/path_follow.cpp
//   1. the root's ground track, read off the features
//   2. the stand at the end and where the brake starts
//   3. the warp
//   4. the clip of a plan
#include "core/synthesis/path_follow.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/base/error.h"
#include "core/model/training_data.h"
#include "core/motion/foot_contacts.h"
#include "core/motion/foot_lock.h"

namespace saae {

namespace {

using Vec2 = Eigen::Vector2d;

// 1. Track -----------------------------------------------------------------

// The trajectory joint's ground track and heading, integrated from the
// features as features_to_motion does (from the origin, heading 0).
struct Track {
  std::vector<Eigen::Vector3f> ground;  // (x, 0, z) per frame
  std::vector<double> heading;
};

Track integrate_track(const FeatureMatrix& x, const FeatureLayout& L) {
  Track t;
  const int F = static_cast<int>(x.rows());
  t.ground.resize(static_cast<std::size_t>(F));
  t.heading.resize(static_cast<std::size_t>(F));
  double theta = 0, px = 0, pz = 0;
  for (int f = 0; f < F; ++f) {
    if (f > 0) {
      theta += x(f, L.yaw_velocity_offset);
      const double vx = x(f, L.velocity_offset), vz = x(f, L.velocity_offset + 1);
      // yaw_rotation(theta) * (vx, 0, vz)
      px += std::cos(theta) * vx + std::sin(theta) * vz;
      pz += -std::sin(theta) * vx + std::cos(theta) * vz;
    }
    t.ground[static_cast<std::size_t>(f)] =
        Eigen::Vector3f(static_cast<float>(px), 0, static_cast<float>(pz));
    t.heading[static_cast<std::size_t>(f)] = theta;
  }
  return t;
}

// The distance travelled along a track up to each frame.
std::vector<double> travelled(const std::vector<Eigen::Vector3f>& track) {
  std::vector<double> s(track.size(), 0.0);
  for (std::size_t f = 1; f < track.size(); ++f)
    s[f] = s[f - 1] + static_cast<double>((track[f] - track[f - 1]).norm());
  return s;
}

// 2. Stand and brake ----------------------------------------------------------

float smoothstep(float t) {
  t = std::clamp(t, 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

struct Ending {
  int brake = 0;   // frames of the ease into the stand
  int stand = 0;   // frames of the stand held
  int source = 0;  // frames before the brake the stand's pose is the mean of
};

// The source's first `b` frames, then `brake` frames easing from the
// source's own into the standing pose, then the stand held. The stand is
// the mean of the frames around the brake (rotations as their 6-D columns,
// which features_to_motion makes a rotation again), standing still.
FeatureMatrix with_stand(const FeatureMatrix& x, const FeatureLayout& L, int b, const Ending& e) {
  const int F = static_cast<int>(x.rows());
  const int from = std::max(0, b - e.source), to = std::min(F, b + e.brake);
  Eigen::RowVectorXf stand = x.middleRows(from, std::max(1, to - from)).colwise().mean();
  stand(L.velocity_offset) = 0;
  stand(L.velocity_offset + 1) = 0;
  stand(L.yaw_velocity_offset) = 0;
  FeatureMatrix out(b + e.brake + e.stand, x.cols());
  out.topRows(b) = x.topRows(b);
  for (int i = 0; i < e.brake; ++i) {
    const float w = smoothstep(static_cast<float>(i + 1) / static_cast<float>(e.brake + 1));
    out.row(b + i) = (1.0f - w) * x.row(std::min(F - 1, b + i)) + w * stand;
  }
  for (int i = 0; i < e.stand; ++i) out.row(b + e.brake + i) = stand;
  return out;
}

// How far the travel point goes over a clip (the low-passed track's length).
double travel_of(const FeatureMatrix& x, const FeatureLayout& L, float fps, float sigma) {
  const Track t = integrate_track(x, L);
  return travelled(smooth_track(t.ground, fps, sigma)).back();
}

// 3. Warp -------------------------------------------------------------------

// The direction of travel on each frame (unwrapped), from the low-passed
// track; where it hardly moves (under `still` units a frame), the direction
// it last moved in (or first moves in, before it does).
std::vector<double> travel_direction(const std::vector<Eigen::Vector3f>& q, double still,
                                     const std::vector<double>& fallback) {
  const int F = static_cast<int>(q.size());
  std::vector<double> dir(static_cast<std::size_t>(F), 0.0);
  std::vector<bool> known(static_cast<std::size_t>(F), false);
  for (int f = 0; f < F; ++f) {
    const int a = std::max(0, f - 1), b = std::min(F - 1, f + 1);
    const Eigen::Vector3f d = q[static_cast<std::size_t>(b)] - q[static_cast<std::size_t>(a)];
    if (b > a && d.norm() > still * (b - a)) {
      dir[static_cast<std::size_t>(f)] = std::atan2(d.x(), d.z());
      known[static_cast<std::size_t>(f)] = true;
    }
  }
  int first = -1;
  for (int f = 0; f < F && first < 0; ++f)
    if (known[static_cast<std::size_t>(f)]) first = f;
  if (first < 0) return fallback;  // it never moves: it faces as it faces
  for (int f = 0; f < F; ++f)
    if (!known[static_cast<std::size_t>(f)])
      dir[static_cast<std::size_t>(f)] =
          f < first ? dir[static_cast<std::size_t>(first)] : dir[static_cast<std::size_t>(f - 1)];
  for (int f = 1; f < F; ++f) {
    const double prev = dir[static_cast<std::size_t>(f - 1)];
    dir[static_cast<std::size_t>(f)] =
        prev + std::remainder(dir[static_cast<std::size_t>(f)] - prev, 2.0 * M_PI);
  }
  return dir;
}

// Moves every frame of `m` by the turn and shift that carry its travel
// point along `travel` (see the header). From frame `hold` on (the stand),
// every frame takes that frame's move: the low-passed travel point still
// creeps after the body has stopped, and would turn and shift the still
// stand.
void warp_onto(Motion& m, const Track& track, const GroundPath& travel, float fps,
               const PathOptions& o, double body_height, int hold) {
  const std::vector<Eigen::Vector3f> q = smooth_track(track.ground, fps, o.travel_smooth_seconds);
  const std::vector<double> s = travelled(q);
  // Slower than 2% of the body's height a second is standing still.
  const std::vector<double> dir = travel_direction(q, 0.02 * body_height / fps, track.heading);
  for (int f = 0; f < m.frames; ++f) {
    const std::size_t i = static_cast<std::size_t>(std::min(f, hold));
    const double alpha = path_heading(travel, s[i]) - dir[i];
    const Vec2 target = path_point(travel, s[i]);
    const Eigen::Quaternionf turn(
        Eigen::AngleAxisf(static_cast<float>(alpha), Eigen::Vector3f::UnitY()));
    const Eigen::Vector3f from = m.translation(f, 0) - q[i];
    m.translation(f, 0) = turn * from + Eigen::Vector3f(static_cast<float>(target.x()), 0,
                                                        static_cast<float>(target.y()));
    m.rotation(f, 0) = (turn * m.rotation(f, 0)).normalized();
  }
}

FootLockOptions lock_on_floor(const FeatureRig& rig) {
  FootLockOptions o;
  o.floor = rig.floor;
  return o;
}

}  // namespace

GroundPath drawn_curve(const std::vector<PathPoint>& points, const Skeleton& skeleton) {
  const double h = std::max(1e-6, static_cast<double>(rest_height(skeleton)));
  return catmull_rom_path(points, h / 200);
}

GroundPath travel_curve(const std::vector<PathPoint>& points, const Skeleton& skeleton, double pace,
                        const PathOptions& options) {
  const double h = std::max(1e-6, static_cast<double>(rest_height(skeleton)));
  const double radius = std::clamp(pace * options.corner_seconds, options.corner_radius * h,
                                   std::max(options.corner_radius, options.corner_radius_max) * h);
  return round_corners(drawn_curve(points, skeleton), radius);
}

std::optional<Motion> path_clip_from_features(const FeatureMatrix& source, const FeatureRig& rig,
                                              const std::vector<PathPoint>& points, int max_frames,
                                              const PathOptions& o, PathClipInfo* info) {
  const FeatureLayout& L = rig.layout;
  const float fps = rig.frame_time > 0 ? 1.0f / rig.frame_time : 30.0f;
  const int F = static_cast<int>(source.rows());
  const double body = std::max(1e-6, static_cast<double>(rest_height(rig.skeleton)));
  Ending e;
  e.brake = std::max(1, static_cast<int>(std::lround(o.brake_seconds * fps)));
  e.stand = std::max(1, static_cast<int>(std::lround(o.stand_seconds * fps)));
  e.source = std::max(1, static_cast<int>(std::lround(o.stand_source_seconds * fps)));
  // A cap too short for the brake and the stand shortens them, to a
  // quarter of the cap each, so that the clip stays within it.
  if (max_frames > 0 && e.brake + e.stand > max_frames / 2) {
    e.brake = std::max(1, max_frames / 4);
    e.stand = std::max(1, max_frames / 4);
  }
  PathClipInfo local;
  PathClipInfo& out = info ? *info : local;
  {
    const double seconds = std::max(1, F - 1) / static_cast<double>(fps);
    out.pace = travel_of(source, L, fps, o.travel_smooth_seconds) / seconds;
  }
  const GroundPath travel = travel_curve(points, rig.skeleton, out.pace, o);
  out.travel_length = travel.length;
  // The latest the brake may start: the source must last through it, and
  // the clip stay within the cap.
  int last = F - e.brake;
  bool capped = false;
  if (max_frames > 0 && max_frames - e.brake - e.stand < last) {
    last = std::max(0, max_frames - e.brake - e.stand);
    capped = true;
  }
  if (last < 0) return std::nullopt;
  const auto reach = [&](int b) {
    return travel_of(with_stand(source, L, b, e), L, fps, o.travel_smooth_seconds);
  };
  int b = last;
  if (reach(last) < travel.length) {
    if (!capped) return std::nullopt;
  } else {
    // The first brake start whose clip reaches the path's end (travel grows
    // with the frames before the brake).
    int lo = 0, hi = last;
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      if (reach(mid) >= travel.length)
        hi = mid;
      else
        lo = mid + 1;
    }
    b = lo;
    capped = false;
  }
  const FeatureMatrix x = with_stand(source, L, b, e);
  Motion m = features_to_motion(x, rig);
  const Track track = integrate_track(x, L);
  warp_onto(m, track, travel, fps, o, body, b + e.brake);
  out.frames = m.frames;
  out.brake_start = b;
  out.stand_start = b + e.brake;
  out.capped = capped;
  out.reached = travel.length > 0
                    ? std::min(1.0, travel_of(x, L, fps, o.travel_smooth_seconds) / travel.length)
                    : 1.0;
  if (b > 1) {
    const std::vector<double> s =
        travelled(smooth_track(track.ground, fps, o.travel_smooth_seconds));
    out.pace = s[static_cast<std::size_t>(b)] / (b / static_cast<double>(fps));
  }
  return m;
}

Motion make_path_clip(const ModelBundle& bundle, const FeatureRig& rig, const ClipPlan& plan,
                      PathClipInfo* info, const PathOptions& options) {
  if (plan.loop) throw Error("a loop cannot follow a path: a path has a start and an end");
  PathClipInfo local;
  PathClipInfo& out = info ? *info : local;
  const double fps = model_fps(bundle);
  const double body = std::max(1e-6, static_cast<double>(rest_height(rig.skeleton)));
  const NormStats stats = norm_stats(bundle);
  ClipPlan src = plan;
  src.path.clear();
  src.loop = false;
  src.foot_lock = false;
  // The source's length, in the plan's seconds times `scale`: a clip's 8 s
  // at first, or a sequence's own seconds.
  double base = 8;
  if (!plan.segments.empty()) {
    base = 0;
    for (const ClipSegment& s : plan.segments) base += s.seconds;
  }
  const int cap = plan.frames;
  const double brake_travel_s =
      options.brake_seconds / 2;  // the brake covers about half a second's travel
  double scale = 1;
  std::optional<Motion> made;
  for (int attempt = 0; attempt < 8; ++attempt) {
    if (plan.segments.empty()) {
      src.frames = segment_frames(bundle, base * scale);
    } else {
      for (std::size_t i = 0; i < plan.segments.size(); ++i)
        src.segments[i].seconds = plan.segments[i].seconds * scale;
    }
    FeatureMatrix x = plan_features(bundle, src);
    const int frames = static_cast<int>(x.rows());
    denormalise(x, stats);
    const double seconds = frames / fps;
    made = path_clip_from_features(x, rig, plan.path, cap, options, &out);
    if (out.pace < 0.15 * body) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "this motion travels %.3g units a second, under 15%% of the body's height "
                    "(%.3g units) a second: "
                    "too little to follow a path; follow one with labels that go somewhere, such "
                    "as a walk or a run",
                    out.pace, 0.15 * body);
      throw Error(text);
    }
    // The source's length that would end at the path's end: its travel at
    // its pace, the brake's travel less, and the brake itself.
    const double wanted =
        std::max(1.0 / fps, out.travel_length / out.pace - brake_travel_s) + options.brake_seconds;
    if (made) {
      // A sequence's segments share the path in order, so its last segment
      // must not be cut much: stretch them again when more than a tenth of
      // the source went unused.
      const bool wasteful = !plan.segments.empty() && !out.capped &&
                            out.brake_start + options.brake_seconds * fps < 0.9 * frames;
      if (!wasteful || attempt >= 3) break;
      scale *= std::max(0.2, wanted * 1.05 / seconds);
      continue;
    }
    if (cap > 0 && frames >= cap) break;  // cannot happen: a capped source always makes a clip
    scale *= std::clamp(wanted * 1.1 / seconds, 1.25, 50.0);
  }
  if (!made) throw Error("the path could not be followed: the clip did not travel far enough");
  out.path_length = drawn_curve(plan.path, rig.skeleton).length;
  if (plan.foot_lock) *made = foot_lock(*made, lock_on_floor(rig));
  return *made;
}

}  // namespace saae
