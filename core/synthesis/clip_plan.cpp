#include "core/synthesis/clip_plan.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "core/base/error.h"
#include "core/motion/foot_lock.h"
#include "core/synthesis/path_follow.h"
#include "core/synthesis/synthesis.h"

namespace saae {

namespace {

float smoothstep(float t) {
  t = std::clamp(t, 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// Frames of one labelled piece: decoded along its own latent path (or the
// fixed code) for its labels, the emotion blended with emotion_b by mix.
FeatureMatrix piece_features(const ModelBundle& bundle, const ClipPlan& plan, int activity,
                             int emotion, int emotion_b, float mix, int frames,
                             std::uint64_t seed) {
  std::vector<float> codes = plan.code;
  if (codes.empty()) {
    std::mt19937_64 rng(seed);
    codes =
        latent_path(bundle, rng, activity, emotion, window_count(bundle, frames), emotion_b, mix);
  }
  FeatureMatrix x = decode_frames(bundle, codes, activity, emotion, frames, emotion_b, mix);
  if (plan.detail && bundle.detail)
    add_detail_noise(*bundle.detail, activity, emotion, emotion_b, mix, x.data(),
                     static_cast<int>(x.rows()), seed ^ 0x6a09e667f3bcc909ull);
  return x;
}

// The foot lock of a model's clip: on the floor of the model's data, where
// its file knows it (FootLockOptions::floor).
FootLockOptions lock_on_floor(const FeatureRig& rig) {
  FootLockOptions o;
  o.floor = rig.floor;
  return o;
}

// The loop's cross-fade length for a clip of n frames and windows of T.
int loop_blend(int n, int T) {
  return std::clamp(T / 4, 4, std::max(1, n / 2));
}

// A closed loop (its rows a cycle) turned to start where its pose changes
// least from the frame before, which becomes its seam. The cross-fade made
// the seam one of the loop's own steps, but a step as it falls: on a jump's
// take-off or a walk's swing it is 1.5 to 2.7 typical steps, and a loop that
// starts there starts in mid-flight. The pose's change is the rot6d blocks'
// in the data's own units (the normalised features' differences times the
// features' standard deviations), summed over the joints' norms as
// motion_stats measures a step; the first of equal frames wins.
FeatureMatrix start_where_stillest(const ModelBundle& bundle, const FeatureMatrix& loop) {
  const int n = static_cast<int>(loop.rows()), J = static_cast<int>((loop.cols() - 4) / 6);
  const Eigen::Map<const Eigen::RowVectorXf> sd(bundle.norm_std.data(), loop.cols());
  int start = 0;
  double stillest = 0;
  for (int f = 0; f < n; ++f) {
    const Eigen::RowVectorXf d = (loop.row(f) - loop.row((f + n - 1) % n)).cwiseProduct(sd);
    double step = 0;
    for (int j = 0; j < J; ++j) step += d.segment(6 * j, 6).norm();
    if (f == 0 || step < stillest) {
      stillest = step;
      start = f;
    }
  }
  if (start == 0) return loop;
  FeatureMatrix out(n, loop.cols());
  out << loop.bottomRows(n - start), loop.topRows(start);
  return out;
}

// A loop's feet locked as the loop plays. Locked on its own, the clip's
// first and last frames would be judged apart (a contact held at the end,
// another at the start, a body settled differently), and the loop's seam,
// which the cross-fade made one of its own steps, would open again. So the
// lock runs over the loop with its own end before it and its own start
// after it (a whole lap each, up to 10 s of it), its trajectory integrated
// on through them as a game repeating the clip with root motion would, and
// one lap of the middle is kept, from the loop's frame `offset` on (below
// the pad): the lock sees the loop's end before its start and its start
// after its end. The laps are converted from the start that puts that frame
// where the clip starts unlocked (at the origin, facing as the model's clip
// does).
//
// `stillest`, when given, receives the frame of the loop (below the pad)
// into which the locked laps step least: the rotations' change summed over
// the joints but the trajectory joint (whose turn a seam holds, and the
// loop gap leaves out), the step from the lap before into the loop's frame
// 0 included. See make_clip.
Motion locked_loop(const ModelBundle& bundle, const FeatureRig& rig, const FeatureMatrix& x,
                   bool closing_frame, int offset = 0, int* stillest = nullptr) {
  const int F = static_cast<int>(x.rows());
  const int K = loop_blend(F, bundle.model.config.T);
  const double fps = bundle.frame_time > 0 ? 1.0 / static_cast<double>(bundle.frame_time) : 30.0;
  const int pad = std::min(F, std::max(K, static_cast<int>(std::lround(10 * fps))));
  offset = std::clamp(offset, 0, pad - 1);
  FeatureMatrix laps(F + 2 * pad, x.cols());
  laps << x.bottomRows(pad), x, x.topRows(pad);
  // The kept lap's first frame in the laps.
  const int at = pad + offset;
  // Where that frame is when the laps start at the origin: a move to
  // (mid.x, mid.z) and a turn by what the laps before it turned (a heading
  // read off a pose also holds the decoder's own turn of the trajectory
  // joint, so the frame's own is taken off). Starting from the inverse
  // brings it to the origin.
  const int tj = rig.layout.trajectory_joint;
  const TrajectoryStart first = trajectory_start(features_to_clip(bundle, x.topRows(1), rig), tj);
  const TrajectoryStart mid = trajectory_start(
      motion_frames(features_to_clip(bundle, laps.topRows(at + 1), rig), at, 1), tj);
  TrajectoryStart start;
  start.heading = first.heading - mid.heading;
  const Eigen::Vector3d back = Eigen::AngleAxisd(start.heading, Eigen::Vector3d::UnitY()) *
                               Eigen::Vector3d(mid.x, 0.0, mid.z);
  start.x = static_cast<float>(-back.x());
  start.z = static_cast<float>(-back.z());
  const Motion raw = features_to_clip(bundle, laps, rig, start);
  const Motion locked = foot_lock(raw, lock_on_floor(rig));
  if (stillest) {
    double least = 0;
    *stillest = 0;
    for (int f = 0; f < pad; ++f) {
      double step = 0;
      for (int j = 0; j < locked.joint_count(); ++j)
        if (j != tj)
          step +=
              static_cast<double>(locked.rotation(pad + f - 1, j)
                                      .normalized()
                                      .angularDistance(locked.rotation(pad + f, j).normalized()));
      if (f == 0 || step < least) {
        least = step;
        *stillest = f;
      }
    }
  }
  Motion out = motion_frames(locked, at, closing_frame ? F + 1 : F);
  // The laps are locked alike but for where the lock's choices fall (a
  // long stand cut into steps at other frames, say), so the kept lap's
  // last frames are blended into the lap before's, which flow into the
  // kept lap's first frame: over the blend, each joint's locked rotation
  // goes to the lap before's and the lock's move of each translation (the
  // body settled onto the ground) to that lap's move.
  for (int i = 0; i < K; ++i) {
    const int f = F - K + i, here = at + f, before = here - F;
    const float w = smoothstep(static_cast<float>(i + 1) / static_cast<float>(K));
    for (int j = 0; j < out.joint_count(); ++j) {
      if (j != tj)
        out.rotation(f, j) =
            locked.rotation(here, j).slerp(w, locked.rotation(before, j)).normalized();
      const Eigen::Vector3f moved_here = locked.translation(here, j) - raw.translation(here, j);
      const Eigen::Vector3f moved_before =
          locked.translation(before, j) - raw.translation(before, j);
      out.translation(f, j) += w * (moved_before - moved_here);
    }
  }
  if (closing_frame) {
    // The first frame again, one lap on: its own pose (as locked), where
    // the trajectory has carried it, so the seam interpolates into frame 0.
    for (int j = 0; j < out.joint_count(); ++j) {
      if (j != tj) out.rotation(F, j) = out.rotation(0, j);
      out.translation(F, j) =
          raw.translation(at + F, j) + (out.translation(0, j) - raw.translation(at, j));
    }
  }
  return out;
}

}  // namespace

double model_fps(const ModelBundle& bundle) {
  return bundle.frame_time > 0 ? 1.0 / static_cast<double>(bundle.frame_time) : 30.0;
}

int segment_frames(const ModelBundle& bundle, double seconds) {
  return std::max(1, static_cast<int>(std::lround(seconds * model_fps(bundle))));
}

EmotionBlend parse_emotion_blend(const ModelBundle& bundle, const std::string& text) {
  EmotionBlend out;
  const auto plus = text.find('+');
  if (plus == std::string::npos) {
    out.emotion = find_label(bundle.emotions, text, "emotion");
    return out;
  }
  const auto at = text.find('@', plus);
  if (at == std::string::npos || text.find('+', plus + 1) != std::string::npos)
    throw Error("emotion blend '" + text +
                "': expected one emotion, or two as EMOTION+EMOTION@MIX (e.g. sad+happy@0.3)");
  out.emotion = find_label(bundle.emotions, text.substr(0, plus), "emotion");
  out.emotion_b = find_label(bundle.emotions, text.substr(plus + 1, at - plus - 1), "emotion");
  const std::string mix = text.substr(at + 1);
  const double v = whole_number(mix);
  if (!(v >= 0 && v <= 1))
    throw Error("emotion blend '" + text + "': the mix '" + mix + "' must be a number from 0 to 1");
  out.mix = static_cast<float>(v);
  return out;
}

std::vector<ClipSegment> parse_sequence(const ModelBundle& bundle, const std::string& text) {
  std::vector<ClipSegment> out;
  std::stringstream ss(text);
  std::string piece;
  int index = 0;
  while (std::getline(ss, piece, ',')) {
    ++index;
    const std::string where = "--sequence piece " + std::to_string(index) + " '" + piece + "'";
    std::vector<std::string> fields;
    for (std::size_t from = 0;;) {
      const auto colon = piece.find(':', from);
      fields.push_back(
          piece.substr(from, colon == std::string::npos ? std::string::npos : colon - from));
      if (colon == std::string::npos) break;
      from = colon + 1;
    }
    if (fields.size() != 3 && fields.size() != 4)
      throw Error(where +
                  ": expected activity:emotion:seconds[:transition], e.g. walk:neutral:3 or "
                  "walk:neutral:3:1");
    ClipSegment s;
    s.activity = find_label(bundle.activities, fields[0], "activity");
    try {
      const EmotionBlend e = parse_emotion_blend(bundle, fields[1]);
      s.emotion = e.emotion;
      s.emotion_b = e.emotion_b;
      s.mix = e.mix;
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
    // A length in seconds, (0, 3600]; a transition may also be 0 (a cut).
    const auto seconds = [&](const std::string& field, bool zero_ok) {
      const double v = whole_number(field);
      if (!std::isfinite(v) || v > 3600 || (zero_ok ? v < 0 : !(v > 0)))
        throw Error(where + ": '" + field + "' is not a length in seconds (" +
                    (zero_ok ? "0 or more" : "more than 0") + ", at most 3600)");
      return v;
    };
    s.seconds = seconds(fields[2], false);
    if (fields.size() == 4) s.transition_s = seconds(fields[3], true);
    out.push_back(s);
  }
  if (out.empty()) throw Error("--sequence is empty; expected e.g. walk:neutral:3,run:angry:2");
  return out;
}

FeatureMatrix close_loop(const FeatureMatrix& x, int k) {
  const int rows = static_cast<int>(x.rows());
  if (k < 1 || k >= rows) throw Error("close_loop: the blend must be shorter than the clip");
  const int n = rows - k;
  FeatureMatrix out = x.topRows(n);
  for (int i = 0; i < k; ++i) {
    // w runs from 0 (row 0 is x[n], the frame after x[n-1]) to 1 (row k-1
    // is x[k-1], the frame before x[k]), so both joins are the clip's own
    // steps and only the middle of the blend is new.
    const float w = k > 1 ? smoothstep(static_cast<float>(i) / static_cast<float>(k - 1)) : 1.0f;
    out.row(i) = (1.0f - w) * x.row(n + i) + w * x.row(i);
  }
  return out;
}

FeatureMatrix plan_features(const ModelBundle& bundle, const ClipPlan& plan) {
  const ModelConfig& cfg = bundle.model.config;
  if (plan.segments.empty()) {
    const int frames = plan.frames > 0 ? plan.frames : cfg.T;
    if (frames > 1000000) throw Error("at most 1,000,000 frames can be generated at once");
    if (!plan.loop)
      return piece_features(bundle, plan, plan.activity, plan.emotion, plan.emotion_b, plan.mix,
                            frames, plan.seed);
    if (frames < 8) throw Error("a loop needs at least 8 frames");
    const int k = loop_blend(frames, cfg.T);
    return start_where_stillest(
        bundle, close_loop(piece_features(bundle, plan, plan.activity, plan.emotion, plan.emotion_b,
                                          plan.mix, frames + k, plan.seed),
                           k));
  }
  std::vector<int> lengths;
  long total = 0;
  for (const ClipSegment& s : plan.segments) {
    lengths.push_back(segment_frames(bundle, s.seconds));
    total += lengths.back();
  }
  if (total > 1000000) throw Error("at most 1,000,000 frames can be generated at once");
  const int wanted =
      std::max(0, static_cast<int>(std::lround(plan.transition_s * model_fps(bundle))));
  FeatureMatrix out(total, cfg.D);
  long at = 0;
  FeatureMatrix tail;  // the previous segment's extra frames, to cross-fade
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const ClipSegment& s = plan.segments[i];
    const int n = lengths[i];
    // The overlap with the next segment: the transition, but never more than
    // half of either segment, so each keeps a stretch of its own labels.
    const int fade = s.transition_s >= 0
                         ? static_cast<int>(std::lround(s.transition_s * model_fps(bundle)))
                         : wanted;
    const int k = i + 1 < plan.segments.size() ? std::min({fade, n / 2, lengths[i + 1] / 2}) : 0;
    const FeatureMatrix piece = piece_features(bundle, plan, s.activity, s.emotion, s.emotion_b,
                                               s.mix, n + k, plan.seed + 0x9e3779b97f4a7c15ull * i);
    FeatureMatrix own = piece.topRows(n);
    for (int t = 0; t < tail.rows(); ++t) {
      // From the previous segment's own next frame (t = 0) to this one's.
      const float w = tail.rows() > 1
                          ? smoothstep(static_cast<float>(t) / static_cast<float>(tail.rows() - 1))
                          : 1.0f;
      own.row(t) = (1.0f - w) * tail.row(t) + w * own.row(t);
    }
    out.middleRows(at, n) = own;
    at += n;
    tail = piece.bottomRows(k);
  }
  return out;
}

Motion make_clip(const ModelBundle& bundle, const FeatureRig& rig, const ClipPlan& plan,
                 PathClipInfo* path_info) {
  if (!plan.path.empty()) return make_path_clip(bundle, rig, plan, path_info);
  const FeatureMatrix x = plan_features(bundle, plan);
  const bool loop = plan.loop && plan.segments.empty();
  if (plan.foot_lock && loop) {
    // The lock moves the legs (a contact held, a knee solved), so the
    // locked laps' stillest frame need not be the unlocked loop's, where
    // plan_features put the seam: on the demo's default models a few
    // locked loops met their seam while a leg was being brought to its
    // contact, at 1.5 to 1.9 typical steps. So the loop is kept from the
    // frame the locked laps step into least. The laps are converted again
    // to start it at the origin; the lock, which reads the feet's heights
    // and speeds, makes the same choices on the moved laps.
    int stillest = 0;
    Motion m = locked_loop(bundle, rig, x, plan.loop_closing_frame, 0, &stillest);
    return stillest == 0 ? m : locked_loop(bundle, rig, x, plan.loop_closing_frame, stillest);
  }
  if (loop && plan.loop_closing_frame) {
    FeatureMatrix closed(x.rows() + 1, x.cols());
    closed << x, x.topRows(1);
    return features_to_clip(bundle, closed, rig);
  }
  Motion m = features_to_clip(bundle, x, rig);
  if (plan.foot_lock) m = foot_lock(m, lock_on_floor(rig));
  return m;
}

}  // namespace saae
