// saae export-windows --data DIR -o WINDOWS.safetensors: the normalised
// training windows, labels, split and everything a model file needs, as
// one file for a trainer outside the studio (pytorch/train.py). The layout
// is described in core/model/window_export.h and the README ("Training at
// scale"). A folder is streamed in chunks of clips, so a dataset larger
// than memory can be exported.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/model/window_export.h"

namespace saae::app {

int cmd_export_windows(int argc, char** argv) {
  CLI::App cli{
      "Write a dataset's normalised training windows, labels, train/validation/test split and "
      "model-file metadata as one safetensors file, for pytorch/train.py (Training at scale)."};
  cli.name("saae export-windows");
  std::string data, out;
  WindowExportOptions opt;
  cli.add_option("--data", data, "Dataset folder, or demo")->required();
  cli.add_option("--out,-o", out, "Windows file to write (WINDOWS.safetensors)")->required();
  cli.add_option("--window", opt.T, "Frames per window (T), as the model to train will have")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cli.add_option("--stride", opt.stride, "Frames between window starts (0: T/4, as saae train)")
      ->check(CLI::NonNegativeNumber);
  cli.add_option("--fps", opt.fps, "Resample clips to this frame rate (0: keep)")
      ->check(CLI::NonNegativeNumber);
  cli.add_option("--seed", opt.seed,
                 "Seed of the train/validation/test split (saae train's --seed)")
      ->capture_default_str();
  cli.add_option("--threads", opt.threads, "Threads reading clips (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  cli.add_option("--chunk-clips", opt.chunk_clips, "Clips held in memory at once")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  bool quiet = false;
  cli.add_flag("--quiet,-q", quiet, "No progress lines");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  if (!quiet)
    opt.progress = [](const std::string& s) {
      std::fprintf(stderr, "saae export-windows: %s\n", s.c_str());
      std::fflush(stderr);
    };
  try {
    const WindowExportSummary s = export_windows(data, out, opt);
    std::fprintf(stderr,
                 "saae export-windows: wrote %s (%.1f MB): D = %d; train %d clips, %lld windows; "
                 "val %d clips, "
                 "%lld windows; test %d clips, %lld windows\n",
                 out.c_str(), static_cast<double>(s.bytes) / 1e6, s.D, s.clips[0],
                 static_cast<long long>(s.windows[0]), s.clips[1],
                 static_cast<long long>(s.windows[1]), s.clips[2],
                 static_cast<long long>(s.windows[2]));
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "saae export-windows: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace saae::app
