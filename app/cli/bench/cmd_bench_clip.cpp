// saae bench clip: what a generated clip costs the studio, which decodes the
// clip that plays on every change of its labels, code or sequence.
//
// Times, in one run (so the ratios hold on a shared machine), the clip plan
// (core/synthesis/clip_plan.h, what the studio plays and exports) for a clip
// of --seconds with a fixed code, with and without the foot lock, and a
// sequence of three segments of the same total length; and, as the
// reference, the studio's earlier view: one decoder run of two windows (2T
// frames) with the same code, turned into a motion and foot-locked. The
// model is MODEL or, without one, a csaae of the default network with random
// weights on the demo corpus (the cost does not depend on the weights).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/bench/bench_stats.h"
#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/data/dataset.h"
#include "core/model/model_file.h"
#include "core/model/saae_model.h"
#include "core/model/training_data.h"
#include "core/motion/foot_lock.h"
#include "core/nn/saae_workspace.h"
#include "core/synthesis/clip_plan.h"
#include "core/synthesis/synthesis.h"

namespace saae::app {

namespace {

using clock_type = std::chrono::steady_clock;

// Median milliseconds of `reps` runs of f after two warm-up runs.
template <class F>
double time_ms(int reps, F&& f) {
  std::vector<double> ms;
  for (int r = 0; r < reps + 2; ++r) {
    const auto t0 = clock_type::now();
    f();
    const double t = std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
    if (r >= 2) ms.push_back(t);
  }
  return median(ms);
}

ModelBundle demo_bundle() {
  const Dataset d = load_dataset_or_demo("demo");
  const Split split = split_by_clip(d, 1);
  ModelBundle b = model_file_template(d, compute_norm_stats(d, split.train));
  b.model = make_model(
      model_preset("default", ModelKind::csaae, d.dim(), static_cast<int>(d.activities.size()),
                   static_cast<int>(d.emotions.size())),
      1);
  return b;
}

}  // namespace

int cmd_bench_clip(int argc, char** argv) {
  CLI::App cli{
      "Time the clip plan the studio plays and exports (a clip of --seconds, a 3-segment sequence) "
      "against one decoder run of two windows, the studio's earlier view."};
  cli.name("saae bench clip");
  std::string model_path;
  double seconds = 10;
  int reps = 10;
  bool json = false;
  cli.add_option("MODEL", model_path,
                 "Model file (.safetensors); default: the default network, random weights, on the "
                 "demo corpus");
  cli.add_option("--seconds", seconds, "Length of the clip (default 10)")
      ->check(CLI::Range(0.5, 600.0));
  cli.add_option("--reps", reps, "Timed repetitions (the median counts)")
      ->check(CLI::Range(1, 10000));
  cli.add_flag("--json", json, "Print the figures as one JSON line");
  if (int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    set_threads(1);  // the studio decodes on its UI thread alone
    const ModelBundle b = model_path.empty() ? demo_bundle() : load_model_file(model_path);
    const FeatureRig rig = model_rig(b, model_path.empty() ? "demo" : model_path);
    const ModelConfig& cfg = b.model.config;
    const std::vector<float> z(static_cast<std::size_t>(cfg.Z), 0.3f);
    const int A = std::max(cfg.A, 1), E = std::max(cfg.E, 1);
    ClipPlan clip;
    clip.activity = std::min(1, A - 1);
    clip.emotion = std::min(2, E - 1);
    clip.code = z;
    clip.frames = segment_frames(b, seconds);
    ClipPlan unlocked = clip;
    unlocked.foot_lock = false;
    ClipPlan sequence;
    for (int i = 0; i < 3; ++i)
      sequence.segments.push_back(ClipSegment{i % A, (i + 1) % E, seconds / 3});
    // The studio's earlier view: one decoder run of 2T frames for the code.
    std::vector<float> c(static_cast<std::size_t>(cfg.C()), 0.0f);
    if (cfg.C() > 0) c[clip.activity] = c[cfg.A + clip.emotion] = 1.0f;
    Workspace ws;
    const int window_frames = 2 * cfg.T;
    auto one_run = [&] {
      FeatureMatrix y(window_frames, cfg.D);
      decode(b.model, z.data(), c.empty() ? nullptr : c.data(), 1, window_frames, y.data(), ws);
      return foot_lock(features_to_clip(b, y, rig));
    };
    int frames = 0;
    const double ms_window = time_ms(reps, [&] { frames = one_run().frames; });
    const double ms_clip = time_ms(reps, [&] { frames = make_clip(b, rig, clip).frames; });
    const int clip_frames = frames;
    const double ms_unlocked = time_ms(reps, [&] { frames = make_clip(b, rig, unlocked).frames; });
    const double ms_sequence = time_ms(reps, [&] { frames = make_clip(b, rig, sequence).frames; });
    nlohmann::json j{{"bench", "clip"},
                     {"seconds", seconds},
                     {"T", cfg.T},
                     {"H", cfg.H},
                     {"Z", cfg.Z},
                     {"fps", model_fps(b)},
                     {"clip_frames", clip_frames},
                     {"sequence_frames", frames},
                     {"window_frames", window_frames},
                     {"reps", reps},
                     {"ms_window", ms_window},
                     {"ms_clip", ms_clip},
                     {"ms_clip_no_foot_lock", ms_unlocked},
                     {"ms_sequence", ms_sequence},
                     {"clip_over_window", ms_clip / ms_window}};
    if (json) {
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf(
          "clip plan, %g s (%d frames, T=%d, H=%d): %.2f ms (%.2f ms without the foot lock)\n",
          seconds, clip_frames, cfg.T, cfg.H, ms_clip, ms_unlocked);
      std::printf("sequence of 3 segments, %d frames: %.2f ms\n", frames, ms_sequence);
      std::printf(
          "one decoder run of %d frames, foot-locked (the earlier view): %.2f ms; clip / run %.2fx "
          "(median of %d)\n",
          window_frames, ms_window, ms_clip / ms_window, reps);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saae bench clip: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace saae::app
