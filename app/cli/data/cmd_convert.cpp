// saae convert IN OUT: read a BVH file of any dialect, or a glTF file (.glb,
// .gltf), and write BVH in the conventional layout (position channels on the
// root only) or glTF (binary .glb or JSON .gltf, in metres), by OUT's
// extension, optionally resampled to another frame rate. The output is
// written atomically, so a failure leaves any existing OUT untouched.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/formats/bvh.h"
#include "core/base/error.h"
#include "core/formats/gltf.h"
#include "core/motion/resample.h"

namespace saae::app {

int cmd_convert(int argc, char** argv) {
  CLI::App cli{"Convert between BVH and glTF (.glb, .gltf; by extension), optionally at another frame rate."};
  cli.name("saae convert");
  std::string in, out;
  float fps = 0;
  BvhReadOptions options;
  BvhWriteOptions write_options;
  GltfExportOptions gltf_options;
  bool no_mesh = false;
  cli.add_option("IN", in, "BVH or glTF file to read")->required();
  cli.add_option("OUT", out, "BVH or glTF file to write (.bvh, .glb binary, .gltf JSON)")->required();
  cli.add_option("--fps", fps, "Resample to this frame rate (slerp rotations, lerp translations)")
      ->check(CLI::PositiveNumber);
  cli.add_flag("--lenient", options.lenient, "Keep the complete frames of a truncated file");
  cli.add_flag("--keep-positions", write_options.keep_varying_positions,
               "Keep position channels on non-root joints whose translation varies (lossless)");
  cli.add_option("--scale", gltf_options.scale,
                 "glTF output: metres per source unit (default: centimetres if the skeleton is taller than 3 "
                 "units, else metres)")
      ->check(CLI::PositiveNumber);
  cli.add_flag("--no-mesh", no_mesh, "glTF output: the skeleton and animation only, no body mesh");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    Motion m;
    if (is_gltf_path(in)) {
      // glTF is sampled straight at the asked rate, not resampled twice.
      m = load_gltf(in, {.fps = fps});
    } else {
      BvhReadResult r = load_bvh(in, options);
      for (const auto& w : r.warnings) std::fprintf(stderr, "saae convert: warning: %s\n", w.c_str());
      m = fps > 0 ? resample(r.motion, fps) : std::move(r.motion);
    }
    if (is_gltf_path(out)) {
      gltf_options.mesh = !no_mesh;
      save_gltf(out, m, gltf_options);
    } else {
      for (const auto& w : save_bvh(out, m, write_options))
        std::fprintf(stderr, "saae convert: warning: %s: %s\n", out.c_str(), w.c_str());
    }
    std::printf("%s -> %s: %d joints, %d frames at %.3f fps\n", in.c_str(), out.c_str(), m.joint_count(),
                m.frames, m.fps());
  } catch (const Error& e) {
    std::fprintf(stderr, "saae convert: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace saae::app
