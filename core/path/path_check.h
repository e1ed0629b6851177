// core/path/path_check.h: the path check, `saae eval-path`. For each label
// pair whose real clips travel, clips along three paths (a straight line,
// an S-curve and a path of 90-degree corners, sized by the body's height),
// made as `saae generate --path` makes them, written as BVH text, read
// back and measured (path_fit.h) against the thresholds below and the real
// clips' pace.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/data/dataset.h"
#include "core/model/model_file.h"
#include "core/path/path_fit.h"
#include "core/synthesis/path_follow.h"

namespace saae {

struct PathCheckOptions {
  std::uint64_t seed = 1;
  bool detail = true;
  // Only these labels (names); empty: every pair whose real clips travel
  // faster than min_real_pace body heights a second.
  std::vector<std::string> activities, emotions;
  double min_real_pace = 0.2;
  // Where to write each clip as ACTIVITY_EMOTION_PATH.bvh; empty: the BVH
  // text is read back without a file.
  std::string bvh_dir;
  // A clip passes when the root's median and largest distance from the
  // path are at most these fractions of the body's height, it ends within
  // max_end of the path's end, its pace is within [min_pace, max_pace] of
  // the real clips', no foot is under the floor (by more than the BVH's
  // rounding) and, on the corners, its feet skate in the turns at most
  // max_turn_skating times as much as the straight clip's while it walks.
  double max_median = 0.05, max_max = 0.15, max_end = 0.10;
  double min_pace = 0.7, max_pace = 1.3, max_turn_skating = 1.5;
  std::function<void(const std::string&)> progress;
};

// A test path: its name and points, sized for a body `height` tall.
struct PathCase {
  std::string name;
  std::vector<PathPoint> points;
};
std::vector<PathCase> check_path_cases(double height);

struct PathCheck {
  int activity = 0, emotion = 0;
  std::string path;  // the PathCase's name
  PathFit fit;
  PathClipInfo info;
  double real_pace = 0;         // clip_pace over the real clips of the labels, their mean
  double straight_skating = 0;  // the straight clip's moving_skating (for the corners' ratio)
  bool pass = false;
  std::string failed;  // what failed, "" when it passed
};

struct PathCheckReport {
  PathCheckOptions options;
  // The model's body height (rest_height of its rig), which every fraction
  // is of. (A BVH read back can stand a little otherwise in its rest pose:
  // a moving joint's first frame goes into its OFFSET.)
  double body_height = 0;
  std::vector<PathCheck> rows;
  int passed = 0;
};

// Throws saae::Error when no label pair qualifies, or the model has no labels.
PathCheckReport check_paths(const ModelBundle& bundle, const FeatureRig& rig, const Dataset& real,
                            const PathCheckOptions& options);

std::string path_check_markdown(const ModelBundle& bundle, const PathCheckReport& report);

}  // namespace saae
