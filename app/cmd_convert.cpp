// saae convert IN.bvh OUT.bvh: read a BVH file of any dialect and write it
// in the conventional layout (position channels on the root only), optionally
// resampled to another frame rate. The output is written atomically, so a
// failure leaves any existing OUT untouched.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "app/commands.h"
#include "core/bvh.h"
#include "core/error.h"
#include "core/resample.h"

namespace saae::app {

int cmd_convert(int argc, char** argv) {
  CLI::App cli{"Convert a BVH file to the conventional layout, optionally at another frame rate."};
  cli.name("saae convert");
  std::string in, out;
  float fps = 0;
  BvhReadOptions options;
  BvhWriteOptions write_options;
  cli.add_option("IN", in, "BVH file to read")->required();
  cli.add_option("OUT", out, "BVH file to write")->required();
  cli.add_option("--fps", fps, "Resample to this frame rate (slerp rotations, lerp translations)")
      ->check(CLI::PositiveNumber);
  cli.add_flag("--lenient", options.lenient, "Keep the complete frames of a truncated file");
  cli.add_flag("--keep-positions", write_options.keep_varying_positions,
               "Keep position channels on non-root joints whose translation varies (lossless)");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? 0 : 2;
  }
  try {
    BvhReadResult r = load_bvh(in, options);
    for (const auto& w : r.warnings) std::fprintf(stderr, "saae convert: warning: %s\n", w.c_str());
    Motion m = fps > 0 ? resample(r.motion, fps) : std::move(r.motion);
    for (const auto& w : save_bvh(out, m, write_options))
      std::fprintf(stderr, "saae convert: warning: %s: %s\n", out.c_str(), w.c_str());
    std::printf("%s -> %s: %d joints, %d frames at %.3f fps\n", in.c_str(), out.c_str(), m.joint_count(),
                m.frames, m.fps());
  } catch (const Error& e) {
    std::fprintf(stderr, "saae convert: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace saae::app
