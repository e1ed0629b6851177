// saae generate MODEL: synthesises a BVH clip of any length for a label pair,
// from a seed or from a given latent code.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <sstream>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "app/cli/data/character_output.h"
#include "app/cli/model_args.h"
#include "core/base/error.h"
#include "core/formats/bvh.h"

namespace saae::app {

namespace {

std::vector<float> parse_code(const std::string& text, int Z) {
  std::vector<float> z;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    float v = 0;
    try {
      v = std::stof(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v))
      throw Error("--z: '" + item + "' is not a number");
    z.push_back(v);
  }
  if (static_cast<int>(z.size()) != Z)
    throw Error("--z has " + std::to_string(z.size()) +
                " values; the model's codes have Z = " + std::to_string(Z));
  return z;
}

}  // namespace

int cmd_generate(int argc, char** argv) {
  CLI::App cli{
      "Generate a BVH clip from a trained model: any length (stitched from overlapping "
      "windows with cross-fades), a loop, a sequence of labelled segments, or a clip along a path "
      "on the "
      "ground (--path); feet planted "
      "by foot locking unless --no-foot-lock."};
  cli.name("saae generate");
  std::string model_path, z_text, out, latent = "label";
  ClipArgs clip;
  cli.add_option("MODEL", model_path, "Model file (.safetensors)")->required();
  auto* seed_opt = add_clip_options(cli, clip);
  cli.add_option("--z", z_text, "A latent code v1,v2,...,vZ used for every window")
      ->excludes(seed_opt);
  cli.add_option("--latent", latent, kLatentHelp)->check(CLI::IsMember({"label", "prior"}));
  cli.add_option("-o,--out", out,
                 "File to write: .bvh, or .glb/.gltf (with --character: its mesh, animated)")
      ->required();
  CharacterArgs character;
  add_character_options(cli, character);
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  auto bundle = load_model_or_report("generate", model_path);
  if (!bundle) return 1;
  apply_latent_choice(*bundle, latent);
  try {
    const std::vector<float> code =
        z_text.empty() ? std::vector<float>{} : parse_code(z_text, bundle->model.config.Z);
    PathClipInfo path;
    const Motion m = generate_clip("generate", *bundle, model_path, clip, code, &path);
    write_clip("generate", out, m, character);
    if (!clip.path.empty()) {
      std::fprintf(stderr,
                   "saae generate: path of %.4g units followed at %.4g units/s in %.3g s, braking "
                   "from %.3g s, "
                   "standing from %.3g s\n",
                   path.path_length, path.pace, m.duration(), path.brake_start / m.fps(),
                   path.stand_start / m.fps());
      if (path.capped)
        std::fprintf(stderr,
                     "saae generate: note: the cap stopped the clip at %.0f%% of the path\n",
                     100 * path.reached);
    }
    std::fprintf(stderr, "saae generate: wrote %s (%d frames at %.3g fps)\n", out.c_str(), m.frames,
                 m.fps());
    return 0;
  } catch (const Error& err) {
    std::fprintf(stderr, "saae generate: error: %s\n", err.what());
    return 1;
  }
}

}  // namespace saae::app
