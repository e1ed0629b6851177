// saae dataset DIR|demo: what a dataset folder (or the built-in demo corpus)
// holds once loaded: clips, frames, skeleton, frame rate, duration, the
// activity and emotion labels and how many clips each pair has.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/data/dataset.h"
#include "core/base/error.h"

namespace saae::app {

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

}  // namespace

int cmd_dataset(int argc, char** argv) {
  CLI::App cli{"Describe a dataset folder (labels.csv, Bandai Namco layout or ACTIVITY/EMOTION folders) "
               "or the built-in demo corpus (\"demo\")."};
  cli.name("saae dataset");
  std::string path;
  bool json = false;
  DatasetOptions options;
  cli.add_option("DIR", path, "Dataset folder, or demo")->required();
  cli.add_flag("--json", json, "Print JSON (clips, frames, joints, fps, duration, activities, emotions, table)");
  cli.add_option("--fps", options.fps, "Resample every clip to this frame rate")->check(CLI::PositiveNumber);
  cli.add_option("--threads", options.threads, "Threads for loading (0: all cores)")->check(CLI::NonNegativeNumber);
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  Dataset d;
  try {
    d = load_dataset_or_demo(path, options);
  } catch (const Error& e) {
    std::fprintf(stderr, "saae dataset: error: %s\n", e.what());
    return 1;
  }
  double seconds = 0;
  float fps_lo = 1e30f, fps_hi = 0;
  for (const Clip& c : d.clips) {
    seconds += c.frames * static_cast<double>(c.frame_time);
    fps_lo = std::min(fps_lo, 1.0f / c.frame_time);
    fps_hi = std::max(fps_hi, 1.0f / c.frame_time);
  }
  const bool one_rate = fps_hi - fps_lo < 1e-3f * fps_hi;
  const auto table = label_table(d);
  const std::string trajectory = d.skeleton().joints[d.rig.layout.trajectory_joint].name;
  if (json) {
    nlohmann::json j;
    j["source"] = d.source;
    j["layout"] = d.layout;
    j["clips"] = d.clips.size();
    j["frames"] = d.total_frames();
    j["joints"] = d.joints();
    j["feature_dim"] = d.dim();
    j["trajectory_joint"] = trajectory;
    j["fps"] = one_rate ? nlohmann::json(fps_lo) : nlohmann::json(nullptr);
    j["fps_min"] = fps_lo;
    j["fps_max"] = fps_hi;
    j["duration"] = seconds;
    j["activities"] = d.activities;
    j["emotions"] = d.emotions;
    j["table"] = table;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s (%s layout)\n", d.source.c_str(), d.layout.c_str());
  std::printf("clips: %zu, frames: %lld, joints: %d, feature dimension: %d, trajectory joint: %s\n",
              d.clips.size(), d.total_frames(), d.joints(), d.dim(), trajectory.c_str());
  if (one_rate)
    std::printf("fps: %.3g, duration: %.1f s\n", fps_lo, seconds);
  else
    std::printf("fps: %.3g to %.3g (mixed; --fps resamples), duration: %.1f s\n", fps_lo, fps_hi, seconds);
  std::printf("activities (%zu): %s\n", d.activities.size(), joined(d.activities).c_str());
  std::printf("emotions (%zu): %s\n", d.emotions.size(), joined(d.emotions).c_str());
  std::printf("clips per activity (rows) and emotion (columns):\n");
  size_t w0 = 0;
  for (const auto& a : d.activities) w0 = std::max(w0, a.size());
  std::printf("%*s", static_cast<int>(w0), "");
  for (const auto& e : d.emotions) std::printf(" %s", e.c_str());
  std::printf("\n");
  for (size_t a = 0; a < d.activities.size(); ++a) {
    std::printf("%-*s", static_cast<int>(w0), d.activities[a].c_str());
    for (size_t e = 0; e < d.emotions.size(); ++e)
      std::printf(" %*d", static_cast<int>(std::max<size_t>(d.emotions[e].size(), 1)), table[a][e]);
    std::printf("\n");
  }
  return 0;
}

}  // namespace saae::app
