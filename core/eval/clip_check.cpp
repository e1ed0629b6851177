#include "core/eval/clip_check.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "core/synthesis/clip_plan.h"

namespace saae {

namespace {

int index_of(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

// The model's indices of the asked labels (all when none are asked); an
// unknown name is an error that lists the model's.
std::vector<int> chosen(const std::vector<std::string>& model_names,
                        const std::vector<std::string>& asked, const char* what) {
  std::vector<int> out;
  if (asked.empty()) {
    for (int i = 0; i < static_cast<int>(model_names.size()); ++i) out.push_back(i);
    return out;
  }
  for (const std::string& a : asked) {
    const int i = index_of(model_names, a);
    if (i < 0) {
      std::string known;
      for (const std::string& n : model_names) known += (known.empty() ? "" : ", ") + n;
      throw Error(std::string("unknown ") + what + " '" + a + "' (the model's: " + known + ")");
    }
    out.push_back(i);
  }
  return out;
}

char mark(bool ok) {
  return ok ? 'y' : '-';
}

}  // namespace

ClipCheckReport check_clips(const ModelBundle& bundle, const FeatureRig& rig, const Dataset& real,
                            const ClipCheckOptions& o) {
  const ModelConfig& cfg = bundle.model.config;
  if (cfg.kind != ModelKind::csaae &&
      !(cfg.kind == ModelKind::saae && cfg.prior == PriorKind::mixture))
    throw Error(
        "the clip check makes a clip of every label pair: it needs a csaae model or an saae "
        "trained with --prior mixture");
  if (!(o.seconds > 0)) throw Error("the long clip needs a positive length in seconds");
  const std::vector<int> acts = chosen(bundle.activities, o.activities, "activity");
  const std::vector<int> emos = chosen(bundle.emotions, o.emotions, "emotion");
  ClipCheckReport rep;
  rep.options = o;
  for (const int a : acts)
    for (const int e : emos) {
      // The real clips of the pair, by name: the dataset may order its
      // labels differently from the model.
      PairClipCheck p;
      p.activity = a;
      p.emotion = e;
      for (const Clip& c : real.clips) {
        if (real.activities.at(c.activity) != bundle.activities[a] ||
            real.emotions.at(c.emotion) != bundle.emotions[e])
          continue;
        if (!c.motion)
          throw Error("the clip check needs the dataset's motions (DatasetOptions::keep_motions)");
        const MotionStats s = motion_stats(*c.motion);
        p.real_speed += s.median_angular_speed;
        p.real_accel_ratio += s.accel_p99_over_median;
        ++p.real_clips;
      }
      if (p.real_clips == 0) continue;
      p.real_speed /= p.real_clips;
      p.real_accel_ratio /= p.real_clips;
      ClipPlan plan;
      plan.activity = a;
      plan.emotion = e;
      plan.seed = o.seed;
      plan.foot_lock = o.foot_lock;
      plan.detail = o.detail;
      plan.frames = segment_frames(bundle, o.seconds);
      p.clip = motion_stats(make_clip(bundle, rig, plan));
      if (o.loop_frames > 0) {
        plan.frames = o.loop_frames;
        plan.loop = true;
        p.loop_gap = motion_stats(make_clip(bundle, rig, plan)).loop_gap_over_step;
      }
      const bool smooth = p.accel_ratio() <= o.max_accel_ratio,
                 moving = p.motion_ratio() >= o.min_motion_ratio;
      rep.smooth += smooth;
      rep.moving += moving;
      rep.both += smooth && moving;
      rep.loops += p.loop_gap && *p.loop_gap <= o.max_loop_gap;
      if (o.progress) {
        char line[256];
        int used = std::snprintf(line, sizeof line, "%s/%s: motion %.2fx, acceleration %.2fx",
                                 bundle.activities[a].c_str(), bundle.emotions[e].c_str(),
                                 p.motion_ratio(), p.accel_ratio());
        if (p.loop_gap && used > 0 && used < static_cast<int>(sizeof line))
          std::snprintf(line + used, sizeof line - static_cast<std::size_t>(used),
                        ", loop gap %.2f", *p.loop_gap);
        o.progress(line);
      }
      rep.pairs.push_back(p);
    }
  if (rep.pairs.empty()) throw Error("the dataset has no clip of the label pairs asked for");
  return rep;
}

std::string clip_check_markdown(const ModelBundle& bundle, const ClipCheckReport& r) {
  const ClipCheckOptions& o = r.options;
  const int n = static_cast<int>(r.pairs.size());
  std::string s;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%g s clips%s%s of %d label pairs, against the real clips of the same labels:\n\n"
                "- keep moving (median angular speed >= %.2gx the real clips'): %d of %d\n"
                "- smooth joins (acceleration p99/median <= %.2gx the real clips'): %d of %d\n"
                "- both: **%d of %d**\n",
                o.seconds, o.foot_lock ? "" : " (no foot lock)", o.detail ? "" : " (no detail)", n,
                o.min_motion_ratio, r.moving, n, o.max_accel_ratio, r.smooth, n, r.both, n);
  s += buf;
  if (o.loop_frames > 0) {
    std::snprintf(
        buf, sizeof buf,
        "- %d-frame loops closing (last frame to first <= %.2g typical steps): %d of %d\n",
        o.loop_frames, o.max_loop_gap, r.loops, n);
    s += buf;
  }
  s += "\n| activity | emotion | real clips | motion | acceleration | loop gap | moving | smooth | "
       "loops |\n"
       "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const PairClipCheck& p : r.pairs) {
    char gap[32] = "";
    if (p.loop_gap) std::snprintf(gap, sizeof gap, "%.2f", *p.loop_gap);
    std::snprintf(buf, sizeof buf, "| %s | %s | %d | %.2fx | %.2fx | %s | %c | %c | %c |\n",
                  bundle.activities[p.activity].c_str(), bundle.emotions[p.emotion].c_str(),
                  p.real_clips, p.motion_ratio(), p.accel_ratio(), gap,
                  mark(p.motion_ratio() >= o.min_motion_ratio),
                  mark(p.accel_ratio() <= o.max_accel_ratio),
                  p.loop_gap ? mark(*p.loop_gap <= o.max_loop_gap) : ' ');
    s += buf;
  }
  return s;
}

nlohmann::json clip_check_json(const ModelBundle& bundle, const ClipCheckReport& r) {
  nlohmann::json j;
  j["seconds"] = r.options.seconds;
  j["loop_frames"] = r.options.loop_frames;
  j["seed"] = r.options.seed;
  j["foot_lock"] = r.options.foot_lock;
  j["detail"] = r.options.detail && bundle.detail.has_value();
  j["pairs_total"] = r.pairs.size();
  j["moving"] = r.moving;
  j["smooth"] = r.smooth;
  j["both"] = r.both;
  if (r.options.loop_frames > 0) j["loops"] = r.loops;
  j["pairs"] = nlohmann::json::array();
  for (const PairClipCheck& p : r.pairs) {
    nlohmann::json q = {{"activity", bundle.activities[p.activity]},
                        {"emotion", bundle.emotions[p.emotion]},
                        {"real_clips", p.real_clips},
                        {"real_median_angular_speed", p.real_speed},
                        {"real_accel_p99_over_median", p.real_accel_ratio},
                        {"median_angular_speed", p.clip.median_angular_speed},
                        {"accel_p99_over_median", p.clip.accel_p99_over_median},
                        {"motion_ratio", p.motion_ratio()},
                        {"accel_ratio", p.accel_ratio()}};
    if (p.loop_gap) q["loop_gap_over_step"] = *p.loop_gap;
    j["pairs"].push_back(q);
  }
  return j;
}

}  // namespace saae
