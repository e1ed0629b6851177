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
#include "core/base/error.h"
#include "core/data/dataset.h"
#include "core/model/model_file.h"
#include "core/model/training_data.h"

namespace saae::app {

int cmd_detail(int argc, char** argv) {
  CLI::App cli{"Fit a model's detail (the fast shake and tremor of its training windows that its reconstructions "
               "lack, which generated clips then carry as noise of the same spectrum) and save it in the model "
               "file. Training does this itself; this is for files saved without it. --no-detail on generate, "
               "render and eval-clips leaves it out."};
  cli.name("saae detail");
  std::string model_path, data_dir, out;
  std::uint64_t seed = 1;
  int stride = 0;
  cli.add_option("MODEL", model_path, "Model file (.safetensors)")->required()->check(CLI::ExistingFile);
  cli.add_option("--data", data_dir, "The dataset it was trained on (folder, or 'demo')")->required();
  cli.add_option("--seed", seed, "Seed of the split, as in training (--split-seed, default 1)");
  cli.add_option("--stride", stride, "Window stride in frames, as in training (0: T/4)");
  cli.add_option("-o,--out", out, "Write here instead of replacing MODEL");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    ModelBundle b = load_model_file(model_path);
    const ModelConfig& cfg = b.model.config;
    const Dataset ds = load_dataset_or_demo(data_dir);
    if (b.activities != ds.activities || b.emotions != ds.emotions || cfg.D != ds.dim())
      throw Error(model_path + ": its labels or features differ from " + data_dir + "'s");
    if (stride <= 0) stride = std::max(1, cfg.T / 4);
    // Training's split (with its fallback for a corpus too small to split),
    // cut with the model's own normalisation.
    const Split split = make_training_data(ds, cfg.T, stride, seed).split;
    const WindowSet windows = make_window_set(ds, norm_stats(b), split.train, cfg.T, stride);
    const auto [first, last] = detail_features(b.skeleton.joint_count(), cfg.D);
    b.detail = fit_detail_noise(b.model, windows, static_cast<int>(b.activities.size()),
                                static_cast<int>(b.emotions.size()), 1.0f / b.frame_time, first, last);
    const DetailNoise& d = *b.detail;
    long shaking = 0;
    for (std::size_t i = kDetailOrder; i < d.ar.size(); i += kDetailStride) shaking += d.ar[i] > 0;
    const std::string dest = out.empty() ? model_path : out;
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
