// saae eval-clips MODEL... --data DIR|demo: the long-clip check of
// core/eval/clip_check.h. For every label pair the dataset has clips of, a
// clip of --seconds and a loop of --loop-frames, made as `saae generate`
// makes them, against the real clips of the same labels.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "app/cli/model_args.h"
#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/data/dataset.h"
#include "core/eval/clip_check.h"

namespace saae::app {

int cmd_eval_clips(int argc, char** argv) {
  CLI::App cli{
      "The long-clip check: for every label pair of a dataset, a long clip and a loop as saae "
      "generate makes them, against the dataset's real clips of the same labels. A pair passes "
      "when its clip keeps moving (median angular speed at least --min-motion of the real "
      "clips') with joins no sharper than the real motion (acceleration p99/median at most "
      "--max-accel of theirs), and its loop closes (last frame to first at most --max-loop-gap "
      "typical frame-to-frame steps)."};
  cli.name("saae eval-clips");
  std::vector<std::string> paths, activities, emotions;
  std::string data_dir, out, latent = "label";
  bool json = false, no_foot_lock = false, no_detail = false;
  ClipCheckOptions o;
  cli.add_option("MODEL", paths, "Model files (csaae, or saae with --prior mixture)")
      ->required()
      ->check(CLI::ExistingFile);
  cli.add_option("--data", data_dir,
                 "Dataset folder, or 'demo': the real clips the model's are measured against")
      ->required();
  cli.add_option("--seconds", o.seconds, "Length of each pair's long clip")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  cli.add_option("--loop-frames", o.loop_frames,
                 "Length of each pair's loop in frames (0: no loop check)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cli.add_option("--seed", o.seed, "Seed of the clips' latent paths, as saae generate --seed")
      ->capture_default_str();
  cli.add_option("--latent", latent, kLatentHelp)
      ->check(CLI::IsMember({"label", "prior"}))
      ->capture_default_str();
  cli.add_flag("--no-foot-lock", no_foot_lock, "Measure the model's raw output (no foot locking)");
  cli.add_flag("--no-detail", no_detail,
               "Leave out the detail the model file samples into its clips (saae detail)");
  cli.add_option("--activities", activities, "Only these activities (comma-separated names)")
      ->delimiter(',');
  cli.add_option("--emotions", emotions, "Only these emotions (comma-separated names)")
      ->delimiter(',');
  cli.add_option("--min-motion", o.min_motion_ratio,
                 "Least median angular speed over the real clips'")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cli.add_option("--max-accel", o.max_accel_ratio,
                 "Largest acceleration p99/median over the real clips'")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cli.add_option("--max-loop-gap", o.max_loop_gap,
                 "Largest loop gap, in typical frame-to-frame steps")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cli.add_flag("--json", json, "Print the figures as JSON (a 'models' list) on stdout");
  cli.add_option("--out", out, "Also write the markdown report here");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    o.foot_lock = !no_foot_lock;
    o.detail = !no_detail;
    o.activities = activities;
    o.emotions = emotions;
    o.progress = [](const std::string& s) {
      std::fprintf(stderr, "eval-clips: %s\n", s.c_str());
      std::fflush(stderr);
    };
    std::vector<ModelBundle> bundles;
    for (const std::string& p : paths) {
      std::optional<ModelBundle> b = load_model_or_report("eval-clips", p);
      if (!b) return 1;
      apply_latent_choice(*b, latent);
      bundles.push_back(std::move(*b));
    }
    DatasetOptions dopt;
    dopt.keep_motions = true;
    dopt.fps = static_cast<float>(model_fps(bundles.front()));
    std::fprintf(stderr, "eval-clips: loading %s\n", data_dir.c_str());
    const Dataset ds = load_dataset_or_demo(data_dir, dopt);
    std::string md = "# saae eval-clips on " + data_dir + "\n";
    nlohmann::json js = {{"models", nlohmann::json::array()}};
    for (std::size_t i = 0; i < bundles.size(); ++i) {
      std::fprintf(stderr, "eval-clips: %s\n", paths[i].c_str());
      if (std::abs(model_fps(bundles[i]) - dopt.fps) > 1e-3 * dopt.fps)
        throw Error(paths[i] + ": a model of " + std::to_string(model_fps(bundles[i])) + " fps, " +
                    paths[0] + " has " + std::to_string(dopt.fps) +
                    ": check models of one rate together");
      ClipCheckReport r;
      try {
        r = check_clips(bundles[i], model_rig(bundles[i], paths[i]), ds, o);
      } catch (const Error& e) {
        throw Error(paths[i] + ": " + e.what());
      }
      md += "\n## " + paths[i] + "\n\n" + clip_check_markdown(bundles[i], r);
      nlohmann::json one = clip_check_json(bundles[i], r);
      one["model"] = paths[i];
      js["models"].push_back(std::move(one));
    }
    if (!out.empty()) write_file_atomic(out, md);
    std::printf("%s", json ? (js.dump(2) + "\n").c_str() : md.c_str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "saae eval-clips: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace saae::app
