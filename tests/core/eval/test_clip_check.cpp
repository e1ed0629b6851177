// Tests of the long-clip check (core/eval/clip_check.h) on a tiny csaae of
// the demo corpus with random weights: it measures the clips `saae generate`
// makes against the real clips of the same labels, found by name.
#include <algorithm>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "core/data/demo_corpus.h"
#include "core/eval/clip_check.h"
#include "core/synthesis/clip_plan.h"
#include "tests/core/tiny_model_fixtures.h"

using namespace saae;

namespace {

struct Fixture {
  Dataset real;
  ModelBundle bundle;
  FeatureRig rig;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    DemoCorpusOptions o;
    o.takes = 2;
    DatasetOptions keep;
    keep.keep_motions = true;
    Fixture out;
    out.real = make_demo_corpus(o, keep);
    test::TinyModel m = test::tiny_csaae(out.real);
    out.bundle = std::move(m.bundle);
    out.rig = std::move(m.rig);
    return out;
  }();
  return f;
}

ClipCheckOptions two_pairs() {
  ClipCheckOptions o;
  o.seconds = 2;
  o.loop_frames = 30;
  o.activities = {"walk", "run"};
  o.emotions = {"sad"};
  return o;
}

}  // namespace

TEST_CASE("the clip check measures generate's clips against the real clips of the pair",
          "[clip_check]") {
  const Fixture& f = fixture();
  const ClipCheckReport r = check_clips(f.bundle, f.rig, f.real, two_pairs());
  REQUIRE(r.pairs.size() == 2);
  for (const PairClipCheck& p : r.pairs) {
    CHECK(f.bundle.emotions[p.emotion] == "sad");
    // The real side: the mean of the pair's own clips, here two takes.
    double speed = 0, accel = 0;
    int n = 0;
    for (const Clip& c : f.real.clips)
      if (c.activity == p.activity && c.emotion == p.emotion) {
        const MotionStats s = motion_stats(*c.motion);
        speed += s.median_angular_speed;
        accel += s.accel_p99_over_median;
        ++n;
      }
    REQUIRE(n == 2);
    CHECK(p.real_clips == 2);
    CHECK(p.real_speed == Approx(speed / n));
    CHECK(p.real_accel_ratio == Approx(accel / n));
    // The generated side: the clip and the loop that generate makes, feet locked.
    ClipPlan plan;
    plan.activity = p.activity;
    plan.emotion = p.emotion;
    plan.frames = 60;
    const MotionStats clip = motion_stats(make_clip(f.bundle, f.rig, plan));
    CHECK(p.clip.median_angular_speed == Approx(clip.median_angular_speed));
    CHECK(p.clip.accel_p99_over_median == Approx(clip.accel_p99_over_median));
    CHECK(p.motion_ratio() == Approx(clip.median_angular_speed / (speed / n)));
    plan.frames = 30;
    plan.loop = true;
    REQUIRE(p.loop_gap);
    CHECK(*p.loop_gap == Approx(motion_stats(make_clip(f.bundle, f.rig, plan)).loop_gap_over_step));
    CHECK(p.real_speed > 0.1);  // the demo's clips move
  }
  // The counts follow the thresholds.
  ClipCheckOptions strict = two_pairs(), lax = two_pairs();
  strict.min_motion_ratio = 1e9;
  strict.max_accel_ratio = 1e-9;
  strict.max_loop_gap = 1e-9;
  lax.min_motion_ratio = 0;
  lax.max_accel_ratio = 1e9;
  lax.max_loop_gap = 1e9;
  const ClipCheckReport none = check_clips(f.bundle, f.rig, f.real, strict);
  const ClipCheckReport all = check_clips(f.bundle, f.rig, f.real, lax);
  CHECK(none.moving + none.smooth + none.both + none.loops == 0);
  CHECK(all.moving == 2);
  CHECK(all.smooth == 2);
  CHECK(all.both == 2);
  CHECK(all.loops == 2);
  int both = 0;
  for (const PairClipCheck& p : r.pairs) both += p.motion_ratio() >= 0.5 && p.accel_ratio() <= 1.5;
  CHECK(r.both == both);
  // The raw clip is another motion.
  ClipCheckOptions raw = two_pairs();
  raw.foot_lock = false;
  CHECK(check_clips(f.bundle, f.rig, f.real, raw).pairs[0].clip.median_angular_speed !=
        Approx(r.pairs[0].clip.median_angular_speed));
  // The JSON holds the same figures.
  const nlohmann::json j = clip_check_json(f.bundle, r);
  CHECK(j.at("pairs_total") == 2);
  CHECK(j.at("both") == r.both);
  CHECK(j.at("pairs")[1].at("activity") == f.bundle.activities[r.pairs[1].activity]);
  CHECK(j.at("pairs")[1].at("motion_ratio").get<double>() == Approx(r.pairs[1].motion_ratio()));
  CHECK(clip_check_markdown(f.bundle, r).find("| run | sad | 2 |") != std::string::npos);
}

TEST_CASE("the clip check finds the real clips by label name, not by index", "[clip_check]") {
  const Fixture& f = fixture();
  // The same clips with the activities listed the other way round.
  Dataset flipped = f.real;
  const int A = static_cast<int>(flipped.activities.size());
  std::reverse(flipped.activities.begin(), flipped.activities.end());
  for (Clip& c : flipped.clips) c.activity = A - 1 - c.activity;
  const ClipCheckReport a = check_clips(f.bundle, f.rig, f.real, two_pairs());
  const ClipCheckReport b = check_clips(f.bundle, f.rig, flipped, two_pairs());
  REQUIRE(b.pairs.size() == 2);
  CHECK(b.pairs[0].real_speed == Approx(a.pairs[0].real_speed));
  CHECK(b.pairs[1].real_accel_ratio == Approx(a.pairs[1].real_accel_ratio));
}

TEST_CASE("the clip check refuses what it cannot measure, saying why", "[clip_check]") {
  const Fixture& f = fixture();
  ClipCheckOptions o = two_pairs();
  o.activities = {"moonwalk"};
  CHECK_THROWS_WITH(check_clips(f.bundle, f.rig, f.real, o),
                    Catch::Contains("unknown activity 'moonwalk'") && Catch::Contains("walk, run"));
  Dataset empty = f.real;
  empty.clips.erase(
      std::remove_if(empty.clips.begin(), empty.clips.end(),
                     [&](const Clip& c) { return empty.emotions[c.emotion] == "sad"; }),
      empty.clips.end());
  CHECK_THROWS_WITH(check_clips(f.bundle, f.rig, empty, two_pairs()),
                    Catch::Contains("no clip of the label pairs"));
  Dataset no_motions = f.real;
  for (Clip& c : no_motions.clips) c.motion.reset();
  CHECK_THROWS_WITH(check_clips(f.bundle, f.rig, no_motions, two_pairs()),
                    Catch::Contains("keep_motions"));
  ModelBundle unconditional = f.bundle;
  unconditional.model.config.kind = ModelKind::saae;
  CHECK_THROWS_WITH(check_clips(unconditional, f.rig, f.real, two_pairs()),
                    Catch::Contains("needs a csaae"));
}
