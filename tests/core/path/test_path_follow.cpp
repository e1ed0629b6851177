// Path following measured as a user gets it: the demo corpus's own walks
// and runs (real clips of their labels) carried along a straight line, a
// curve and 90-degree corners by the warp, feet locked, written to BVH text
// and read back, then held to the path check's thresholds.
#include <catch2/catch.hpp>
#include <string>

#include "core/data/demo_corpus.h"
#include "core/formats/bvh.h"
#include "core/motion/foot_contacts.h"
#include "core/motion/foot_lock.h"
#include "core/motion/kinematics.h"
#include "core/path/path_check.h"
#include "core/path/path_fit.h"
#include "core/synthesis/path_follow.h"

namespace {

struct Source {
  saae::Motion motion;
  saae::FeatureRig rig;
  saae::FeatureMatrix features;
};

// The first demo take of ACTIVITY_EMOTION, `seconds` long.
Source demo_source(const std::string& pair, float seconds) {
  saae::DemoCorpusOptions o;
  o.takes = 1;
  o.seconds = seconds;
  for (auto& m : saae::demo_motions(o)) {
    if (m.name.rfind(pair, 0) != 0) continue;
    Source s;
    s.motion = m.motion;
    const int tj = saae::find_trajectory_joint(m.motion);
    s.rig = saae::make_feature_rig(m.motion, tj);
    s.rig.floor = 0.0f;  // the demo's clips stand at height 0
    s.features = saae::motion_to_features(m.motion, tj);
    return s;
  }
  FAIL("no demo clip " + pair);
  return {};
}

// The source along `points`, feet locked on the floor, as read back from BVH.
saae::Motion along(const Source& s, const std::vector<saae::PathPoint>& points,
                   saae::PathClipInfo* info) {
  const auto made = saae::path_clip_from_features(s.features, s.rig, points, 0, {}, info);
  REQUIRE(made);
  saae::FootLockOptions lock;
  lock.floor = s.rig.floor;
  return saae::parse_bvh(saae::write_bvh(saae::foot_lock(*made, lock)).text, "path.bvh").motion;
}

}  // namespace

TEST_CASE("a walk carried along a line, a curve and corners stays on the path at its own pace",
          "[path]") {
  for (const std::string pair : {"walk_sad", "walk_happy", "run_angry"}) {
    INFO(pair);
    const Source s = demo_source(pair, 30);
    const double h = saae::rest_height(s.rig.skeleton);
    const double real = saae::clip_pace(s.motion);
    REQUIRE(real > 0.2 * h);
    saae::PathFit straight;
    for (const saae::PathCase& pc : saae::check_path_cases(h)) {
      INFO(pc.name);
      saae::PathClipInfo info;
      const saae::Motion m = along(s, pc.points, &info);
      const saae::PathFit f = saae::measure_path_fit(m, pc.points, 0.0f);
      CHECK(f.median_distance <= 0.05 * h);
      CHECK(f.max_distance <= 0.15 * h);
      CHECK(f.end_distance <= 0.10 * h);
      CHECK(f.pace / real > 0.7);
      CHECK(f.pace / real < 1.3);
      CHECK(f.lowest_foot >= -1e-3 * h);
      // The clip lasts as long as the path takes: its travel at its pace
      // plus the brake (about half a second's travel) and the stand.
      const double expect = info.travel_length / info.pace + 0.5 + 1.0;
      CHECK(f.seconds == Approx(expect).epsilon(0.1));
      if (pc.name == "straight") straight = f;
      if (pc.name == "corners") {
        CHECK(f.turn_frames > 0);
        CHECK(f.turn_skating <= 1.5 * straight.moving_skating);
        CHECK(f.turn_lean_out <= straight.straight_lean + 2.0);
      }
    }
  }
}

TEST_CASE("a clip along a path ends standing still at the path's end", "[path]") {
  const Source s = demo_source("walk_neutral", 30);
  const double h = saae::rest_height(s.rig.skeleton);
  const std::vector<saae::PathPoint> pts{{0, 0},
                                         {0, static_cast<float>(2 * h)},
                                         {static_cast<float>(2 * h), static_cast<float>(3 * h)}};
  saae::PathClipInfo info;
  const auto m = saae::path_clip_from_features(s.features, s.rig, pts, 0, {}, &info);
  REQUIRE(m);
  CHECK(info.frames == m->frames);
  CHECK(info.stand_start > info.brake_start);
  CHECK_FALSE(info.capped);
  // The stand is held: no joint turns and the body does not move over it.
  for (int f = info.stand_start + 1; f < m->frames; ++f)
    for (int j = 0; j < m->joint_count(); ++j) {
      CHECK(m->rotation(f, j).angularDistance(m->rotation(info.stand_start, j)) < 1e-4);
      CHECK((m->translation(f, j) - m->translation(info.stand_start, j)).norm() < 1e-3 * h);
    }
  // The stand is not the stride it stopped in: the legs have closed, the
  // feet nearer together than on the frame the brake began.
  const auto legs = saae::find_legs(s.rig.skeleton);
  REQUIRE(legs.size() == 2);
  std::vector<Eigen::Vector3f> at_brake, at_end;
  saae::forward_kinematics(*m, info.brake_start, at_brake);
  saae::forward_kinematics(*m, m->frames - 1, at_end);
  const auto apart = [&](const std::vector<Eigen::Vector3f>& p) {
    return (p[legs[0].ankle] - p[legs[1].ankle]).norm();
  };
  // Over a whole stride the feet are apart by more than at the stand.
  double widest = 0;
  std::vector<Eigen::Vector3f> p;
  for (int f = 0; f < info.brake_start; ++f) {
    saae::forward_kinematics(*m, f, p);
    widest = std::max(widest, static_cast<double>(apart(p)));
  }
  CHECK(apart(at_end) < 0.6 * widest);

  // A cap stops the clip short, braking into the stand where it comes.
  saae::PathClipInfo capped;
  const auto short_clip =
      saae::path_clip_from_features(s.features, s.rig, pts, m->frames / 2, {}, &capped);
  REQUIRE(short_clip);
  CHECK(short_clip->frames <= m->frames / 2);
  CHECK(capped.capped);
  CHECK(capped.reached < 0.8);
  // A source that does not reach the end is refused rather than stretched.
  CHECK_FALSE(saae::path_clip_from_features(s.features.topRows(40), s.rig, pts, 0, {}, nullptr));
}
