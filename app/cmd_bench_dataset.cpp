// saae bench dataset --data DIR|demo: how long loading a dataset takes (read,
// parse, features, in parallel) and the process's peak memory afterwards.
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "app/commands.h"
#include "core/dataset.h"
#include "core/error.h"

namespace saae::app {

int cmd_bench_dataset(int argc, char** argv) {
  CLI::App cli{"Time loading a dataset folder (or demo) into features; report peak memory."};
  cli.name("saae bench dataset");
  std::string dir;
  bool json = false;
  DatasetOptions options;
  cli.add_option("--data", dir, "Dataset folder, or demo")->required();
  cli.add_option("--fps", options.fps, "Resample every clip to this frame rate")->check(CLI::PositiveNumber);
  cli.add_option("--threads", options.threads, "Threads (0: all cores)")->check(CLI::NonNegativeNumber);
  cli.add_flag("--json", json, "Print the figures as JSON");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? 0 : 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  Dataset d;
  try {
    d = load_dataset_or_demo(dir, options);
  } catch (const Error& e) {
    std::fprintf(stderr, "saae bench dataset: error: %s\n", e.what());
    return 1;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s: %zu clips, %lld frames loaded in %.3f s (%.0f frames/s); features %.1f MB, peak RSS %.1f MB\n",
                dir.c_str(), d.clips.size(), d.total_frames(), s, d.total_frames() / s, feature_mb, peak_mb);
  }
  return 0;
}

}  // namespace saae::app
