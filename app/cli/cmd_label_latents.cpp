// saae label-latents MODEL --data DIR: fits a csaae's label latents (where
// each label pair's training codes lie, core/model/saae_model.h) to the training
// windows of its dataset and writes them into the model file, for models
// saved before training fitted them. The split and windows are those of
// training (same --seed and --stride); the file is replaced atomically.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "app/cli/model_args.h"
#include "core/base/error.h"
#include "core/data/dataset.h"
#include "core/eval/eval.h"
#include "core/eval/experiment.h"
#include "core/model/model_file.h"
#include "core/model/training_data.h"

namespace saae::app {

int cmd_label_latents(int argc, char** argv) {
  CLI::App cli{"Fit a conditional SAAE's label latents (where each activity x emotion pair's training codes lie, "
               "which generation samples around) to its dataset's training windows and save them in the model "
               "file. Training does this itself; this is for files saved without them."};
  cli.name("saae label-latents");
  RefitArgs a;
  add_refit_options(cli, a, "csaae model file (.safetensors)");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    ModelBundle b = load_model_file(a.model_path);
    const ModelConfig& cfg = b.model.config;
    if (cfg.kind != ModelKind::csaae)
      throw Error(a.model_path + ": a " + std::string(model_kind_name(cfg.kind)) +
                  " model; label latents belong to conditional (csaae) models");
    const Dataset ds = refit_dataset(b, a);
    const EvalData data = make_eval_data(ds, cfg.T, a.stride, a.seed);
    const int N = static_cast<int>(data.train.size());
    b.label_latents = label_latents_of(b.model, norm_stats(b), ds, data.train);
    int pairs = 0;
    for (int c : b.label_latents->count) pairs += c >= 2;
    const std::string dest = a.out.empty() ? a.model_path : a.out;
    save_model_file(dest, b);
    std::fprintf(stderr,
                 "saae label-latents: %d training windows, %d of %d label pairs with codes of their own; "
                 "wrote %s\n",
                 N, pairs, cfg.A * cfg.E, dest.c_str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "saae label-latents: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace saae::app
