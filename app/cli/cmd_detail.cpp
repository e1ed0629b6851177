// saae detail MODEL --data DIR: fits a model's detail noise (the fast shake
// of its training windows that its reconstructions lack,
// core/model/detail_noise.h) and writes it into the model file, for models
// saved before training fitted it. The split and windows are those of
// training (same --seed and --stride); the file is replaced atomically.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "app/cli/model_args.h"
#include "core/base/error.h"
#include "core/model/model_file.h"
#include "core/model/training_data.h"

namespace saae::app {

int cmd_detail(int argc, char** argv) {
  CLI::App cli{
      "Fit a model's detail (the fast shake and tremor of its training windows that its "
      "reconstructions "
      "lack, which generated clips then carry as noise of that spectrum) and save it in the model "
      "file. Training does this itself; this is for files saved without it. --no-detail on "
      "generate, "
      "render, eval and eval-clips leaves it out."};
  cli.name("saae detail");
  RefitArgs a;
  add_refit_options(cli, a, "Model file (.safetensors)");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    ModelBundle b = load_model_file(a.model_path);
    const ModelConfig& cfg = b.model.config;
    const Dataset ds = refit_dataset(b, a);
    // Training's split (with its fallback for a corpus too small to split),
    // cut with the model's own normalisation.
    const Split split = make_training_data(ds, cfg.T, a.stride, a.seed).split;
    const WindowSet windows = make_window_set(ds, norm_stats(b), split.train, cfg.T, a.stride);
    const FeatureRig rig = model_rig(b, a.model_path);
    b.detail = fit_detail_noise(b.model, windows, static_cast<int>(b.activities.size()),
                                static_cast<int>(b.emotions.size()), 1.0f / b.frame_time,
                                detail_features(b.skeleton, rig.layout.trajectory_joint, cfg.D));
    const DetailNoise& d = *b.detail;
    long shaking = 0;
    for (std::size_t i = kDetailOrder; i < d.ar.size(); i += kDetailStride) shaking += d.ar[i] > 0;
    const std::string dest = a.out.empty() ? a.model_path : a.out;
    save_model_file(dest, b);
    std::fprintf(stderr,
                 "saae detail: %d training windows; detail added to %ld of %ld features over the %d label pairs; "
                 "wrote %s\n",
                 windows.count(), shaking, static_cast<long>(d.ar.size() / kDetailStride), d.A * d.E, dest.c_str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "saae detail: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace saae::app
