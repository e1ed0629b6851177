// saae eval-path MODEL --data DIR|demo: the path check of
// core/path/path_check.h. For every label pair whose real clips travel (or
// the pairs named), clips along a straight line, an S-curve and 90-degree
// corners, made as `saae generate --path` makes them and read back from
// BVH, against the path and the real clips' pace.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "app/cli/model_args.h"
#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/data/dataset.h"
#include "core/path/path_check.h"

namespace saae::app {

int cmd_eval_path(int argc, char** argv) {
  CLI::App cli{
      "The path check: for each label pair whose real clips travel, clips along a straight line, "
      "an S-curve "
      "and a path of 90-degree corners (sized by the body's height), made as saae generate --path "
      "makes them "
      "and read back from BVH. A clip passes when its root stays near the path (median and max "
      "distance at "
      "most 5% and 15% of the body's height), it ends at the path's end (within 10%), its pace is "
      "0.7x to "
      "1.3x the real clips' of its labels, no foot goes under the floor, and its feet skate in the "
      "corners' "
      "turns at most 1.5x the straight clip's."};
  cli.name("saae eval-path");
  std::string model_path, data_dir, out, latent = "label";
  std::vector<std::string> activities, emotions;
  bool no_detail = false;
  PathCheckOptions o;
  cli.add_option("MODEL", model_path, "Model file (csaae)")->required()->check(CLI::ExistingFile);
  cli.add_option(
         "--data", data_dir,
         "Dataset folder, or 'demo': the real clips whose pace the clips' is measured against")
      ->required();
  cli.add_option("--seed", o.seed, "Seed of the clips' latent paths, as saae generate --seed")
      ->capture_default_str();
  cli.add_option("--latent", latent, kLatentHelp)
      ->check(CLI::IsMember({"label", "prior"}))
      ->capture_default_str();
  cli.add_flag("--no-detail", no_detail,
               "Leave out the detail the model file samples into its clips");
  cli.add_option("--activities", activities, "Only these activities (comma-separated names)")
      ->delimiter(',');
  cli.add_option("--emotions", emotions, "Only these emotions (comma-separated names)")
      ->delimiter(',');
  cli.add_option("--bvh-dir", o.bvh_dir,
                 "Write every clip here as ACTIVITY_EMOTION_PATH.bvh (and measure the files)");
  cli.add_option("--out", out, "Also write the markdown report here");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  auto bundle = load_model_or_report("eval-path", model_path);
  if (!bundle) return 1;
  apply_latent_choice(*bundle, latent);
  try {
    o.detail = !no_detail;
    o.activities = activities;
    o.emotions = emotions;
    o.progress = [](const std::string& s) {
      std::fprintf(stderr, "eval-path: %s\n", s.c_str());
      std::fflush(stderr);
    };
    DatasetOptions dopt;
    dopt.keep_motions = true;
    dopt.fps = static_cast<float>(model_fps(*bundle));
    std::fprintf(stderr, "eval-path: loading %s\n", data_dir.c_str());
    const Dataset ds = load_dataset_or_demo(data_dir, dopt);
    const PathCheckReport r = check_paths(*bundle, model_rig(*bundle, model_path), ds, o);
    const std::string md = "# saae eval-path " + model_path + " on " + data_dir + "\n\n" +
                           path_check_markdown(*bundle, r);
    if (!out.empty()) write_file_atomic(out, md);
    std::printf("%s", md.c_str());
    return r.passed == static_cast<int>(r.rows.size()) ? 0 : 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "saae eval-path: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace saae::app
