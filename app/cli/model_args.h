// app/cli/model_args.h: what the commands that use a model share: loading the
// model file with a clear message, looking labels up, and writing a clip.
// Header-only: each helper is a few lines that the commands call once.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/formats/bvh.h"
#include "core/model/model_file.h"
#include "core/model/training_data.h"
#include "core/synthesis/clip_plan.h"
#include "core/synthesis/path_follow.h"
#include "core/synthesis/synthesis.h"

namespace saae::app {

// How a csaae draws its codes, as `--latent` names it: "label" around the
// asked pair's training codes (the default, where the file has them),
// "prior" from the prior, as the paper does.
inline void apply_latent_choice(ModelBundle& bundle, const std::string& latent) {
  if (latent == "prior") bundle.label_latents.reset();
}
inline constexpr const char* kLatentHelp =
    "csaae codes: 'label' drawn around the asked label pair's training codes (default), 'prior' from N(0, I)";

// --split-by of train, eval and experiment.
inline std::string split_by_help() {
  return "How the clips are split into training, validation and test (80/10/10): 'clip' deals out "
         "the clips one by one, so that every label pair trains on most of its takes (the "
         "default: any corpus can be split so); 'take' holds out whole take numbers (the number a "
         "clip's name ends in, as Bandai's ..._007.bvh), so that the test is takes of numbers "
         "never trained on, what a model meets on a new recording (docs/splits.md)";
}

// Loads a model file, printing "saae CMD: error: ..." on failure.
inline std::optional<ModelBundle> load_model_or_report(const char* cmd, const std::string& path) {
  try {
    return load_model_file(path);
  } catch (const Error& e) {
    std::fprintf(stderr, "saae %s: error: %s\n", cmd, e.what());
    return std::nullopt;
  }
}

// The label index for a conditional model, or 0 with a note for models that
// ignore the labels. An empty value is allowed only when the model ignores
// labels (or, with `fallback`, gives that index). Throws saae::Error.
// Whether a model's clips depend on the labels asked for: a conditional
// model's, and an SAAE's with one prior mode per label pair.
inline bool uses_labels(const ModelConfig& cfg) {
  return cfg.kind == ModelKind::csaae || (cfg.kind == ModelKind::saae && cfg.prior == PriorKind::mixture);
}

inline int label_index(const char* cmd, const ModelBundle& b, const std::string& value,
                       bool activity, bool required) {
  const std::vector<std::string>& names = activity ? b.activities : b.emotions;
  const char* kind = activity ? "activity" : "emotion";
  const ModelConfig& cfg = b.model.config;
  if (!uses_labels(cfg)) {
    if (!value.empty())
      std::fprintf(stderr, "saae %s: note: a %s model ignores the %s label\n", cmd,
                   std::string(model_kind_name(cfg.kind)).c_str(), kind);
    return 0;
  }
  if (value.empty()) {
    if (required)
      throw Error(std::string("this ") + std::string(model_kind_name(cfg.kind)) + " model needs --" +
                  kind + " (one of its " + std::to_string(names.size()) + " " + kind + " labels)");
    return 0;
  }
  return find_label(names, value, kind);
}

// What the commands that generate share: labels, length, loop, sequence and
// the foot lock, as options of their CLI11 parser, turned into a ClipPlan.
struct ClipArgs {
  std::string activity, emotion, sequence;
  std::string path;  // --path: points "x,z x,z ..." or a .json file
  std::uint64_t seed = 1;
  int frames = 0;  // 0: the model's window
  double seconds = 0;
  bool loop = false;
  double transition = 0.5;
  bool no_foot_lock = false;
  bool no_detail = false;
};

// Adds --activity, --emotion, --seed, --frames, --seconds, --loop,
// --sequence, --transition, --no-foot-lock and --no-detail (each help text says
// "`what`: ..." so that commands with other inputs can say which apply).
// Returns the --seed option (generate excludes it with --z).
inline CLI::Option* add_clip_options(CLI::App& cli, ClipArgs& a, const std::string& what = "") {
  const std::string pre = what.empty() ? "" : what + ": ";
  cli.add_option("--activity", a.activity, pre + "activity label (conditional models)");
  cli.add_option("--emotion", a.emotion,
                 pre + "emotion / style label (conditional models), or a blend of two: sad+happy@0.3 is sad with 30% "
                       "of happy");
  CLI::Option* seed = cli.add_option("--seed", a.seed, pre + "seed of the latent path");
  auto* frames = cli.add_option("--frames", a.frames, pre + "frames to generate, any number (default: the model's window)")
                     ->check(CLI::PositiveNumber);
  cli.add_option("--seconds", a.seconds, pre + "length in seconds at the model's frame rate, instead of --frames")
      ->check(CLI::Range(0.01, 36000.0))
      ->excludes(frames);
  cli.add_flag("--loop", a.loop, pre + "make the last frame flow into the first (game loops)");
  cli.add_option("--sequence", a.sequence,
                 pre + "labelled segments joined by smooth transitions, activity:emotion:seconds,... "
                       "(e.g. walk:neutral:3,run:angry:2,bow:sad+happy@0.5:2, the emotion as --emotion takes it); a fourth "
                       "field is the seconds of that segment's transition into the next (walk:neutral:3:1)")
      ->excludes(frames);
  cli.add_option("--transition", a.transition, pre + "--sequence: seconds of each transition (default 0.5)")
      ->check(CLI::Range(0.0, 60.0));
  cli.add_option("--path", a.path,
                 pre +
                     "follow a path on the ground: points \"x,z x,z ...\" in the data's units "
                     "(joined by a smooth "
                     "curve), or a .json file of them; the clip lasts as long as the path takes at "
                     "the labels' pace "
                     "(--seconds or --frames then only cap it) and ends standing; a --sequence's "
                     "segments share it "
                     "in order");
  cli.add_flag("--no-foot-lock", a.no_foot_lock, pre + "keep the model's raw output (no foot locking)");
  cli.add_flag("--no-detail", a.no_detail,
               pre +
                   "leave out the fast detail (tremor, shake) the model file samples into its "
                   "clips: the decoder's mean");
  return seed;
}

// The plan of a generated clip, as `saae generate` makes it: the labels
// looked up by name (unknown ones throw saae::Error listing the known ones),
// the length, loop or sequence, and `code` (Z values) for every window when
// it is not empty.
inline ClipPlan clip_plan(const char* cmd, const ModelBundle& bundle, const ClipArgs& a,
                          const std::vector<float>& code = {}) {
  ClipPlan plan;
  plan.seed = a.seed;
  plan.code = code;
  plan.loop = a.loop;
  plan.transition_s = a.transition;
  plan.foot_lock = !a.no_foot_lock;
  plan.detail = !a.no_detail;
  if (!a.sequence.empty()) {
    if (a.loop) throw Error("--loop and --sequence cannot be combined");
    if (!a.activity.empty() || !a.emotion.empty())
      throw Error("--sequence names its own labels; leave out --activity and --emotion");
    plan.segments = parse_sequence(bundle, a.sequence);
    if (!a.path.empty()) {
      plan.path = path_from_argument(a.path);
      plan.frames = a.seconds > 0 ? segment_frames(bundle, a.seconds) : a.frames;
    }
    return plan;
  }
  plan.activity = label_index(cmd, bundle, a.activity, true, true);
  if (a.emotion.find('+') != std::string::npos && uses_labels(bundle.model.config)) {
    const EmotionBlend e = parse_emotion_blend(bundle, a.emotion);
    plan.emotion = e.emotion;
    plan.emotion_b = e.emotion_b;
    plan.mix = e.mix;
  } else {
    plan.emotion = label_index(cmd, bundle, a.emotion, false, true);
  }
  plan.frames = a.seconds > 0 ? segment_frames(bundle, a.seconds) : a.frames;
  if (!a.path.empty()) {
    if (a.loop) throw Error("--loop and --path cannot be combined: a path has a start and an end");
    plan.path = path_from_argument(a.path);
  }
  return plan;
}

// A generated clip: the plan made with the model's rig. Shared by generate
// and render so both give the same clip for the same arguments.
inline Motion generate_clip(const char* cmd, const ModelBundle& bundle,
                            const std::string& model_path, const ClipArgs& a,
                            const std::vector<float>& code = {},
                            PathClipInfo* path_info = nullptr) {
  return make_clip(bundle, model_rig(bundle, model_path), clip_plan(cmd, bundle, a, code),
                   path_info);
}

// What the commands that fit something more of a model to its training
// windows share (label-latents, detail): the model, the dataset it was
// trained on, the split's seed and stride as in training, and where to
// write (the model itself, atomically, unless -o).
struct RefitArgs {
  std::string model_path, data_dir, out;
  std::uint64_t seed = 1;
  int stride = 0;  // 0: T/4, training's
};
inline void add_refit_options(CLI::App& cli, RefitArgs& a, const std::string& model_help) {
  cli.add_option("MODEL", a.model_path, model_help)->required()->check(CLI::ExistingFile);
  cli.add_option("--data", a.data_dir, "The dataset it was trained on (folder, or 'demo')")
      ->required();
  cli.add_option("--seed", a.seed, "Seed of the split, as in training (--split-seed, default 1)");
  cli.add_option("--stride", a.stride, "Window stride in frames, as in training (0: T/4)");
  cli.add_option("-o,--out", a.out, "Write here instead of replacing MODEL");
}
// The dataset of a refit, checked against the model's labels and features
// (throws saae::Error naming both), and the stride resolved.
inline Dataset refit_dataset(const ModelBundle& b, RefitArgs& a) {
  Dataset ds = load_dataset_or_demo(a.data_dir);
  if (b.activities != ds.activities || b.emotions != ds.emotions || b.model.config.D != ds.dim())
    throw Error(a.model_path + ": its labels or features differ from " + a.data_dir + "'s");
  if (a.stride <= 0) a.stride = std::max(1, b.model.config.T / 4);
  return ds;
}

inline std::string csv_path_for(const std::string& model_path) {
  const std::string ext = ".safetensors";
  if (model_path.size() > ext.size() &&
      model_path.compare(model_path.size() - ext.size(), ext.size(), ext) == 0)
    return model_path.substr(0, model_path.size() - ext.size()) + ".csv";
  return model_path + ".csv";
}

}  // namespace saae::app
