// saae eval MODEL... --data DIR|demo: the evaluation of core/eval/eval.h on model
// files. Every model is measured on the same test windows of the dataset
// with the same evaluator (trained on the real training windows only, cached
// in --evaluator and reused while the dataset's fingerprint matches).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "app/cli/model_args.h"
#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/data/dataset.h"
#include "core/eval/eval.h"
#include "core/eval/experiment.h"
#include "core/model/model_file.h"
#include "core/model/training_data.h"

namespace saae::app {

namespace {
void progress(const std::string& s) {
  std::fprintf(stderr, "%s\n", s.c_str());
  std::fflush(stderr);
}
}  // namespace

int cmd_eval(int argc, char** argv) {
  CLI::App cli{
      "Evaluate model files on a dataset: Parzen log-likelihood (the SAAE paper's Table 1), recognition "
      "accuracy, FID, diversity, multimodality, restyling and plausibility, against the same test windows."};
  cli.name("saae eval");
  std::vector<std::string> paths;
  std::string data_dir, split = "test", out, evaluator_path, latent = "both";
  bool json = false, no_detail = false;
  int n_gen = 10000, n_metric = 1000, seeds = 20, stride = 0, evaluator_epochs = 30, threads = 0;
  std::uint64_t seed = 1;
  cli.add_option("MODEL", paths, "Model files (saae train)")->required()->check(CLI::ExistingFile);
  cli.add_option("--data", data_dir, "Dataset folder, or 'demo'")->required();
  cli.add_option("--split", split, "Evaluate on the test clips, or on all clips")->check(CLI::IsMember({"test", "all"}));
  std::string split_by, train_data_dir;
  cli.add_option("--split-by", split_by,
                 split_by_help() +
                     ". Default: the split the first model's file records when it was trained on "
                     "--data, else 'clip'")
      ->check(CLI::IsMember({"clip", "take"}));
  cli.add_option(
      "--train-data", train_data_dir,
      "The folder the models were trained on, when --data is other data (other takes of the same "
      "labels): novelty is measured against the training windows there. Without it, a model "
      "trained on other data than --data has no novelty figure");
  cli.add_flag("--json", json, "Print the figures as JSON (a 'models' list) on stdout");
  cli.add_option("--out", out, "Also write a markdown report here");
  cli.add_option("--n-gen", n_gen, "Generated windows per model for the Parzen estimator")->check(CLI::PositiveNumber);
  cli.add_option("--n-metric", n_metric, "Generated windows per seed for the other metrics")->check(CLI::Range(2, 1000000));
  cli.add_option("--seeds", seeds, "Seeds of the metrics (mean +- 1.96 std / sqrt(seeds))")->check(CLI::PositiveNumber);
  cli.add_option("--seed", seed, "Seed of the split (as in training) and of the sampling");
  cli.add_option("--stride", stride, "Window stride in frames (0: T/4)");
  cli.add_option("--evaluator", evaluator_path,
                 "Evaluator cache file (default: evaluator.safetensors beside the first model)");
  cli.add_option("--evaluator-epochs", evaluator_epochs, "Training epochs of the evaluator when it is (re)trained")
      ->check(CLI::PositiveNumber);
  cli.add_option("--latent", latent,
                 "csaae sampling: 'label' draws z around the asked label pair's training codes (fitted from the "
                 "training split when the file has none), 'prior' from the prior, 'both' reports each")
      ->check(CLI::IsMember({"label", "prior", "both"}));
  cli.add_flag(
      "--no-detail", no_detail,
      "Score the decoder's mean: leave out the detail the model file samples into generated clips "
      "(saae detail), which the generated windows otherwise carry");
  cli.add_option("--threads", threads, "Threads (0: default)");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    if (threads > 0) set_threads(threads);
    std::vector<ModelBundle> bundles;
    for (const std::string& p : paths) {
      progress("eval: loading " + p);
      bundles.push_back(load_model_file(p));
    }
    progress("eval: loading " + data_dir);
    const Dataset ds = load_dataset_or_demo(data_dir);
    std::optional<Dataset> train_ds;
    if (!train_data_dir.empty()) {
      progress("eval: loading " + train_data_dir + " (the training data)");
      train_ds = load_dataset_or_demo(train_data_dir);
    }
    const std::string ds_id = dataset_fingerprint(ds);
    if (split_by.empty()) {
      const auto& r = bundles.front().training_data;
      split_by = r && r->dataset_id == ds_id ? std::string(split_by_name(r->split_by)) : "clip";
      if (r && r->dataset_id == ds_id)
        progress("eval: split by " + split_by + ", as " + paths[0] + " was trained");
    }
    const int T = bundles.front().model.config.T;
    std::vector<EvalModel> models;
    for (std::size_t i = 0; i < bundles.size(); ++i) {
      const ModelBundle& b = bundles[i];
      const ModelConfig& c = b.model.config;
      if (c.T != T) throw Error(paths[i] + ": windows of " + std::to_string(c.T) + " frames, " + paths[0] +
                                " has " + std::to_string(T) + ": models are compared on the same windows");
      if (c.D != ds.dim())
        throw Error(paths[i] + ": a model of " + std::to_string(c.D) + " features, " + data_dir + " has " +
                    std::to_string(ds.dim()));
      if (c.kind == ModelKind::csaae && (b.activities != ds.activities || b.emotions != ds.emotions))
        throw Error(paths[i] + ": its labels differ from " + data_dir + "'s");
      EvalModel m;
      m.name = std::filesystem::path(paths[i]).stem().string();
      m.model = &b.model;
      m.stats = norm_stats(b);
      m.gaussian = b.gaussian;
      m.label_latents = b.label_latents;
      if (!no_detail) m.detail = b.detail;
      models.push_back(std::move(m));
    }
    if (stride <= 0) stride = std::max(1, T / 4);
    const EvalData data = make_eval_data(ds, T, stride, seed, split, parse_split_by(split_by));
    for (std::size_t i = 0; i < models.size(); ++i) {
      const std::optional<TrainingDataRecord>& r = bundles[i].training_data;
      std::string why;
      models[i].novelty = novelty_base(r, data, train_ds ? &*train_ds : nullptr, seed, stride, why);
      if (!models[i].novelty)
        progress("eval: " + models[i].name +
                 ": novelty cannot be measured and is left out: " + why);
      // A test split that holds clips the model trained on scores its
      // memory, not what it learned: say so, with the split it was made with.
      if (r && r->dataset_id == ds_id && split == "test") {
        const std::set<std::string> trained(r->train.begin(), r->train.end());
        int seen = 0;
        for (int c : data.split.test) seen += trained.count(ds.clips[c].name) > 0;
        if (seen > 0)
          progress("eval: warning: " + paths[i] + " trained on " + std::to_string(seen) +
                   " of the " + std::to_string(data.split.test.size()) +
                   " test clips; it was split by " + std::string(split_by_name(r->split_by)) +
                   " with seed " + std::to_string(r->split_seed) +
                   ": evaluate it with --split-by " + std::string(split_by_name(r->split_by)) +
                   " --seed " + std::to_string(r->split_seed));
      }
    }
    // csaae rows: with label latents, with the prior, or both (in that order).
    for (std::size_t i = models.size(); i-- > 0;) {
      EvalModel& m = models[i];
      if (m.model->config.kind != ModelKind::csaae) continue;
      if (latent != "prior" && !m.label_latents) {
        progress("eval: " + m.name + ": fitting its label latents to the training windows' codes");
        m.label_latents = label_latents_of(*m.model, m.stats, ds, data.train);
      }
      if (latent == "label") continue;
      EvalModel prior = m;
      prior.label_latents.reset();
      prior.name += ", z ~ prior";
      if (latent == "prior") m = std::move(prior);
      else models.insert(models.begin() + static_cast<std::ptrdiff_t>(i) + 1, std::move(prior));
    }
    if (evaluator_path.empty())
      evaluator_path = (std::filesystem::path(paths[0]).parent_path() / "evaluator.safetensors").string();
    EvaluatorSetup es;
    es.cache_path = evaluator_path;
    es.epochs = evaluator_epochs;
    es.seed = seed;
    es.progress = progress;
    const Evaluator evaluator = prepare_evaluator(data, seed, es);
    EvalOptions eo;
    eo.n_gen = n_gen;
    eo.n_metric = n_metric;
    eo.seeds = seeds;
    eo.seed = seed;
    eo.progress = progress;
    const EvalReport rep = evaluate_models(data, evaluator, models, eo);
    const std::string md = "# saae eval on " + data_dir + " (" + split + " split by " + split_by +
                           ", " + std::to_string(data.test.size()) + " windows)\n\n" +
                           eval_report_markdown(rep);
    if (!out.empty()) write_file_atomic(out, md);
    std::printf("%s", json ? eval_report_json(rep).c_str() : md.c_str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "saae eval: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace saae::app
