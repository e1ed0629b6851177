// core/eval/clip_check.h: the long-clip check. For every label pair a dataset
// has real clips of, a long clip and a short loop made as `saae generate`
// makes them (core/synthesis/clip_plan.h), measured against the real clips of
// the same labels: does the long clip keep moving, are its joins smooth, does
// the loop close? It is `saae eval-clips`.
//
// The window metrics of core/eval/eval.h score windows of T frames; a clip
// of 30 s is stitched from dozens of them along a latent path, and what goes
// wrong there (joins that pop, a walk that dies out into a stand, a loop
// whose seam jumps) shows only in the whole clip.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/data/dataset.h"
#include "core/eval/metrics.h"
#include "core/model/model_file.h"

namespace saae {

struct ClipCheckOptions {
  double seconds = 30;     // the long clip's length
  int loop_frames = 90;    // the loop's length in frames; 0: no loop
  std::uint64_t seed = 1;  // of the clips' latent paths
  bool foot_lock = true;
  bool detail = true;  // the model's detail noise (ClipPlan::detail)
  // A pair passes when its long clip's acceleration p99/median is at most
  // max_accel_ratio times the real clips' (no seam or pop sharper than the
  // real motion's own peaks), its median angular speed at least
  // min_motion_ratio times theirs (it keeps moving), and its loop's gap at
  // most max_loop_gap typical frame-to-frame steps.
  double max_accel_ratio = 1.5;
  double min_motion_ratio = 0.5;
  double max_loop_gap = 1.5;
  // Only these labels (names, as the model has them); empty: all.
  std::vector<std::string> activities, emotions;
  std::function<void(const std::string&)> progress;  // one line per pair ("walk/sad: motion ...")
};

struct PairClipCheck {
  int activity = 0, emotion = 0;  // the model's label indices
  int real_clips = 0;
  // The real clips' means: median angular speed, acceleration p99/median.
  double real_speed = 0, real_accel_ratio = 0;
  MotionStats clip;                // the long clip's
  std::optional<double> loop_gap;  // the loop's, over its median step
  double motion_ratio() const {
    return real_speed > 0 ? clip.median_angular_speed / real_speed : 0;
  }
  double accel_ratio() const {
    return real_accel_ratio > 0 ? clip.accel_p99_over_median / real_accel_ratio : 0;
  }
};

struct ClipCheckReport {
  ClipCheckOptions options;
  std::vector<PairClipCheck> pairs;
  // Pairs passing each test, and both of the long clip's at once.
  int smooth = 0, moving = 0, both = 0, loops = 0;
};

// Throws saae::Error when the model has no labels (not a csaae), or when the
// dataset has no clip of any pair the options ask for.
ClipCheckReport check_clips(const ModelBundle& bundle, const FeatureRig& rig, const Dataset& real,
                            const ClipCheckOptions& options);

std::string clip_check_markdown(const ModelBundle& bundle, const ClipCheckReport& report);
// The report as a JSON object (counts, options and a "pairs" list), one entry
// of `saae eval-clips --json`'s "models".
nlohmann::json clip_check_json(const ModelBundle& bundle, const ClipCheckReport& report);

}  // namespace saae
