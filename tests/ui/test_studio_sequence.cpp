// The sequence on the timeline: built, reordered and edited through the
// App's commands, played as the clip plan `saae generate --sequence` makes,
// undone step by step and exported frame for frame; and the Generate panel's
// clip played and exported through the same plan.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "app/studio/studio_app.h"
#include "core/formats/bvh.h"
#include "core/formats/gltf.h"
#include "core/synthesis/clip_plan.h"
#include "tests/ui/studio_fixtures.h"

using namespace saae;

namespace {

// The plan the sequence should play: these segments, as `saae generate
// --sequence` makes them (seed 1, the App's transition and foot lock).
ClipPlan sequence_plan(const app::App& app, const std::vector<ClipSegment>& segments) {
  ClipPlan p;
  p.segments = segments;
  p.transition_s = app.view.sequence.transition_s;
  p.foot_lock = app.ui.foot_lock;
  p.seed = 1;
  return p;
}

// The largest difference of two motions' rotations and root translations.
double max_difference(const Motion& a, const Motion& b) {
  REQUIRE(a.frames == b.frames);
  REQUIRE(a.rotations.size() == b.rotations.size());
  double d = 0;
  for (std::size_t i = 0; i < a.rotations.size(); ++i)
    d = std::max(d, static_cast<double>(
                        (a.rotations[i].coeffs() - b.rotations[i].coeffs()).cwiseAbs().maxCoeff()));
  for (std::size_t i = 0; i < a.translations.size(); ++i)
    d = std::max(
        d, static_cast<double>((a.translations[i] - b.translations[i]).cwiseAbs().maxCoeff()));
  return d;
}

// Rotations equal up to sign (q and -q are one rotation) and BVH's text precision.
double bvh_difference(const Motion& written, const Motion& read) {
  REQUIRE(written.rotations.size() == read.rotations.size());
  double d = 0;
  for (std::size_t i = 0; i < written.rotations.size(); ++i)
    d = std::max(d,
                 1.0 - std::abs(static_cast<double>(written.rotations[i].dot(read.rotations[i]))));
  return d;
}

}  // namespace

TEST_CASE(
    "a sequence of three segments plays and exports as the clip plan makes it, one undo step per "
    "edit",
    "[ui][app][sequence]") {
  auto o = test::headless("app-sequence");
  o.model = test::write_model(o.config_dir, 7, true);
  app::App app(o);
  REQUIRE(app.bundle);
  test::frames(app, 1);
  const ModelBundle& b = *app.bundle;
  const double fps = model_fps(b);
  // The model's raw output, so that an edit of one segment is seen to leave
  // the frames of the others as they were (the foot lock is checked below).
  app.apply(ui::cmd::SetFootLock{false});
  // The Generate panel's clip is the plan's, for the Export length (10 s).
  CHECK(app.clip_seconds == 10);
  CHECK(app.generated.frames == segment_frames(b, 10));

  // Three segments, each from the Generate panel's labels at the time.
  app.apply(ui::cmd::SetLabels{0, 0, 0, 0});
  app.apply(ui::cmd::AddSegment{2.0f});
  app.apply(ui::cmd::SetLabels{1, 2, 2, 0});
  app.apply(ui::cmd::AddSegment{1.5f});
  app.apply(ui::cmd::SetLabels{2, 3, 1, 0.5f});
  app.apply(ui::cmd::AddSegment{1.0f});
  const std::vector<ui::SegmentView>& segs = app.view.sequence.segments;
  REQUIRE(segs.size() == 3);
  CHECK(segs[1].activity == 1);
  CHECK(segs[1].emotion_a == 2);
  CHECK(segs[2].emotion_b == 1);
  CHECK(segs[2].mix == 0.5f);
  CHECK(app.view.edit.undo_what == "add segment");
  const std::size_t steps = app.undo_past.size();
  CHECK_FALSE(app.view.sequence.playing);  // adding does not switch the view

  app.apply(ui::cmd::PlaySequence{true});
  test::frames(app, 1);
  const int n0 = segment_frames(b, 2.0), n1 = segment_frames(b, 1.5), n2 = segment_frames(b, 1.0);
  CHECK(n0 + n1 + n2 == static_cast<int>(std::lround(4.5 * fps)));
  CHECK(app.generated.frames == n0 + n1 + n2);
  CHECK(app.view.play.frames == n0 + n1 + n2);
  CHECK(app.view.sequence.starts == std::vector<int>{0, n0, n0 + n1});
  CHECK(app.view.play.title.find("sequence of 3 segments") != std::string::npos);
  // Exactly the plan of these labels in this order, blend included.
  const std::vector<ClipSegment> plan{{0, 0, 2.0}, {1, 2, 1.5}, {2, 3, 1.0, 1, 0.5f}};
  const FeatureRig rig = app::rig_of(b);
  const Motion expected = make_clip(b, rig, sequence_plan(app, plan));
  CHECK(max_difference(app.generated, expected) == 0);
  // Without its blend the third segment is another clip.
  std::vector<ClipSegment> unblended = plan;
  unblended[2].emotion_b = -1;
  unblended[2].mix = 0;
  CHECK(max_difference(app.generated, make_clip(b, rig, sequence_plan(app, unblended))) > 1e-4);
  const Motion abc = app.generated;

  // An edit while it plays: the middle segment's activity. The frames of the
  // first segment before its transition stay; the middle ones change.
  test::frames(app, 20);
  const int clock_frame = app.view.play.frame;
  REQUIRE(clock_frame > 0);
  ui::SegmentView middle = segs[1];
  middle.activity = 3;
  app.apply(ui::cmd::EditSegment{1, middle});
  test::frames(app, 1);
  CHECK(app.undo_past.size() == steps + 1);
  CHECK(app.view.edit.undo_what == "segment 2");
  CHECK(app.view.play.frame >= clock_frame);  // it played on from where it was
  const Motion edited = app.generated;
  const int J = edited.joint_count();
  const int k = std::min({static_cast<int>(std::lround(0.5 * fps)), n0 / 2, n1 / 2});
  double before = 0, within = 0;
  for (int f = 0; f < n0 - k; ++f)
    for (int j = 0; j < J; ++j)
      before = std::max(
          before, static_cast<double>((edited.rotation(f, j).coeffs() - abc.rotation(f, j).coeffs())
                                          .cwiseAbs()
                                          .maxCoeff()));
  for (int f = n0 + k; f < n0 + n1; ++f)
    for (int j = 0; j < J; ++j)
      within += (edited.rotation(f, j).coeffs() - abc.rotation(f, j).coeffs()).norm();
  CHECK(before < 1e-6);
  CHECK(within > 1e-3);
  // A drag of a segment's length is one step.
  ui::SegmentView longer = app.view.sequence.segments[0];
  longer.seconds = 2.5f;
  app.apply(ui::cmd::EditSegment{0, longer, false});
  longer.seconds = 3.0f;
  app.apply(ui::cmd::EditSegment{0, longer, true});
  test::frames(app, 1);
  CHECK(app.undo_past.size() == steps + 2);
  CHECK(app.generated.frames == segment_frames(b, 3.0) + n1 + n2);
  app.apply(ui::cmd::Undo{});
  app.apply(ui::cmd::Undo{});
  test::frames(app, 1);
  CHECK(max_difference(app.generated, abc) == 0);  // the sequence before both edits
  // The first segment's own cut into the second: the plan with that
  // segment's transition, one undo step.
  ui::SegmentView cut = app.view.sequence.segments[0];
  cut.transition = 0;
  app.apply(ui::cmd::EditSegment{0, cut, false});
  test::frames(app, 1);
  std::vector<ClipSegment> with_cut = plan;
  with_cut[0].transition_s = 0;
  CHECK(max_difference(app.generated, make_clip(b, rig, sequence_plan(app, with_cut))) == 0);
  CHECK(max_difference(app.generated, abc) > 1e-4);
  app.apply(ui::cmd::Undo{});
  test::frames(app, 1);
  CHECK(max_difference(app.generated, abc) == 0);

  // Reorder: the last segment up, then undo and redo it.
  app.apply(ui::cmd::MoveSegment{2, -1});
  REQUIRE(segs.size() == 3);
  CHECK(segs[1].activity == 2);
  CHECK(segs[2].activity == 1);
  CHECK(app.view.edit.undo_what == "move segment up");
  test::frames(app, 1);
  const Motion acb = app.generated;
  CHECK(acb.frames == n0 + n2 + n1);
  CHECK(max_difference(acb, make_clip(b, rig, sequence_plan(app, {plan[0], plan[2], plan[1]}))) ==
        0);
  app.apply(ui::cmd::MoveSegment{2, +1});  // past the end: nothing, and no step
  CHECK(app.view.edit.undo_what == "move segment up");
  app.apply(ui::cmd::Undo{});
  CHECK(segs[1].activity == 1);
  test::frames(app, 1);
  CHECK(max_difference(app.generated, abc) == 0);
  app.apply(ui::cmd::Redo{});
  CHECK(segs[1].activity == 2);
  test::frames(app, 1);
  CHECK(max_difference(app.generated, acb) == 0);

  // Remove the first, undo it.
  app.apply(ui::cmd::RemoveSegment{0});
  REQUIRE(segs.size() == 2);
  CHECK(segs[0].activity == 2);
  test::frames(app, 1);
  CHECK(app.generated.frames == n2 + n1);
  app.apply(ui::cmd::Undo{});
  REQUIRE(segs.size() == 3);
  CHECK(segs[0].activity == 0);
  test::frames(app, 1);
  CHECK(max_difference(app.generated, acb) == 0);

  // Export writes the sequence that plays, every frame of it.
  const std::string path = o.config_dir + "/sequence.bvh";
  app.apply(ui::cmd::ExportBvh{
      path, 300, static_cast<float>(fps)});  // a sequence ignores the single clip's length
  REQUIRE(app.view.exporting.error.empty());
  const BvhReadResult r = load_bvh(path);
  CHECK(r.motion.frames == acb.frames);
  CHECK(bvh_difference(acb, r.motion) < 1e-6);
  app.apply(ui::cmd::ExportGltf{path, 0, static_cast<float>(fps)});
  REQUIRE(app.view.exporting.error.empty());
  const Motion g = load_gltf(o.config_dir + "/sequence.glb");
  CHECK(g.frames == acb.frames);
  // At another rate: the same 4.5 s, resampled.
  app.apply(ui::cmd::ExportBvh{path, 0, 24});
  REQUIRE(app.view.exporting.error.empty());
  CHECK(load_bvh(path).motion.frames == static_cast<int>(std::lround(acb.duration() * 24)));

  // The Generate panel's clip again: a change of its labels leaves the
  // sequence (kept, not playing), and the clip is as long as Export says.
  app.apply(ui::cmd::SetLabels{1, 1, 1, 0});
  test::frames(app, 1);
  CHECK_FALSE(app.view.sequence.playing);
  CHECK(segs.size() == 3);
  CHECK(app.generated.frames == segment_frames(b, 10));
  app.apply(ui::cmd::SetClipSeconds{3});
  test::frames(app, 1);
  CHECK(app.generated.frames == segment_frames(b, 3));
  // Its plan: the labels and the code for every window.
  ClipPlan single;
  single.activity = 1;
  single.emotion = 1;
  single.code = app.view.gen.z;
  single.frames = segment_frames(b, 3);
  single.foot_lock = app.ui.foot_lock;
  CHECK(max_difference(app.generated, make_clip(b, rig, single)) == 0);
  // Exported at the model's rate for its length, it is what plays.
  app.apply(ui::cmd::ExportBvh{path, app.generated.frames, static_cast<float>(fps)});
  REQUIRE(app.view.exporting.error.empty());
  const BvhReadResult one = load_bvh(path);
  CHECK(one.motion.frames == app.generated.frames);
  CHECK(bvh_difference(app.generated, one.motion) < 1e-6);
  // The foot lock's switch reaches the plan.
  app.apply(ui::cmd::SetFootLock{true});
  test::frames(app, 1);
  single.foot_lock = true;
  CHECK(max_difference(app.generated, make_clip(b, rig, single)) == 0);

  // Clear is one step too; undone, the sequence plays again when asked.
  app.apply(ui::cmd::ClearSequence{});
  CHECK(segs.empty());
  app.apply(ui::cmd::PlaySequence{true});
  CHECK_FALSE(app.view.sequence.playing);
  CHECK_FALSE(app.view.sequence.error.empty());
  app.apply(ui::cmd::Undo{});
  CHECK(segs.size() == 3);
}

TEST_CASE("the sequence is kept between sessions in the settings file", "[ui][app][sequence]") {
  auto o = test::headless("app-sequence-settings");
  o.model = test::write_model(o.config_dir, 8);
  o.save_settings = true;
  {
    app::App app(o);
    app.apply(ui::cmd::SetLabels{1, 2, 3, 0.25f});
    app.apply(ui::cmd::AddSegment{1.5f});
    app.apply(ui::cmd::SetTransition{0.3f});
    ui::SegmentView own = app.view.sequence.segments[0];
    own.transition = 0.75f;
    app.apply(ui::cmd::EditSegment{0, own, false});
  }
  app::App again(o);
  REQUIRE(again.view.sequence.segments.size() == 1);
  const ui::SegmentView& s = again.view.sequence.segments[0];
  CHECK(s.activity == 1);
  CHECK(s.emotion_a == 2);
  CHECK(s.emotion_b == 3);
  CHECK(s.mix == 0.25f);
  CHECK(s.seconds == 1.5f);
  CHECK(s.transition == 0.75f);
  CHECK(again.view.sequence.transition_s == 0.3f);
}
