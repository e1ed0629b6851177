// Tests of the clip plan (core/synthesis/clip_plan.h): any length, loops and
// sequences from a model, on a tiny csaae of the demo corpus with random
// weights (the properties here hold for any weights).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "core/base/error.h"
#include "core/data/demo_corpus.h"
#include "core/eval/metrics.h"
#include "core/motion/foot_lock.h"
#include "core/motion/kinematics.h"
#include "core/synthesis/clip_plan.h"
#include "core/synthesis/synthesis.h"
#include "tests/core/tiny_model_fixtures.h"

using namespace saae;

namespace {

using TinyDemoModel = test::TinyModel;

const TinyDemoModel& tiny_demo_model() {
  static const TinyDemoModel m = [] {
    DemoCorpusOptions o;
    o.takes = 1;
    return test::tiny_csaae(make_demo_corpus(o));
  }();
  return m;
}

// Mean absolute difference of two feature rows.
double row_step(const FeatureMatrix& x, int a, int b) { return (x.row(a) - x.row(b)).cwiseAbs().mean(); }

double median_step(const FeatureMatrix& x) {
  std::vector<double> s;
  for (int f = 1; f < x.rows(); ++f) s.push_back(row_step(x, f - 1, f));
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  return s[s.size() / 2];
}

}  // namespace

TEST_CASE("a clip plan makes any number of frames", "[clip_plan]") {
  const TinyDemoModel& m = tiny_demo_model();
  for (int frames : {1, 7, 16, 17, 100, 333}) {
    ClipPlan p;
    p.frames = frames;
    p.foot_lock = false;
    CHECK(plan_features(m.bundle, p).rows() == frames);
    CHECK(make_clip(m.bundle, m.rig, p).frames == frames);
  }
  ClipPlan p;
  p.frames = 2000000;
  CHECK_THROWS_AS(plan_features(m.bundle, p), Error);
}

TEST_CASE("a looped clip's last frame flows into its first", "[clip_plan]") {
  const TinyDemoModel& m = tiny_demo_model();
  ClipPlan p;
  p.frames = 90;
  p.activity = 1;
  p.emotion = 2;
  p.loop = true;
  const FeatureMatrix loop = plan_features(m.bundle, p);
  REQUIRE(loop.rows() == 90);
  const double typical = median_step(loop);
  REQUIRE(typical > 0);
  // The wrap-around step is a step like the others.
  CHECK(row_step(loop, 89, 0) < 1.5 * typical);
  // The loop is the open clip of 90 + K frames (K = 4 for windows of 16)
  // with its last K frames blended into its first K, turned to start at
  // some frame r of that cycle.
  ClipPlan open = p;
  open.loop = false;
  open.frames = 94;
  const FeatureMatrix cycle = close_loop(plan_features(m.bundle, open), 4);
  REQUIRE(cycle.rows() == 90);
  int r = -1;
  for (int s = 0; s < 90 && r < 0; ++s) {
    FeatureMatrix turned(90, cycle.cols());
    turned << cycle.bottomRows(90 - s), cycle.topRows(s);
    if (turned == loop) r = s;
  }
  REQUIRE(r >= 0);
  // r is where the pose changes least from the frame before: the step of
  // the joints' rot6d blocks, in the data's units, summed over the joints.
  const int J = static_cast<int>((cycle.cols() - 4) / 6);
  auto pose_step = [&](int f) {
    double step = 0;
    for (int j = 0; j < J; ++j) {
      double sq = 0;
      for (int c = 6 * j; c < 6 * j + 6; ++c) {
        const double d = (cycle(f, c) - cycle((f + 89) % 90, c)) * m.bundle.norm_std[c];
        sq += d * d;
      }
      step += std::sqrt(sq);
    }
    return step;
  };
  for (int f = 0; f < 90; ++f) CHECK(pose_step(r) <= pose_step(f) * (1 + 1e-5));
  // The plain closed cycle does not already start there (else nothing
  // here would tell a turned loop from an unturned one).
  CHECK(r > 0);
}

TEST_CASE("close_loop cross-fades the tail into the head", "[clip_plan]") {
  FeatureMatrix x(10, 1);
  for (int f = 0; f < 10; ++f) x(f, 0) = static_cast<float>(f);
  const FeatureMatrix y = close_loop(x, 4);
  REQUIRE(y.rows() == 6);
  // Row 0 is mostly x[6] (the frame after x[5]), row 3 mostly x[3].
  CHECK(y(0, 0) > 5.0f);
  CHECK(y(3, 0) < 4.0f);
  for (int f = 4; f < 6; ++f) CHECK(y(f, 0) == x(f, 0));
  CHECK_THROWS_AS(close_loop(x, 10), Error);
}

TEST_CASE("a sequence is as long as its segments and takes each segment's labels", "[clip_plan]") {
  const TinyDemoModel& m = tiny_demo_model();
  const ModelBundle& b = m.bundle;
  const std::vector<ClipSegment> segs = parse_sequence(b, "walk:neutral:3,Run:ANGRY:2,bow:sad:2");
  REQUIRE(segs.size() == 3);
  CHECK(b.activities[segs[1].activity] == "run");
  CHECK(b.emotions[segs[1].emotion] == "angry");
  CHECK(segs[2].seconds == 2);
  ClipPlan p;
  p.segments = segs;
  p.foot_lock = false;
  const FeatureMatrix x = plan_features(b, p);
  const int fps = static_cast<int>(std::lround(model_fps(b)));
  CHECK(x.rows() == 7 * fps);
  // Away from the transitions, each segment is its own labels' clip.
  ClipPlan one;
  one.activity = segs[0].activity;
  one.emotion = segs[0].emotion;
  one.frames = 3 * fps;
  one.seed = p.seed;
  const FeatureMatrix first = plan_features(b, one);
  CHECK((x.topRows(2 * fps) - first.topRows(2 * fps)).cwiseAbs().maxCoeff() == 0);
  // The joins are steps like the others (no jump where a segment starts).
  const double typical = median_step(x);
  CHECK(row_step(x, 3 * fps - 1, 3 * fps) < 3 * typical);
  CHECK(row_step(x, 5 * fps - 1, 5 * fps) < 3 * typical);
  CHECK(make_clip(b, m.rig, p).frames == 7 * fps);
}

namespace {

// The largest difference between two feature matrices of the same shape.
double max_difference(const FeatureMatrix& a, const FeatureMatrix& b) {
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
  return (a - b).cwiseAbs().maxCoeff();
}

// The largest difference of two motions' rotation coefficients.
double rotation_difference(const Motion& a, const Motion& b) {
  REQUIRE(a.rotations.size() == b.rotations.size());
  double d = 0;
  for (std::size_t i = 0; i < a.rotations.size(); ++i)
    d = std::max(d, static_cast<double>((a.rotations[i].coeffs() - b.rotations[i].coeffs()).cwiseAbs().maxCoeff()));
  return d;
}

}  // namespace

TEST_CASE("an emotion blend: mix 0 is the clip, mix 1 the other emotion's, mix 0.5 neither", "[clip_plan]") {
  const TinyDemoModel& m = tiny_demo_model();
  // Without label latents (the path is the prior's) and with them (the
  // path's centre moves with the blend), where the pairs lie far apart.
  ModelBundle with_latents = m.bundle;
  const ModelConfig& cfg = with_latents.model.config;
  LabelLatents l;
  l.A = cfg.A;
  l.E = cfg.E;
  l.mean.resize(cfg.A * cfg.E, cfg.Z);
  for (int p = 0; p < cfg.A * cfg.E; ++p) l.mean.row(p).setConstant(0.3f * static_cast<float>(p % 7));
  l.std = Eigen::VectorXf::Constant(cfg.Z, 0.5f);
  l.count.assign(static_cast<std::size_t>(cfg.A * cfg.E), 3);
  with_latents.label_latents = l;
  for (const ModelBundle* b : std::vector<const ModelBundle*>{&m.bundle, &with_latents}) {
    ClipPlan plain;
    plain.activity = 1;
    plain.emotion = 2;
    plain.frames = 50;
    plain.seed = 7;
    plain.foot_lock = false;
    ClipPlan other = plain;
    other.emotion = 3;
    const FeatureMatrix a = plan_features(*b, plain), c = plan_features(*b, other);
    REQUIRE(max_difference(a, c) > 1e-3);  // the two emotions decode differently
    ClipPlan blend = plain;
    blend.emotion_b = 3;
    blend.mix = 0;
    CHECK(max_difference(plan_features(*b, blend), a) == 0);
    blend.mix = 1;
    CHECK(max_difference(plan_features(*b, blend), c) == 0);
    blend.mix = 0.5f;
    const FeatureMatrix half = plan_features(*b, blend);
    CHECK(max_difference(half, a) > 1e-4);
    CHECK(max_difference(half, c) > 1e-4);
    // A fixed code (as the studio plays): only the decoder's labels blend.
    ClipPlan coded = blend;
    coded.code.assign(static_cast<std::size_t>(cfg.Z), 0.25f);
    ClipPlan coded_plain = plain, coded_other = other;
    coded_plain.code = coded_other.code = coded.code;
    coded.mix = 0;
    CHECK(max_difference(plan_features(*b, coded), plan_features(*b, coded_plain)) == 0);
    coded.mix = 1;
    CHECK(max_difference(plan_features(*b, coded), plan_features(*b, coded_other)) == 0);
    // A segment's blend, in a sequence of one, with the feet locked.
    ClipPlan seq;
    seq.seed = 7;
    seq.segments = {ClipSegment{1, 2, 2.0, 3, 1.0f}};
    ClipPlan seq_other = seq;
    seq_other.segments = {ClipSegment{1, 3, 2.0}};
    const Motion s1 = make_clip(*b, m.rig, seq), s2 = make_clip(*b, m.rig, seq_other);
    CHECK(rotation_difference(s1, s2) == 0);
    seq.segments[0].mix = 0.5f;
    CHECK(rotation_difference(make_clip(*b, m.rig, seq), s2) > 1e-4);
  }
  ClipPlan bad;
  bad.emotion_b = 1;
  bad.mix = 1.5f;
  CHECK_THROWS_AS(plan_features(m.bundle, bad), Error);
  bad.mix = 0.5f;
  bad.emotion_b = 99;
  CHECK_THROWS_WITH(plan_features(m.bundle, bad), Catch::Contains("blend"));
}

TEST_CASE("a sequence with a bad piece is refused naming it", "[clip_plan]") {
  const ModelBundle& b = tiny_demo_model().bundle;
  CHECK_THROWS_WITH(parse_sequence(b, "walk:neutral:3,run:angry"), Catch::Contains("piece 2 'run:angry'"));
  CHECK_THROWS_WITH(parse_sequence(b, "walk:neutral:x"), Catch::Contains("'x' is not a length"));
  CHECK_THROWS_WITH(parse_sequence(b, "walk:neutral:-1"), Catch::Contains("not a length"));
  CHECK_THROWS_WITH(parse_sequence(b, "swim:neutral:2"), Catch::Contains("unknown activity 'swim'"));
  CHECK_THROWS_AS(parse_sequence(b, ""), Error);
}

TEST_CASE("an emotion blend is read from EMOTION+EMOTION@MIX, in a sequence too", "[clip_plan]") {
  const ModelBundle& b = tiny_demo_model().bundle;
  const auto index = [&](const std::string& name) {
    return static_cast<int>(std::find(b.emotions.begin(), b.emotions.end(), name) - b.emotions.begin());
  };
  const EmotionBlend plain = parse_emotion_blend(b, "sad");
  CHECK(plain.emotion == index("sad"));
  CHECK(plain.emotion_b == -1);
  const EmotionBlend mixed = parse_emotion_blend(b, "Sad+happy@0.3");
  CHECK(mixed.emotion == index("sad"));
  CHECK(mixed.emotion_b == index("happy"));
  CHECK(mixed.mix == Approx(0.3f));
  const std::vector<ClipSegment> seq = parse_sequence(b, "walk:neutral:1,run:angry+sad@0.75:2");
  REQUIRE(seq.size() == 2);
  CHECK(seq[0].emotion_b == -1);
  CHECK(seq[1].emotion == index("angry"));
  CHECK(seq[1].emotion_b == index("sad"));
  CHECK(seq[1].mix == Approx(0.75f));
  CHECK(seq[1].seconds == 2);
  // The blend changes the clip: the same plan with and without it differ.
  ClipPlan with, without;
  with.segments = {seq[1]};
  without.segments = {seq[1]};
  without.segments[0].emotion_b = -1;
  without.segments[0].mix = 0;
  CHECK((plan_features(b, with) - plan_features(b, without)).norm() > 1e-3);
  CHECK_THROWS_WITH(parse_emotion_blend(b, "sad+happy"), Catch::Contains("EMOTION+EMOTION@MIX"));
  CHECK_THROWS_WITH(parse_emotion_blend(b, "sad+happy@1.5"), Catch::Contains("from 0 to 1"));
  CHECK_THROWS_WITH(parse_emotion_blend(b, "sad+glum@0.5"), Catch::Contains("unknown emotion 'glum'"));
  CHECK_THROWS_WITH(parse_sequence(b, "walk:sad+x@0.5:2"), Catch::Contains("piece 1"));
}

TEST_CASE("a segment's own transition replaces the plan's at its end", "[clip_plan]") {
  const ModelBundle& b = tiny_demo_model().bundle;
  const std::vector<ClipSegment> seq = parse_sequence(b, "walk:neutral:2:0,run:angry:2:1.5,walk:sad:2");
  REQUIRE(seq.size() == 3);
  CHECK(seq[0].transition_s == 0);
  CHECK(seq[1].transition_s == 1.5);
  CHECK(seq[2].transition_s < 0);
  CHECK_THROWS_WITH(parse_sequence(b, "walk:neutral:2:-1"), Catch::Contains("'-1' is not a length"));
  CHECK_THROWS_WITH(parse_sequence(b, "walk:neutral:2:1:1"), Catch::Contains("activity:emotion:seconds[:transition]"));
  // Two segments: the first's own cut (0 s) is the plan with no transition,
  // and differs from the plan's 0.5 s cross-fade; its own 0.5 s is that.
  ClipPlan own, none, plan_wide;
  own.segments = {seq[0], seq[2]};
  own.transition_s = 0.5;
  none.segments = {seq[0], seq[2]};
  none.segments[0].transition_s = -1;
  none.transition_s = 0;
  plan_wide = none;
  plan_wide.transition_s = 0.5;
  const FeatureMatrix a = plan_features(b, own), c = plan_features(b, none), w = plan_features(b, plan_wide);
  CHECK((a - c).norm() == 0);
  CHECK((a - w).norm() > 1e-3);
  own.segments[0].transition_s = 0.5;
  CHECK((plan_features(b, own) - w).norm() == 0);
}

TEST_CASE("motion stats see a statue, a seam and a loop", "[clip_plan][metrics]") {
  const TinyDemoModel& m = tiny_demo_model();
  const DemoCorpusOptions o;
  const Dataset d = make_demo_corpus(o, [] {
    DatasetOptions k;
    k.keep_motions = true;
    return k;
  }());
  const Motion& walk = *d.clips.front().motion;
  const MotionStats s = motion_stats(walk);
  CHECK(s.median_angular_speed > 0.1);
  // A statue: the first frame held.
  Motion statue = make_rest_motion(walk.skeleton, 60, walk.frame_time);
  CHECK(motion_stats(statue).median_angular_speed == 0);
  // A seam: the second half of the walk jumps back to its start.
  Motion seam = walk;
  const int J = walk.joint_count(), half = walk.frames / 2;
  for (int f = half; f < walk.frames; ++f)
    for (int j = 0; j < J; ++j) seam.rotation(f, j) = walk.rotation(f - half + 7, j);
  CHECK(motion_stats(seam).accel_p99_over_median > 2 * s.accel_p99_over_median);
  // A looped generated clip closes; the same clip open does not.
  ClipPlan p;
  p.frames = 120;
  p.foot_lock = false;
  p.loop = true;
  CHECK(motion_stats(make_clip(m.bundle, m.rig, p)).loop_gap_over_step < 1.5);
}

TEST_CASE("a model's clip stands on the floor of its data", "[clip_plan][foot_lock]") {
  // The demo's clips stand at height 0, which the model file keeps as its
  // floor; a clip of the model, locked, has its feet come down on it, and
  // none under it, whatever height its decoder gave the body (this one's,
  // of random weights, stands elsewhere raw). A file without the floor
  // (older ones) leaves the clip at its own height.
  const TinyDemoModel& m = tiny_demo_model();
  REQUIRE(m.rig.floor);
  CHECK(std::abs(*m.rig.floor) < 0.1f);
  CHECK(model_rig(m.bundle, "tiny").floor == m.rig.floor);
  const auto lowest_foot = [](const Motion& clip) {
    const std::vector<Eigen::Vector3f> w = world_positions(clip);
    float low = 1e30f;
    for (int f = 0; f < clip.frames; ++f)
      for (const Leg& leg : find_legs(clip.skeleton))
        for (const int j : {leg.ankle, leg.toe})
          low = std::min(low, w[size_t(f) * clip.joint_count() + j].y());
    return low;
  };
  for (const bool loop : {false, true}) {
    CAPTURE(loop);
    ClipPlan p;
    p.frames = 150;
    p.loop = loop;
    p.foot_lock = false;
    const Motion raw = make_clip(m.bundle, m.rig, p);
    p.foot_lock = true;
    const Motion locked = make_clip(m.bundle, m.rig, p);
    CHECK(std::abs(*standing_height(raw) - *m.rig.floor) > 1.0f);
    CHECK(lowest_foot(locked) == Approx(*m.rig.floor).margin(0.01));
    FeatureRig old = m.rig;
    old.floor.reset();
    CHECK(std::abs(lowest_foot(make_clip(m.bundle, old, p)) - *m.rig.floor) > 1.0f);
  }
}

TEST_CASE("a looped clip's feet are locked across its seam", "[clip_plan][foot_lock]") {
  // Locked after the loop is closed, the clip's first and last frames are
  // judged apart (a foot held at the end, another spot at the start) and the
  // seam opens: on these clips 4.8 to 20 typical steps. Locked over laps of the
  // loop, the seam stays a step, the feet are still held, and the clip
  // starts where the unlocked one does.
  const TinyDemoModel& m = tiny_demo_model();
  const int tj = m.rig.layout.trajectory_joint;
  // (400 frames: longer than the 10 s of the loop the lock sees on each side.)
  for (const auto& [frames, seed] : std::vector<std::pair<int, std::uint64_t>>{
           {120, 1}, {120, 2}, {120, 3}, {120, 4}, {120, 5}, {120, 6}, {400, 7}}) {
    CAPTURE(frames, seed);
    ClipPlan p;
    p.frames = frames;
    p.loop = true;
    p.seed = seed;
    p.foot_lock = false;
    const Motion raw = make_clip(m.bundle, m.rig, p);
    p.foot_lock = true;
    const Motion locked = make_clip(m.bundle, m.rig, p);
    REQUIRE(locked.frames == frames);
    CHECK(motion_stats(foot_lock(raw)).loop_gap_over_step > 4);
    CHECK(motion_stats(locked).loop_gap_over_step < 2);
    CHECK(plausibility(locked).foot_skating < 0.75 * plausibility(raw).foot_skating);
    const TrajectoryStart a = trajectory_start(raw, tj), b = trajectory_start(locked, tj);
    CHECK(std::hypot(a.x - b.x, a.z - b.z) < 1e-3);
    CHECK(std::abs(a.heading - b.heading) < 1e-3);
  }
}

TEST_CASE("a locked loop's seam is among its smallest steps", "[clip_plan][foot_lock]") {
  // The lock moves the legs, so the loop is kept from the frame its locked
  // laps step into least, and its seam, last frame to first, is one of its
  // smallest steps. Kept from the unlocked loop's stillest frame instead,
  // on these seeds the seam ranked 16th, 103rd, 1st, 72nd, 92nd and 74th of
  // the 119 steps (up to 1.49 times the median). The joint that carries
  // the trajectory is left out: over a lap it turns as the loop does, and
  // the seam holds that turn.
  const TinyDemoModel& m = tiny_demo_model();
  const int tj = m.rig.layout.trajectory_joint;
  const auto step = [&](const Motion& x, int a, int b) {
    double s = 0;
    for (int j = 0; j < x.joint_count(); ++j)
      if (j != tj)
        s += static_cast<double>(
            x.rotation(a, j).normalized().angularDistance(x.rotation(b, j).normalized()));
    return s;
  };
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    CAPTURE(seed);
    ClipPlan p;
    p.frames = 120;
    p.loop = true;
    p.seed = seed;
    const Motion locked = make_clip(m.bundle, m.rig, p);
    const int F = locked.frames;
    const double seam = step(locked, F - 1, 0);
    std::vector<double> steps;
    for (int f = 0; f + 1 < F; ++f) steps.push_back(step(locked, f, f + 1));
    std::sort(steps.begin(), steps.end());
    const auto rank = std::lower_bound(steps.begin(), steps.end(), seam) - steps.begin();
    CHECK(rank <= F / 20);
    CHECK(seam < 0.6 * steps[steps.size() / 2]);
  }
}

TEST_CASE("a loop's closing frame is its first frame come round again", "[clip_plan]") {
  // For a resampler: one frame more, with frame 0's pose where the loop has
  // carried it, so that interpolating past the last frame runs into the
  // first instead of holding the last.
  const TinyDemoModel& m = tiny_demo_model();
  const int tj = m.rig.layout.trajectory_joint;
  for (bool lock : {false, true}) {
    CAPTURE(lock);
    ClipPlan p;
    p.frames = 120;
    p.loop = true;
    p.foot_lock = lock;
    const Motion loop = make_clip(m.bundle, m.rig, p);
    p.loop_closing_frame = true;
    const Motion closed = make_clip(m.bundle, m.rig, p);
    REQUIRE(closed.frames == 121);
    // The loop itself is unchanged, and the closing frame holds frame 0's pose.
    CHECK(std::equal(loop.rotations.begin(), loop.rotations.end(), closed.rotations.begin()));
    CHECK(std::equal(loop.translations.begin(), loop.translations.end(),
                     closed.translations.begin()));
    for (int j = 0; j < closed.joint_count(); ++j)
      if (j != tj) CHECK(closed.rotation(120, j).angularDistance(closed.rotation(0, j)) < 1e-5f);
    // Its root is one step on from the last frame's, not back at the start.
    const auto root_step = [&](int a, int b) {
      const TrajectoryStart x = trajectory_start(motion_frames(closed, a, 1), tj);
      const TrajectoryStart y = trajectory_start(motion_frames(closed, b, 1), tj);
      return std::hypot(x.x - y.x, x.z - y.z);
    };
    std::vector<float> steps;
    for (int f = 1; f < 120; ++f) steps.push_back(root_step(f - 1, f));
    std::sort(steps.begin(), steps.end());
    const float typical = steps[steps.size() / 2], largest = steps.back();
    INFO("root steps: median " << typical << ", largest " << largest << ", closing "
                               << root_step(119, 120) << ", back to the start "
                               << root_step(119, 0));
    CHECK(root_step(119, 120) <= 1.01f * largest);
  }
}

TEST_CASE("a clip of a model with detail carries it, and --no-detail leaves the mean",
          "[detail_noise][clip_plan]") {
  TinyDemoModel tiny = tiny_demo_model();
  ModelBundle& b = tiny.bundle;
  ClipPlan p;
  p.activity = 1, p.emotion = 2, p.frames = 400;
  const FeatureMatrix plain = plan_features(b, p);
  DetailNoise d = empty_detail(static_cast<int>(b.activities.size()),
                               static_cast<int>(b.emotions.size()), b.model.config.D);
  float* pair = d.ar.data() + (size_t(1) * d.E + 2) * d.D * kDetailStride;
  pair[kDetailStride * 5] = 0.5f, pair[kDetailStride * 5 + kDetailOrder] =
                                      0.2f;  // feature 5 of pair (1, 2) only
  b.detail = d;
  const FeatureMatrix shaken = plan_features(b, p);
  p.detail = false;
  CHECK(plan_features(b, p) == plain);
  const FeatureMatrix diff = shaken - plain;
  for (int c = 0; c < diff.cols(); ++c) {
    CAPTURE(c);
    if (c != 5) CHECK(diff.col(c).cwiseAbs().maxCoeff() == 0.0f);
  }
  const double var = diff.col(5).squaredNorm() / diff.rows();
  CHECK(var ==
        Approx(0.2 * 0.2 / (1 - 0.5 * 0.5)).epsilon(0.3));  // the AR(1)'s stationary variance
  // Another pair of the same model gets nothing.
  p.detail = true;
  p.emotion = 3;
  const FeatureMatrix other = plan_features(b, p);
  b.detail.reset();
  CHECK(plan_features(b, p) == other);
}
