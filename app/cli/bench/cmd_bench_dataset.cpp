// saae bench dataset --data DIR|demo: how long loading a dataset takes (read,
// parse, features, in parallel) and the process's peak memory afterwards.
// With --windows T it also prepares the training data as `saae train` does
// (split, statistics, windows of T frames at stride T/4) and reports what
// the windows hold as views of each clip's frames against what copying every
// window would hold.
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/data/dataset.h"
#include "core/base/error.h"
#include "core/model/training_data.h"

namespace saae::app {

int cmd_bench_dataset(int argc, char** argv) {
  CLI::App cli{"Time loading a dataset folder (or demo) into features; report peak memory."};
  cli.name("saae bench dataset");
  std::string dir;
  bool json = false;
  int window_T = 0;
  DatasetOptions options;
  cli.add_option("--data", dir, "Dataset folder, or demo")->required();
  cli.add_option("--fps", options.fps, "Resample every clip to this frame rate")->check(CLI::PositiveNumber);
  cli.add_option("--threads", options.threads, "Threads (0: all cores)")->check(CLI::NonNegativeNumber);
  cli.add_option("--windows", window_T, "Also cut training windows of T frames (stride T/4), as saae train does")
      ->check(CLI::PositiveNumber);
  cli.add_flag("--json", json, "Print the figures as JSON");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  const auto t0 = std::chrono::steady_clock::now();
  Dataset d;
  try {
    d = load_dataset_or_demo(dir, options);
  } catch (const Error& e) {
    std::fprintf(stderr, "saae bench dataset: error: %s\n", e.what());
    return 1;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double windows_s = 0, views_mb = 0, copies_mb = 0;
  long windows = 0;
  if (window_T > 0) {
    const auto w0 = std::chrono::steady_clock::now();
    try {
      const TrainingData td = make_training_data(d, window_T, std::max(1, window_T / 4), 1);
      windows_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      const double mb = 1024.0 * 1024.0;
      windows = td.train.count() + td.val.count();
      views_mb = static_cast<double>(td.train.frames.size() + td.val.frames.size()) * sizeof(float) / mb;
      copies_mb = static_cast<double>(windows) * window_T * d.dim() * sizeof(float) / mb;
    } catch (const Error& e) {
      std::fprintf(stderr, "saae bench dataset: error: %s\n", e.what());
      return 1;
    }
  }
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  const double peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // Linux reports KiB
  const double feature_mb = static_cast<double>(d.total_frames()) * d.dim() * sizeof(float) / (1024.0 * 1024.0);
  if (json) {
    nlohmann::json j;
    j["data"] = dir;
    j["clips"] = d.clips.size();
    j["frames"] = d.total_frames();
    j["seconds"] = s;
    j["frames_per_second"] = d.total_frames() / s;
    j["peak_rss_mb"] = peak_mb;
    j["features_mb"] = feature_mb;
    if (window_T > 0) {
      j["windows"] = windows;
      j["windows_seconds"] = windows_s;
      j["windows_views_mb"] = views_mb;
      j["windows_if_copied_mb"] = copies_mb;
    }
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s: %zu clips, %lld frames loaded in %.3f s (%.0f frames/s); features %.1f MB, peak RSS %.1f MB\n",
                dir.c_str(), d.clips.size(), d.total_frames(), s, d.total_frames() / s, feature_mb, peak_mb);
  }
  if (window_T > 0 && !json)
    std::printf("%ld training windows of %d frames prepared in %.3f s: %.1f MB as views of the clips' frames "
                "(%.1f MB if every window were copied)\n",
                windows, window_T, windows_s, views_mb, copies_mb);
  return 0;
}

}  // namespace saae::app
