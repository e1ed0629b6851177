// saae restyle MODEL IN.bvh: re-synthesises a real clip with other labels
// (e.g. the same walk, sad instead of happy): encode its windows with the
// source labels, decode them with the target labels, stitch.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "app/cli/data/character_output.h"
#include "app/cli/model_args.h"
#include "core/base/error.h"
#include "core/data/dataset.h"
#include "core/formats/bvh.h"
#include "core/model/training_data.h"
#include "core/motion/foot_lock.h"
#include "core/synthesis/synthesis.h"

namespace saae::app {

int cmd_restyle(int argc, char** argv) {
  CLI::App cli{
      "Restyle a BVH clip with a trained model: encode it with its own labels "
      "(--from-activity, --from-emotion, or from its dataset folder) and decode it with new ones. "
      "A clip shorter than the model's window, down to half of it, is held to one."};
  cli.name("saae restyle");
  std::string model_path, in, out, activity, emotion, from_activity, from_emotion;
  cli.add_option("MODEL", model_path, "Model file (.safetensors)")->required();
  cli.add_option("IN", in, "BVH clip with the model's skeleton")->required();
  cli.add_option("--emotion", emotion, "Target emotion / style")->required();
  cli.add_option("--activity", activity, "Target activity (default: the clip's own)");
  cli.add_option(
      "--from-emotion", from_emotion,
      "The clip's emotion (default: from its dataset folder: labels.csv, Bandai file name or "
      "ACTIVITY/EMOTION folders)");
  cli.add_option("--from-activity", from_activity,
                 "The clip's activity (default: from its dataset folder)");
  bool no_foot_lock = false;
  cli.add_flag("--no-foot-lock", no_foot_lock, "Keep the model's raw output (no foot locking)");
  cli.add_option("-o,--out", out,
                 "File to write: .bvh, or .glb/.gltf (with --character: its mesh, animated)")
      ->required();
  CharacterArgs character;
  add_character_options(cli, character);
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  const auto bundle = load_model_or_report("restyle", model_path);
  if (!bundle) return 1;
  try {
    const ModelConfig& cfg = bundle->model.config;
    if (cfg.kind != ModelKind::csaae && cfg.prior != PriorKind::mixture)
      throw Error(model_path + ": a " + std::string(model_kind_name(cfg.kind)) +
                  " model with a Gaussian prior does not know labels; restyle needs a csaae model "
                  "or one trained with --prior mixture");
    if (from_activity.empty() || from_emotion.empty()) {
      const std::optional<ClipLabels> found =
          infer_clip_labels(in, bundle->activities, bundle->emotions);
      if (!found)
        throw Error(
            in +
            ": the clip's labels are not known: give --from-activity and --from-emotion (no "
            "labels.csv lists it, its name is not dataset-K_CONTENT_STYLE_TAKE.bvh and its folders "
            "are not ACTIVITY/EMOTION with the model's labels)");
      if (from_activity.empty()) from_activity = found->activity;
      if (from_emotion.empty()) from_emotion = found->emotion;
      std::fprintf(stderr, "saae restyle: %s is %s/%s (labels from %s)\n", in.c_str(),
                   from_activity.c_str(), from_emotion.c_str(), found->source.c_str());
    }
    const int fa = find_label(bundle->activities, from_activity, "activity");
    const int fe = find_label(bundle->emotions, from_emotion, "emotion");
    const int ta = activity.empty() ? fa : find_label(bundle->activities, activity, "activity");
    const int te = find_label(bundle->emotions, emotion, "emotion");
    const BvhReadResult clip = load_bvh(in);
    for (const auto& w : clip.warnings)
      std::fprintf(stderr, "saae restyle: warning: %s\n", w.c_str());
    if (std::abs(clip.motion.frame_time - bundle->frame_time) > 1e-4f * bundle->frame_time)
      std::fprintf(stderr,
                   "saae restyle: note: %s runs at %.3g fps, the model was trained at %.3g fps "
                   "(resample it with saae convert --fps for best results)\n",
                   in.c_str(), clip.motion.fps(), 1.0f / bundle->frame_time);
    const FeatureMatrix x =
        clip_features(*bundle, clip.motion, in, restyle_min_frames(bundle->model.config.T));
    const FeatureMatrix y = restyle_frames(*bundle, x, fa, fe, ta, te);
    // The clip's own bone lengths, start position and heading.
    const FeatureRig base = model_rig(*bundle, model_path);
    FeatureRig rig = make_feature_rig(clip.motion, base.layout.trajectory_joint);
    rig.frame_time = clip.motion.frame_time;
    Motion m = features_to_clip(*bundle, y, rig,
                                trajectory_start(clip.motion, base.layout.trajectory_joint));
    m.frame_time = clip.motion.frame_time;
    if (!no_foot_lock) {
      // On the floor the source stands on.
      FootLockOptions o;
      o.floor = standing_height(clip.motion);
      m = foot_lock(m, o);
    }
    write_clip("restyle", out, m, character);
    std::fprintf(stderr, "saae restyle: wrote %s (%d frames, %s/%s -> %s/%s)\n", out.c_str(),
                 m.frames, bundle->activities[fa].c_str(), bundle->emotions[fe].c_str(),
                 bundle->activities[ta].c_str(), bundle->emotions[te].c_str());
    return 0;
  } catch (const Error& err) {
    std::fprintf(stderr, "saae restyle: error: %s\n", err.what());
    return 1;
  }
}

}  // namespace saae::app
