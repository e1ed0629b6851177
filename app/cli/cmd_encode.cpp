// saae encode MODEL IN.bvh: the latent codes of a clip, one per window of the
// model's length (windows overlap as in generate and restyle).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "app/cli/model_args.h"
#include "core/formats/bvh.h"
#include "core/base/error.h"
#include "core/synthesis/synthesis.h"

namespace saae::app {

int cmd_encode(int argc, char** argv) {
  CLI::App cli{"Print the latent codes of a BVH clip, one per window of the model's length."};
  cli.name("saae encode");
  std::string model_path, in, activity, emotion;
  bool json = false;
  cli.add_option("MODEL", model_path, "Model file (.safetensors)")->required();
  cli.add_option("IN", in, "BVH clip with the model's skeleton")->required();
  cli.add_option("--activity", activity, "The clip's activity (csaae models)");
  cli.add_option("--emotion", emotion, "The clip's emotion (csaae models)");
  cli.add_flag("--json", json, "Print JSON: window length, starts and codes");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  const auto bundle = load_model_or_report("encode", model_path);
  if (!bundle) return 1;
  try {
    const ModelConfig& cfg = bundle->model.config;
    // Only the conditional encoder reads labels; the mixture prior's labels
    // play no part in encoding.
    int a = 0, e = 0;
    if (cfg.kind == ModelKind::csaae) {
      a = label_index("encode", *bundle, activity, true, true);
      e = label_index("encode", *bundle, emotion, false, true);
    } else if (!activity.empty() || !emotion.empty()) {
      std::fprintf(stderr, "saae encode: note: a %s encoder ignores labels\n",
                   std::string(model_kind_name(cfg.kind)).c_str());
    }
    const BvhReadResult clip = load_bvh(in);
    for (const auto& w : clip.warnings) std::fprintf(stderr, "saae encode: warning: %s\n", w.c_str());
    const FeatureMatrix x = clip_features(*bundle, clip.motion, in, bundle->model.config.T);
    const ClipCodes codes = encode_frames(*bundle, x, a, e);
    const int n = static_cast<int>(codes.starts.size());
    if (json) {
      nlohmann::json j;
      j["model"] = model_path;
      j["clip"] = in;
      j["frames"] = clip.motion.frames;
      j["window"] = cfg.T;
      j["Z"] = cfg.Z;
      nlohmann::json windows = nlohmann::json::array();
      for (int k = 0; k < n; ++k) {
        std::vector<float> z(codes.z.begin() + k * cfg.Z, codes.z.begin() + (k + 1) * cfg.Z);
        windows.push_back({{"start", codes.starts[k]}, {"z", z}});
      }
      j["windows"] = windows;
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      // One line per window: its first frame, then the Z values.
      for (int k = 0; k < n; ++k) {
        std::printf("%d", codes.starts[k]);
        for (int i = 0; i < cfg.Z; ++i) std::printf(" %.7g", codes.z[k * cfg.Z + i]);
        std::printf("\n");
      }
    }
    return 0;
  } catch (const Error& err) {
    std::fprintf(stderr, "saae encode: error: %s\n", err.what());
    return 1;
  }
}

}  // namespace saae::app
