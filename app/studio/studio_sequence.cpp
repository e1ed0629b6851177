// app/studio/studio_sequence.cpp: the plan of what the studio plays, and the
// sequence on the timeline.
//
// What plays from a model is always a clip plan (core/synthesis/clip_plan.h),
// the same function `saae generate` uses: the Generate panel's labels
// (an emotion blend) and code for the clip's length, or the sequence's
// segments. The view, BVH/glTF export and video export decode that one plan,
// so what is watched is what is written. A sequence is decoded once per
// edit; each edit is one undo step (record_edit, studio_commands.cpp).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/studio/studio_app.h"
#include "app/studio/overloaded.h"

namespace saae::app {

namespace {

// The longest segment and transition the panel accepts: an hour, as
// parse_sequence does for `saae generate --sequence`.
constexpr float kMaxSeconds = 3600;

// A segment's labels inside the model's classes (a sequence kept from a
// session with another model may name labels this one lacks), its blend
// dropped where the two emotions are one, and a length of at least a frame.
ui::SegmentView clamp_segment(const ModelConfig& cfg, ui::SegmentView s) {
  s.activity = std::clamp(s.activity, 0, std::max(cfg.A - 1, 0));
  s.emotion_a = std::clamp(s.emotion_a, 0, std::max(cfg.E - 1, 0));
  s.emotion_b = std::clamp(s.emotion_b, 0, std::max(cfg.E - 1, 0));
  s.mix = std::isfinite(s.mix) ? std::clamp(s.mix, 0.0f, 1.0f) : 0.0f;
  s.seconds = std::isfinite(s.seconds) ? std::clamp(s.seconds, 0.05f, kMaxSeconds) : 2.0f;
  s.transition = std::isfinite(s.transition) && s.transition >= 0 ? std::min(s.transition, kMaxSeconds) : -1.0f;
  return s;
}

ClipSegment clip_segment(const ModelConfig& cfg, const ui::SegmentView& v) {
  const ui::SegmentView s = clamp_segment(cfg, v);
  ClipSegment c;
  c.activity = cfg.C() > 0 ? s.activity : 0;
  c.emotion = cfg.C() > 0 ? s.emotion_a : 0;
  c.seconds = s.seconds;
  c.transition_s = s.transition;
  if (cfg.C() > 0 && s.mix > 0 && s.emotion_b != s.emotion_a) {
    c.emotion_b = s.emotion_b;
    c.mix = s.mix;
  }
  return c;
}

}  // namespace

bool App::plays_sequence() const {
  return bundle && view.sequence.playing && !view.sequence.segments.empty();
}

bool App::plays_generated() const {
  return plays_sequence() ||
         (bundle && !view.gen.z.empty() && view.gen.origin.rfind("clip ", 0) != 0);
}

ClipPlan App::view_plan() const {
  const ModelConfig& cfg = bundle->model.config;
  ClipPlan plan;
  plan.foot_lock = ui.foot_lock;
  plan.detail = ui.detail;
  if (plays_sequence()) {
    for (const ui::SegmentView& s : view.sequence.segments)
      plan.segments.push_back(clip_segment(cfg, s));
    plan.transition_s = std::clamp(view.sequence.transition_s, 0.0f, kMaxSeconds);
    plan.seed = 1;  // as `saae generate --sequence` without --seed
    return plan;
  }
  const ui::GenerateView& g = view.gen;
  ClipSegment labels = clip_segment(cfg, {g.activity, g.emotion_a, g.emotion_b, g.emotion_mix, 1});
  plan.activity = labels.activity;
  plan.emotion = labels.emotion;
  plan.emotion_b = labels.emotion_b;
  plan.mix = labels.mix;
  plan.code = g.z;  // the Generate panel's code, for every window
  plan.frames = clip_seconds > 0 ? segment_frames(*bundle, clip_seconds) : 0;
  // A loop needs 8 frames (make_clip refuses fewer): a shorter clip plays open.
  plan.loop = ui.loop_clip && (plan.frames > 0 ? plan.frames : cfg.T) >= 8;
  return plan;
}

void App::apply_sequence(const ui::Command& command) {
  ui::SequenceView& s = view.sequence;
  ui::GenerateView& g = view.gen;
  const int n = static_cast<int>(s.segments.size());
  auto in_range = [&](int i) { return i >= 0 && i < n; };
  // Only an edit of what plays needs a new decode.
  auto edited = [&] {
    s.error.clear();
    if (s.playing) regenerate = true;
  };
  std::visit(
      overloaded{
          [&](const ui::cmd::AddSegment& c) {
            if (!bundle) {
              s.error = "Train or load a model first: a segment takes the Generate panel's labels.";
              return;
            }
            record_edit("add segment", false, false);
            const ui::SegmentView seg =
                clamp_segment(bundle->model.config,
                              {g.activity, g.emotion_a, g.emotion_b, g.emotion_mix, c.seconds});
            const int at = c.at >= 0 && c.at < n ? c.at : n;
            s.segments.insert(s.segments.begin() + at, seg);
            edited();
          },
          [&](const ui::cmd::RemoveSegment& c) {
            if (!in_range(c.index)) return;
            record_edit("remove segment", false, false);
            s.segments.erase(s.segments.begin() + c.index);
            if (s.segments.empty() && s.playing) {
              // Nothing left to play: back to the Generate panel's clip.
              s.playing = false;
              regenerate = true;
            }
            edited();
          },
          [&](const ui::cmd::MoveSegment& c) {
            const int to = c.index + c.delta;
            if (!in_range(c.index) || !in_range(to) || c.delta == 0) return;
            record_edit(c.delta < 0 ? "move segment up" : "move segment down", false, false);
            const ui::SegmentView seg = s.segments[c.index];
            s.segments.erase(s.segments.begin() + c.index);
            s.segments.insert(s.segments.begin() + to, seg);
            edited();
          },
          [&](const ui::cmd::EditSegment& c) {
            if (!in_range(c.index) || !bundle) return;
            const ui::SegmentView seg = clamp_segment(bundle->model.config, c.segment);
            if (seg == s.segments[c.index]) return;
            record_edit("segment " + std::to_string(c.index + 1), c.merge, true);
            s.segments[c.index] = seg;
            edited();
          },
          [&](const ui::cmd::SetTransition& c) {
            const float t = std::isfinite(c.seconds) ? std::clamp(c.seconds, 0.0f, kMaxSeconds)
                                                     : s.transition_s;
            if (t == s.transition_s) return;
            record_edit("transition", c.merge, true);
            s.transition_s = t;
            edited();
          },
          [&](const ui::cmd::ClearSequence&) {
            if (s.segments.empty()) return;
            record_edit("clear sequence", false, false);
            s.segments.clear();
            if (s.playing) {
              s.playing = false;
              regenerate = true;
            }
            edited();
          },
          [&](const ui::cmd::PlaySequence& c) {
            if (c.on && (!bundle || s.segments.empty())) {
              s.error = bundle ? "Add a segment first: the sequence is empty."
                               : "Train or load a model first.";
              return;
            }
            if (s.playing == c.on) return;
            s.playing = c.on;
            s.error.clear();
            if (!c.on && g.origin.rfind("clip ", 0) == 0 && view.data.selected_clip >= 0) {
              // The dataset clip that played before the sequence plays again.
              apply(ui::cmd::SelectClip{view.data.selected_clip});
              return;
            }
            regenerate = true;
          },
          [&](const ui::cmd::SetClipSeconds& c) {
            const float t =
                std::isfinite(c.seconds) ? std::clamp(c.seconds, 0.0f, 36000.0f) : clip_seconds;
            ui.export_seconds = t;
            if (t == clip_seconds) return;
            clip_seconds = t;
            if (plays_generated() && !plays_sequence()) regenerate = true;
          },
          [](const auto&) {},
      },
      command);
}

}  // namespace saae::app
