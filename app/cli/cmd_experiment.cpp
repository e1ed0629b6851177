// saae experiment paper: the SAAE paper's comparison, reproduced end to end.
// Trains Seq2Seq, SAAE and conditional SAAE on one dataset with the same
// configuration, budget and seed, evaluates them on the same test windows
// (core/eval/eval.h) and writes a markdown report with the Parzen table beside the
// paper's, the field's metrics, and (when built with the renderer) a figure
// like the paper's Fig. 2: contact sheets of generated clips for two
// activities and two emotions.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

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

#ifdef SAAE_HAVE_RENDER
#include "render/contact_sheet.h"
#include "render/gl/gl_context.h"
#endif

namespace saae::app {

namespace {

void progress(const std::string& s) {
  std::fprintf(stderr, "%s\n", s.c_str());
  std::fflush(stderr);
}

std::string fixed(double v, int prec) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(prec);
  s << v;
  return s.str();
}

// The difference of two Parzen means on the same test windows, in units of
// the standard error of the per-window differences (paired) and of the two
// errors combined as if independent (the conservative reading).
struct Gap {
  double diff = 0, paired_se = 0, unpaired_se = 0;
};
Gap parzen_gap(const ParzenResult& better, const ParzenResult& worse) {
  Gap g;
  g.diff = better.mean_ll - worse.mean_ll;
  const std::size_t n = better.per_sample.size();
  if (n > 1 && worse.per_sample.size() == n) {
    double mean = 0, var = 0;
    for (std::size_t i = 0; i < n; ++i) mean += better.per_sample[i] - worse.per_sample[i];
    mean /= double(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double d = better.per_sample[i] - worse.per_sample[i] - mean;
      var += d * d;
    }
    g.paired_se = std::sqrt(var / double(n - 1)) / std::sqrt(double(n));
  }
  g.unpaired_se = std::hypot(better.std_error, worse.std_error);
  return g;
}

#ifdef SAAE_HAVE_RENDER
// Fig. 2 of the paper: one generated clip per (activity, emotion) of two
// activities and two emotions, each a row of a contact sheet. Returns the
// PNG's file name, or an empty string with the reason in `why`.
std::string render_figure(const EvalData& data, const TrainedModel& csaae, const std::string& out_dir,
                          std::uint64_t seed, std::string& why) {
  const Dataset& ds = *data.dataset;
  // The two most frequent activities and emotions of the training windows.
  std::vector<int> na(ds.activities.size()), ne(ds.emotions.size());
  for (const Window& w : data.train) {
    ++na[ds.clips[w.clip].activity];
    ++ne[ds.clips[w.clip].emotion];
  }
  auto top2 = [](const std::vector<int>& n) {
    std::vector<int> idx(n.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int>(i);
    std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return n[a] > n[b]; });
    idx.resize(std::min<std::size_t>(2, idx.size()));
    return idx;
  };
  const std::vector<int> acts = top2(na), emos = top2(ne);
  try {
    auto ctx = make_context(default_headless_backend(), 64, 64, false);
    Renderer renderer(*ctx);
    std::vector<Image> rows;
    const EvalModel m = eval_model(csaae);
    for (int a : acts)
      for (int e : emos) {
        const RowMatrixXf r = generate_rows(m, 1, data.T, {a}, {e}, seed + 31 * a + e);
        FeatureMatrix f = Eigen::Map<const FeatureMatrix>(r.data(), data.T, ds.dim());
        denormalise(f, csaae.stats);
        const Motion motion = features_to_motion(f, ds.rig);
        const std::vector<Actor> actors{{&motion, actor_color(0), 0.0f}};
        Camera cam;
        cam.yaw_deg = 60.0f;
        SheetOptions opt;
        opt.frames = 6;
        opt.columns = 6;
        opt.tile_width = 160;
        opt.tile_height = 200;
        Image sheet = render_contact_sheet(renderer, actors, make_stage(actors), cam, opt);
        draw_label(sheet, 4, sheet.height - 18, ds.activities[a] + " " + ds.emotions[e], 2, 0xffffffffu);
        rows.push_back(std::move(sheet));
      }
    const std::string name = "fig2-generated.png";
    write_png((std::filesystem::path(out_dir) / name).string(), tile_images(rows, 1, 0x202020ffu));
    return name;
  } catch (const Error& e) {
    why = e.what();
    return "";
  }
}
#endif

std::string take_list(const std::vector<int>& takes) {
  std::string s;
  for (int t : takes) s += (s.empty() ? "" : ", ") + std::to_string(t);
  return s;
}

}  // namespace

int cmd_experiment(int argc, char** argv) {
  CLI::App cli{
      "Reproduce the SAAE paper's comparison: train Seq2Seq, SAAE and conditional SAAE with the same "
      "budget and seed, evaluate them on the same test windows, write a markdown report."};
  cli.name("saae experiment");
  std::string which, data_dir, out_dir, preset = "default", evaluator_path;
  int epochs = 10, n_gen = 10000, n_metric = 1000, seeds = 20, stride = 0, evaluator_epochs = 30, threads = 0;
  long max_steps = 0;
  std::uint64_t seed = 1;
  cli.add_option("EXPERIMENT", which, "Which experiment: paper")->required()->check(CLI::IsMember({"paper"}));
  cli.add_option("--data", data_dir, "Dataset folder, or 'demo' for the built-in corpus")->required();
  cli.add_option("--out", out_dir, "Folder for report.md, eval.json and the figure")->required();
  cli.add_option("--epochs", epochs, "Training epochs per model (the same for all)")->check(CLI::PositiveNumber);
  cli.add_option("--max-steps", max_steps, "Stop each model after this many steps (0: no limit)");
  cli.add_option("--seed", seed, "Seed of the split, the initialisation, the batches and the sampling");
  cli.add_option("--config", preset, "Model configuration")->check(CLI::IsMember({"default", "tiny"}));
  cli.add_option("--n-gen", n_gen, "Generated windows per model for the Parzen estimator")->check(CLI::PositiveNumber);
  cli.add_option("--n-metric", n_metric, "Generated windows per seed for the other metrics")
      ->check(CLI::Range(2, 1000000));
  cli.add_option("--seeds", seeds, "Seeds of the metrics (mean +- 1.96 std / sqrt(seeds))")->check(CLI::PositiveNumber);
  cli.add_option("--stride", stride, "Window stride in frames (0: T/4)");
  cli.add_option("--evaluator", evaluator_path, "Evaluator cache file (default OUT/evaluator.safetensors)");
  cli.add_option("--evaluator-epochs", evaluator_epochs, "Training epochs of the evaluator")->check(CLI::PositiveNumber);
  cli.add_option("--threads", threads, "Threads (0: default)");
  std::string split_by = "clip";
  cli.add_option("--split-by", split_by, split_by_help())
      ->check(CLI::IsMember({"clip", "take"}))
      ->capture_default_str();
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    if (threads > 0) set_threads(threads);
    std::filesystem::create_directories(out_dir);
    if (evaluator_path.empty()) evaluator_path = (std::filesystem::path(out_dir) / "evaluator.safetensors").string();
    progress("experiment: loading " + data_dir);
    const Dataset ds = load_dataset_or_demo(data_dir);
    const int A = static_cast<int>(ds.activities.size()), E = static_cast<int>(ds.emotions.size());
    const ModelConfig base = model_preset(preset, ModelKind::saae, ds.dim(), A, E);
    if (stride <= 0) stride = std::max(1, base.T / 4);
    const SplitBy by = parse_split_by(split_by);
    const EvalData data = make_eval_data(ds, base.T, stride, seed, "test", by);
    const TrainingDataRecord record = training_data_record(ds, data.split, by, seed, stride);
    progress("experiment: " + std::to_string(ds.clips.size()) + " clips, windows train " +
             std::to_string(data.train.size()) + ", val " + std::to_string(data.val.size()) + ", test " +
             std::to_string(data.test.size()));

    EvaluatorSetup es;
    es.cache_path = evaluator_path;
    es.epochs = evaluator_epochs;
    es.seed = seed;
    es.progress = progress;
    bool reused = false;
    const auto te = std::chrono::steady_clock::now();
    const Evaluator evaluator = prepare_evaluator(data, seed, es, &reused);
    const double evaluator_sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - te).count();

    std::vector<TrainedModel> trained;
    for (ModelKind k : {ModelKind::seq2seq, ModelKind::saae, ModelKind::csaae}) {
      TrainBudget b;
      b.epochs = epochs;
      b.max_steps = max_steps;
      b.seed = seed;
      b.progress = progress;
      trained.push_back(train_for_experiment(data, model_preset(preset, k, ds.dim(), A, E), b));
      // Each model is kept beside the report, so that what the table says
      // about it can be looked at (saae render, generate, the studio).
      const TrainedModel& t = trained.back();
      ModelBundle bundle = model_file_template(ds, t.stats);
      bundle.model = t.model;
      if (k == ModelKind::seq2seq) bundle.gaussian = t.gaussian;
      bundle.label_latents = t.label_latents;
      bundle.training.epochs = epochs;
      bundle.training.steps = t.steps;
      bundle.training.L_rec = t.last_L_rec;
      bundle.training.val_L_rec = t.val_L_rec;
      bundle.training.lr = 1.0f;
      bundle.training.seconds = t.seconds;
      bundle.training_data = record;
      const std::string path =
          (std::filesystem::path(out_dir) / (std::string(model_kind_name(k)) + ".safetensors")).string();
      save_model_file(path, bundle);
      progress("experiment: wrote " + path);
    }
    std::vector<EvalModel> models;
    for (const TrainedModel& t : trained) models.push_back(eval_model(t));
    {
      std::string why;
      const std::optional<NoveltyBase> novelty =
          novelty_base(record, data, nullptr, seed, stride, why);
      if (!novelty) progress("experiment: novelty cannot be measured and is left out: " + why);
      for (EvalModel& m : models) m.novelty = novelty;
    }
    // The conditional SAAE once more with z drawn from the prior, as in the
    // paper, beside its default of z drawn around the label pair's codes.
    models.push_back(eval_model(trained[2], "csaae, z ~ prior"));
    models.back().label_latents.reset();
    models.back().novelty = models[2].novelty;
    EvalOptions eo;
    eo.n_gen = n_gen;
    eo.n_metric = n_metric;
    eo.seeds = seeds;
    eo.seed = seed;
    eo.progress = progress;
    const auto tv = std::chrono::steady_clock::now();
    const EvalReport rep = evaluate_models(data, evaluator, models, eo);
    const double eval_sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - tv).count();
    write_file_atomic((std::filesystem::path(out_dir) / "eval.json").string(), eval_report_json(rep));

    std::string figure, why = "the project was built without the renderer (SAAE_BUILD_STUDIO=OFF)";
#ifdef SAAE_HAVE_RENDER
    figure = render_figure(data, trained[2], out_dir, seed, why);
#endif

    // The report.
    const ModelMetrics &s2s = rep.models[0], &saae_m = rep.models[1], &cs = rep.models[2], &cs_prior = rep.models[3];
    const Gap gap = parzen_gap(saae_m.parzen.test, s2s.parzen.test);
    std::ostringstream r;
    r << "# The SAAE paper's experiment, reproduced\n\n";
    r << "Command: `saae experiment paper --data " << data_dir << " --out " << out_dir
      << " --epochs " << epochs
      << (max_steps ? " --max-steps " + std::to_string(max_steps) : std::string()) << " --seed "
      << seed << " --config " << preset << " --stride " << stride << " --n-gen " << n_gen
      << " --n-metric " << n_metric << " --seeds " << seeds << " --evaluator-epochs "
      << evaluator_epochs << (by == SplitBy::take ? " --split-by take" : "") << "`\n\n";
    r << "Data: `" << ds.source << "` (" << ds.layout << "), " << ds.clips.size() << " clips, " << A
      << " activities, " << E << " emotions; dataset id `" << rep.dataset_id << "`. Windows of "
      << base.T << " frames, stride " << stride << ": train " << data.train.size()
      << ", validation " << data.val.size() << ", test " << data.test.size()
      << (by == SplitBy::take
              ? " (split by take: no test take number was seen in training, takes " +
                    take_list(record.test_takes) + " in test)"
              : std::string(" (split by clip: no test frame was seen in training)"))
      << ".\n\n";
    r << "Configuration `" << preset << "` (B=" << base.B << ", T=" << base.T << ", D=" << base.D
      << ", H=" << base.H << ", Z=" << base.Z << "), " << epochs << " epochs each, seed " << seed << ".\n\n";
    r << "| model | steps | final L_rec | validation L_rec | training time |\n| --- | --- | --- | --- | --- |\n";
    for (std::size_t i = 0; i < trained.size(); ++i)
      r << "| " << rep.models[i].name << " | " << trained[i].steps << " | " << fixed(trained[i].last_L_rec, 4)
        << " | " << fixed(trained[i].val_L_rec, 4) << " | " << fixed(trained[i].seconds, 0) << " s |\n";
    r << "\n## Table 1: Parzen window log-likelihood of the test windows\n\n";
    r << n_gen << " generated windows per model, flattened normalised features (d = " << base.T * base.D
      << "), bandwidth chosen on the validation windows, mean log-likelihood of the " << data.test.size()
      << " test windows ± its standard error.\n\n";
    r << "| model | this run | bandwidth | paper (Emilya, 120 Hz) |\n| --- | --- | --- | --- |\n";
    r << "| Seq2Seq | " << fixed(s2s.parzen.test.mean_ll, 2) << " ± " << fixed(s2s.parzen.test.std_error, 3)
      << " | " << fixed(s2s.parzen.test.sigma, 3) << " | 1704.85 ± 5.117 |\n";
    r << "| SAAE | " << fixed(saae_m.parzen.test.mean_ll, 2) << " ± " << fixed(saae_m.parzen.test.std_error, 3)
      << " | " << fixed(saae_m.parzen.test.sigma, 3) << " | 1722.53 ± 3.344 |\n";
    r << "| conditional SAAE, z near the labels' codes | " << fixed(cs.parzen.test.mean_ll, 2) << " ± "
      << fixed(cs.parzen.test.std_error, 3) << " | " << fixed(cs.parzen.test.sigma, 3) << " | – |\n";
    r << "| conditional SAAE, z ~ prior | " << fixed(cs_prior.parzen.test.mean_ll, 2) << " ± "
      << fixed(cs_prior.parzen.test.std_error, 3) << " | " << fixed(cs_prior.parzen.test.sigma, 3) << " | – |\n\n";
    r << "SAAE − Seq2Seq = " << fixed(gap.diff, 2) << ": " << fixed(gap.diff / std::max(1e-12, gap.unpaired_se), 1)
      << " combined standard errors (" << fixed(gap.diff / std::max(1e-12, gap.paired_se), 1)
      << " paired, on the same windows). The paper's claim (SAAE above Seq2Seq by more than 3 standard errors) "
      << (gap.diff > 3 * gap.unpaired_se ? "**holds**" : "**does not hold**")
      << " in this run against the two models' own standard errors combined, and "
      << (gap.diff > 3 * gap.paired_se ? "**holds**" : "**does not hold**")
      << " against the standard error of the per-window differences (the test for two models scored on the same "
         "windows).\n\n";
    r << "## The field's metrics (evaluator features; " << seeds << " seeds, mean ± 1.96 std/√" << seeds << ")\n\n";
    r << "Evaluator: 2-layer GRU(128) on joint positions, trained on the real training windows only"
      << (reused ? " (reused from " + evaluator_path + ", same dataset id)" : " (" + fixed(evaluator_sec, 0) + " s)")
      << "; accuracy on the real test windows: activity " << fixed(rep.real.activity_acc, 3) << ", emotion "
      << fixed(rep.real.emotion_acc, 3) << " (the ceiling). FID of real training vs real test windows is the "
      << "floor. Multimodality of unconditional models uses the activity the evaluator recognises.\n\n";
    r << eval_report_markdown(rep) << "\n";
    for (const ModelMetrics* m : {&cs, &cs_prior}) {
      if (!m->activity_acc || !m->emotion_acc) continue;
      // A ratio to a ceiling of zero says nothing: the evaluator itself
      // recognises none of the real test clips, so it cannot judge the model.
      // Nor does one at or below chance (1/K): the evaluator then knows
      // nothing of the label, and a generated clip scoring above it would say
      // more about the evaluator's bias than about the model.
      auto ratio = [&](const char* what, double model_acc, double ceiling, double goal, std::size_t K) {
        const double chance = K > 0 ? 1.0 / double(K) : 0.0;
        if (ceiling <= chance)
          return std::string("not measurable for ") + what + " (the evaluator recognises " + fixed(100 * ceiling, 1) +
                 "% of the real test windows' " + what + ", chance is " + fixed(100 * chance, 1) +
                 "%, so it cannot judge generated ones: goal **not met**)";
        const double q = model_acc / ceiling;
        return fixed(100 * q, 1) + "% of the evaluator's real accuracy for " + what + " (goal ≥ " +
               fixed(100 * goal, 0) + "%: " + (q >= goal ? "met" : "**not met**") + ")";
      };
      r << "Conditional generation (" << (m == &cs ? "z drawn near the label pair's training codes" : "z ~ prior")
        << ") recognised at "
        << ratio("activity", m->activity_acc->mean, rep.real.activity_acc, 0.9, ds.activities.size()) << "; "
        << ratio("emotion", m->emotion_acc->mean, rep.real.emotion_acc, 0.8, ds.emotions.size()) << ".\n\n";
    }
    r << "## Figure (after the paper's Fig. 2)\n\n";
    if (!figure.empty())
      r << "Conditional SAAE, one generated clip per row (two activities × two emotions, the most frequent in "
           "training), six frames each:\n\n![generated clips](" << figure << ")\n\n";
    else
      r << "Not rendered: " << why << ".\n\n";
    r << "Evaluation took " << fixed(eval_sec, 0) << " s. Everything above is in `eval.json` beside this file.\n";
    write_file_atomic((std::filesystem::path(out_dir) / "report.md").string(), r.str());
    progress("experiment: wrote " + (std::filesystem::path(out_dir) / "report.md").string());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "saae experiment: error: %s\n", e.what());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "saae experiment: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace saae::app
