// saae info FILE.bvh|FILE.glb|FILE.gltf: what a BVH or glTF file holds (joint
// tree, frames, rate, channels; for glTF also its units, meshes and
// animations), as text for a person or as JSON for scripts.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/eval/metrics.h"
#include "core/formats/bvh.h"
#include "core/base/error.h"
#include "core/formats/gltf.h"

namespace saae::app {

int cmd_info(int argc, char** argv) {
  CLI::App cli{"Describe a BVH or glTF (.glb, .gltf) file: joint tree, frames, frame rate, channels."};
  cli.name("saae info");
  std::string path;
  bool json = false;
  BvhReadOptions options;
  cli.add_option("FILE", path, "BVH or glTF file (by extension: .glb and .gltf are glTF)")->required();
  cli.add_flag("--json", json, "Print JSON (joints, frames, frame_time, channels, root, rotation_orders, motion)");
  cli.add_flag("--lenient", options.lenient, "Keep the complete frames of a truncated file");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  BvhReadResult r;
  std::optional<GltfInfo> gltf;
  try {
    if (is_gltf_path(path)) {
      gltf = inspect_gltf(path);
      r.motion = std::move(gltf->motion);
    } else {
      r = load_bvh(path, options);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "saae info: error: %s\n", e.what());
    return 1;
  }
  const Motion& m = r.motion;
  const Skeleton& sk = m.skeleton;
  for (const auto& w : r.warnings) std::fprintf(stderr, "saae info: warning: %s\n", w.c_str());
  const MotionStats ms = motion_stats(m);
  const Plausibility pl = plausibility(m);
  if (json) {
    nlohmann::json j;
    j["file"] = path;
    j["joints"] = sk.joint_count();
    j["frames"] = m.frames;
    j["frame_time"] = m.frame_time;
    j["fps"] = m.fps();
    j["duration"] = m.duration();
    j["channels"] = sk.channel_count();
    j["root"] = sk.joints[0].name;
    nlohmann::json orders = nlohmann::json::array();
    for (int i = 0; i < sk.joint_count(); ++i) orders.push_back(sk.rotation_order_name(i));
    j["rotation_orders"] = orders;
    j["warnings"] = r.warnings;
    j["motion"] = {{"median_angular_speed", ms.median_angular_speed},
                   {"accel_p99_over_median", ms.accel_p99_over_median},
                   {"loop_gap_over_step", ms.loop_gap_over_step},
                   {"foot_skating", pl.foot_skating},
                   {"contact_fraction", pl.contact_fraction},
                   {"jerk", pl.jerk},
                   {"hover_fraction", pl.hover_fraction}};
    if (gltf) {
      j["format"] = "glTF";
      j["generator"] = gltf->generator;
      j["source_units"] = gltf->source_units;
      j["source_scale"] = gltf->source_scale;
      j["animations"] = gltf->animations;
      j["animation_channels"] = gltf->channels;
      j["interpolation"] = gltf->interpolation;
      j["meshes"] = gltf->meshes;
      j["vertices"] = gltf->vertices;
    }
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s\n", path.c_str());
  std::vector<int> depth(sk.joint_count(), 0);
  for (int i = 0; i < sk.joint_count(); ++i) {
    const Joint& jt = sk.joints[i];
    if (jt.parent >= 0) depth[i] = depth[jt.parent] + 1;
    std::string ch;
    for (Channel c : jt.channels) ch += std::string(" ") + channel_name(c);
    std::printf("  %*s%s  (%zu channels:%s)%s\n", depth[i] * 2, "", jt.name.c_str(), jt.channels.size(),
                ch.c_str(), jt.has_end_site ? " + End Site" : "");
  }
  std::printf("joints: %d, channels: %d\n", sk.joint_count(), sk.channel_count());
  std::printf("frames: %d, frame time: %g s (%.3f fps), duration: %.3f s\n", m.frames, m.frame_time,
              m.fps(), m.duration());
  if (gltf) {
    std::printf("glTF: %s; %d animation(s), first has %d channels (%s); %d mesh(es), %d vertices\n",
                gltf->generator.empty() ? "unknown generator" : gltf->generator.c_str(), gltf->animations,
                gltf->channels, gltf->interpolation.c_str(), gltf->meshes, gltf->vertices);
    if (!gltf->source_units.empty())
      std::printf("source units: %s (scale %g to metres); joint positions are in metres\n",
                  gltf->source_units.c_str(), gltf->source_scale);
  }
  std::printf("motion: median angular speed %.3f rad/s, acceleration p99/median %.2f, loop gap %.2f frame steps\n",
              ms.median_angular_speed, ms.accel_p99_over_median, ms.loop_gap_over_step);
  std::printf("feet: skating %.3g units/s over %.0f%% contact frames, jerk %.4g units/s^3, off the ground %.0f%% of frames\n",
              pl.foot_skating, 100 * pl.contact_fraction, pl.jerk, 100 * pl.hover_fraction);
  std::printf("warnings: %zu\n", r.warnings.size());
  for (const auto& w : r.warnings) std::printf("  %s\n", w.c_str());
  return 0;
}

}  // namespace saae::app
