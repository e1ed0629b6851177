#include "core/path/path_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/base/error.h"
#include "core/formats/bvh.h"
#include "core/motion/foot_contacts.h"
#include "core/synthesis/clip_plan.h"

namespace saae {

namespace {

bool wanted(const std::vector<std::string>& only, const std::string& name) {
  return only.empty() || std::find(only.begin(), only.end(), name) != only.end();
}

std::string figure(double v, const char* format = "%.3g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace

std::vector<PathCase> check_path_cases(double h) {
  const auto p = [h](double x, double z) {
    return PathPoint{static_cast<float>(x * h), static_cast<float>(z * h)};
  };
  return {
      {"straight", {p(0, 0), p(0, 6)}},
      {"curve", {p(0, 0), p(1.2, 2), p(0, 4), p(-1.2, 6)}},
      {"corners", {p(0, 0), p(0, 3), p(3, 3), p(3, 6)}},
  };
}

PathCheckReport check_paths(const ModelBundle& bundle, const FeatureRig& rig, const Dataset& real,
                            const PathCheckOptions& o) {
  if (bundle.activities.empty() || bundle.emotions.empty())
    throw Error("the path check needs a model with labels (a csaae)");
  PathCheckReport report;
  report.options = o;
  const double height = rest_height(rig.skeleton);
  report.body_height = height;
  const std::vector<PathCase> cases = check_path_cases(height);
  if (!o.bvh_dir.empty()) std::filesystem::create_directories(o.bvh_dir);
  for (std::size_t a = 0; a < bundle.activities.size(); ++a) {
    for (std::size_t e = 0; e < bundle.emotions.size(); ++e) {
      if (!wanted(o.activities, bundle.activities[a]) || !wanted(o.emotions, bundle.emotions[e]))
        continue;
      // The real clips of the pair, by name (the dataset may order its
      // labels otherwise).
      double pace_sum = 0;
      int clips = 0;
      for (const Clip& c : real.clips) {
        if (real.activities.at(static_cast<std::size_t>(c.activity)) != bundle.activities[a] ||
            real.emotions.at(static_cast<std::size_t>(c.emotion)) != bundle.emotions[e])
          continue;
        if (!c.motion)
          throw Error("the path check needs the dataset's motions (DatasetOptions::keep_motions)");
        pace_sum += clip_pace(*c.motion);
        ++clips;
      }
      if (clips == 0) continue;
      const double real_pace = pace_sum / clips;
      const bool named = !o.activities.empty();
      if (!named && real_pace < o.min_real_pace * height) continue;
      double straight_skating = 0;
      for (const PathCase& pc : cases) {
        PathCheck row;
        row.activity = static_cast<int>(a);
        row.emotion = static_cast<int>(e);
        row.path = pc.name;
        row.real_pace = real_pace;
        ClipPlan plan;
        plan.activity = row.activity;
        plan.emotion = row.emotion;
        plan.seed = o.seed;
        plan.detail = o.detail;
        plan.path = pc.points;
        const Motion made = make_clip(bundle, rig, plan, &row.info);
        // Measured as read back from its BVH, which is what a user gets.
        const std::string name = bundle.activities[a] + "_" + bundle.emotions[e] + "_" + pc.name;
        Motion m;
        if (o.bvh_dir.empty()) {
          m = parse_bvh(write_bvh(made).text, name).motion;
        } else {
          const std::string file = (std::filesystem::path(o.bvh_dir) / (name + ".bvh")).string();
          save_bvh(file, made);
          m = load_bvh(file).motion;
        }
        row.fit = measure_path_fit(m, pc.points, rig.floor);
        if (pc.name == "straight") straight_skating = row.fit.moving_skating;
        row.straight_skating = straight_skating;
        const PathFit& f = row.fit;
        std::string failed;
        const auto check = [&](bool ok, const std::string& what) {
          if (!ok) failed += (failed.empty() ? "" : ", ") + what;
        };
        check(f.median_distance <= o.max_median * height, "median distance");
        check(f.max_distance <= o.max_max * height, "max distance");
        check(f.end_distance <= o.max_end * height, "end");
        const double ratio = real_pace > 0 ? f.pace / real_pace : 0;
        check(ratio >= o.min_pace && ratio <= o.max_pace, "pace");
        // A BVH holds its numbers to 6 decimals; a foot on the floor may
        // read a hair under it.
        check(f.lowest_foot >= -1e-3 * height, "foot under the floor");
        if (pc.name == "corners")
          check(straight_skating > 0 ? f.turn_skating <= o.max_turn_skating * straight_skating
                                     : f.turn_skating == 0,
                "skating in the turns");
        row.failed = failed;
        row.pass = failed.empty();
        report.passed += row.pass ? 1 : 0;
        if (o.progress)
          o.progress(name + ": distance median " + figure(100 * f.median_distance / height) +
                     "% max " + figure(100 * f.max_distance / height) + "% of the height, end " +
                     figure(100 * f.end_distance / height) + "%, pace " + figure(ratio) +
                     "x the real clips'" + (row.pass ? "" : " FAILED: " + failed));
        report.rows.push_back(std::move(row));
      }
    }
  }
  if (report.rows.empty())
    throw Error(
        "no label pair to check: the dataset has no clips of the labels asked for, or none of its "
        "pairs "
        "travels (name them with --activities)");
  return report;
}

std::string path_check_markdown(const ModelBundle& bundle, const PathCheckReport& r) {
  std::string md = "Clips along a path, read back from BVH: " + std::to_string(r.passed) + " of " +
                   std::to_string(r.rows.size()) +
                   " pass (distance from the path as % of the body's height: median <= " +
                   figure(100 * r.options.max_median) +
                   ", max <= " + figure(100 * r.options.max_max) +
                   "; end <= " + figure(100 * r.options.max_end) + "%; pace " +
                   figure(r.options.min_pace) + "x to " + figure(r.options.max_pace) +
                   "x the real clips'; turn skating <= " + figure(r.options.max_turn_skating) +
                   "x the straight clip's).\n\n";
  md +=
      "| labels | path | seconds | median % | max % | end % | pace | real pace | ratio | turn "
      "skating | straight "
      "skating | lean out (deg) | lowest foot | |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const PathCheck& row : r.rows) {
    const PathFit& f = row.fit;
    const double h = r.body_height > 0 ? r.body_height : 1;
    md += "| " + bundle.activities[static_cast<std::size_t>(row.activity)] + "/" +
          bundle.emotions[static_cast<std::size_t>(row.emotion)] + " | " + row.path + " | " +
          figure(f.seconds) + " | " + figure(100 * f.median_distance / h, "%.2f") + " | " +
          figure(100 * f.max_distance / h, "%.2f") + " | " +
          figure(100 * f.end_distance / h, "%.2f") + " | " + figure(f.pace, "%.1f") + " | " +
          figure(row.real_pace, "%.1f") + " | " +
          figure(row.real_pace > 0 ? f.pace / row.real_pace : 0, "%.2f") + " | " +
          (row.path == "corners" ? figure(f.turn_skating, "%.2f") : "") + " | " +
          figure(row.straight_skating, "%.2f") + " | " +
          (row.path == "corners" ? figure(f.turn_lean_out, "%.1f") : "") + " | " +
          figure(f.lowest_foot, "%.2f") + " | " + (row.pass ? "pass" : "FAIL: " + row.failed) +
          " |\n";
  }
  return md;
}

}  // namespace saae
