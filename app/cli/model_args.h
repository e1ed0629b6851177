// app/cli/model_args.h: what the commands that use a model share: loading the
// model file with a clear message, looking labels up, and writing a clip.
// Header-only: each helper is a few lines that the commands call once.
#pragma once

#include <cstdint>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/formats/bvh.h"
#include "core/base/error.h"
#include "core/model/model_file.h"
#include "core/synthesis/synthesis.h"
#include "core/model/training_data.h"

namespace saae::app {

// How a csaae draws its codes, as `--latent` names it: "label" around the
// asked pair's training codes (the default, where the file has them),
// "prior" from the prior, as the paper does.
inline void apply_latent_choice(ModelBundle& bundle, const std::string& latent) {
  if (latent == "prior") bundle.label_latents.reset();
}
inline constexpr const char* kLatentHelp =
    "csaae codes: 'label' drawn around the asked label pair's training codes (default), 'prior' from N(0, I)";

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
inline int label_index(const char* cmd, const ModelBundle& b, const std::string& value,
                       bool activity, bool required) {
  const std::vector<std::string>& names = activity ? b.activities : b.emotions;
  const char* kind = activity ? "activity" : "emotion";
  const ModelConfig& cfg = b.model.config;
  const bool uses_labels =
      cfg.kind == ModelKind::csaae || (cfg.kind == ModelKind::saae && cfg.prior == PriorKind::mixture);
  if (!uses_labels) {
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

// A generated clip, as `saae generate` makes it: the labels looked up by
// name (unknown ones throw saae::Error listing the known ones), `frames`
// frames (0: the model's window) decoded from the seed's latent path, or
// from `code` (Z values) for every window when it is not empty, and rebuilt
// with the model's rig. Shared by generate and render so both give the same
// clip for the same arguments.
inline Motion generate_clip(const char* cmd, const ModelBundle& bundle, const std::string& model_path,
                            const std::string& activity, const std::string& emotion,
                            std::uint64_t seed, int frames, const std::vector<float>& code = {}) {
  const ModelConfig& cfg = bundle.model.config;
  const int a = label_index(cmd, bundle, activity, true, true);
  const int e = label_index(cmd, bundle, emotion, false, true);
  if (frames <= 0) frames = cfg.T;
  std::vector<float> codes = code;
  if (codes.empty()) {
    std::mt19937_64 rng(seed);
    codes = latent_path(bundle, rng, a, e, window_count(bundle, frames));
  }
  const FeatureMatrix x = decode_frames(bundle, codes, a, e, frames);
  return features_to_clip(bundle, x, model_rig(bundle, model_path));
}

inline std::string csv_path_for(const std::string& model_path) {
  const std::string ext = ".safetensors";
  if (model_path.size() > ext.size() &&
      model_path.compare(model_path.size() - ext.size(), ext.size(), ext) == 0)
    return model_path.substr(0, model_path.size() - ext.size()) + ".csv";
  return model_path + ".csv";
}

}  // namespace saae::app
