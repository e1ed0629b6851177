// A model's clip along a path (core/synthesis/path_follow.h's
// make_path_clip, through make_clip), on a tiny csaae of the demo corpus
// with random weights: what holds for any weights whose clips travel.
#include <catch2/catch.hpp>
#include <string>

#include "core/base/error.h"
#include "core/data/demo_corpus.h"
#include "core/motion/foot_contacts.h"
#include "core/path/path_fit.h"
#include "core/synthesis/clip_plan.h"
#include "core/synthesis/path_follow.h"
#include "core/synthesis/synthesis.h"
#include "tests/core/tiny_model_fixtures.h"

using namespace saae;

namespace {

const test::TinyModel& tiny_path_model() {
  static const test::TinyModel m = [] {
    DemoCorpusOptions o;
    o.takes = 1;
    return test::tiny_csaae(make_demo_corpus(o));
  }();
  return m;
}

ClipPlan walk_plan(const ModelBundle& b, const std::vector<PathPoint>& path) {
  ClipPlan plan;
  plan.activity = find_label(b.activities, "walk", "activity");
  plan.emotion = find_label(b.emotions, "happy", "emotion");
  plan.path = path;
  return plan;
}

}  // namespace

TEST_CASE("a model's clip follows its path to the end and stands there", "[path]") {
  const test::TinyModel& m = tiny_path_model();
  const double h = rest_height(m.rig.skeleton);
  const std::vector<PathPoint> path{{0, 0},
                                    {0, static_cast<float>(1.5 * h)},
                                    {static_cast<float>(1.5 * h), static_cast<float>(1.5 * h)}};
  PathClipInfo info;
  const Motion clip = make_clip(m.bundle, m.rig, walk_plan(m.bundle, path), &info);
  REQUIRE(info.pace > 0.15 * h);
  CHECK(clip.frames == info.frames);
  CHECK_FALSE(info.capped);
  CHECK(info.path_length == Approx(drawn_curve(path, m.rig.skeleton).length));
  const PathFit fit = measure_path_fit(clip, path, m.rig.floor);
  CHECK(fit.end_distance <= 0.10 * h);
  CHECK(fit.lowest_foot >= -1e-3 * h);
  // The same plan makes the same clip.
  const Motion again = make_clip(m.bundle, m.rig, walk_plan(m.bundle, path));
  REQUIRE(again.frames == clip.frames);
  CHECK(again.translations == clip.translations);

  // A longer path takes longer, at the same pace.
  std::vector<PathPoint> longer = path;
  longer.push_back({static_cast<float>(1.5 * h), static_cast<float>(4 * h)});
  PathClipInfo far;
  const Motion long_clip = make_clip(m.bundle, m.rig, walk_plan(m.bundle, longer), &far);
  CHECK(long_clip.frames > clip.frames);
  CHECK(measure_path_fit(long_clip, longer, m.rig.floor).end_distance <= 0.10 * h);

  // A cap stops it short.
  ClipPlan capped = walk_plan(m.bundle, longer);
  capped.frames = clip.frames;
  PathClipInfo cut;
  const Motion short_clip = make_clip(m.bundle, m.rig, capped, &cut);
  CHECK(short_clip.frames <= clip.frames);
  CHECK(cut.capped);
  CHECK(cut.reached < 1.0);
}

TEST_CASE("a sequence shares its path in order, and a loop cannot follow one", "[path]") {
  const test::TinyModel& m = tiny_path_model();
  const double h = rest_height(m.rig.skeleton);
  const std::vector<PathPoint> path{{0, 0}, {0, static_cast<float>(4 * h)}};
  ClipPlan plan;
  plan.segments = parse_sequence(m.bundle, "walk:sad:2,run:angry:1");
  plan.path = path;
  PathClipInfo info;
  const Motion clip = make_clip(m.bundle, m.rig, plan, &info);
  CHECK(measure_path_fit(clip, path, m.rig.floor).end_distance <= 0.10 * h);
  // The segments were stretched (or shrunk) together to fill the path: the
  // brake comes in the last segment's final tenth or so, not earlier.
  const double frames_of_sequence = clip.frames;
  CHECK(info.brake_start > 0.5 * frames_of_sequence);

  ClipPlan loop = walk_plan(m.bundle, path);
  loop.loop = true;
  CHECK_THROWS_AS(make_clip(m.bundle, m.rig, loop), Error);
}
