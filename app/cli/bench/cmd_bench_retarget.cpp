// saae bench retarget [--to TARGET] [--seconds S]: how long retargeting a
// clip takes. The clip is the demo corpus's walk at 30 fps, S seconds long
// (10 by default); the target a character file (a .glb/.gltf or .bvh), or
// without --to the demo rig renamed to Mixamo's names, scaled to 0.8 and
// turned to an A-pose. Timed with and without planting the feet again (the
// foot lock is most of the cost), and the mesh kept on its floor where the
// target has one; the median of --repeat runs counts.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli/bench/bench_stats.h"
#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/character/character.h"
#include "core/data/demo_corpus.h"
#include "core/retarget/retarget.h"

namespace saae::app {

namespace {

// The demo skeleton as another studio would name and pose it.
Character stand_in_target(const Skeleton& demo) {
  Character c;
  c.path = "demo rig, renamed and A-posed";
  c.skeleton = demo;
  c.rest_rotations.assign(demo.joint_count(), Eigen::Quaternionf::Identity());
  for (int j = 0; j < demo.joint_count(); ++j) {
    Joint& jt = c.skeleton.joints[j];
    jt.offset *= 0.8f;
    jt.end_site *= 0.8f;
    const float down = jt.name == "UpperArm_L" ? -0.5f : jt.name == "UpperArm_R" ? 0.5f : 0.0f;
    if (down != 0) c.rest_rotations[j] = Eigen::AngleAxisf(down, Eigen::Vector3f::UnitZ());
    jt.name = "rig:" + jt.name;
  }
  // No mesh is skinned to it, so its bind matrices are never read.
  c.inverse_bind.assign(demo.joint_count(), Eigen::Matrix4f::Identity());
  c.joint_nodes.assign(demo.joint_count(), -1);
  return c;
}

}  // namespace

int cmd_bench_retarget(int argc, char** argv) {
  CLI::App cli{
      "Time retargeting a clip onto a character, with and without planting the feet again."};
  cli.name("saae bench retarget");
  std::string to;
  float seconds = 10;
  int repeat = 20;
  bool json = false;
  cli.add_option("--to", to,
                 "Target character (.glb/.gltf with a skin, or .bvh); default: the demo rig, "
                 "renamed, A-posed");
  cli.add_option("--seconds", seconds, "Clip length")->check(CLI::Range(0.5, 600.0));
  cli.add_option("--repeat", repeat, "Runs; the median counts")->check(CLI::Range(1, 10000));
  cli.add_flag("--json", json, "Print the figures as JSON");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  try {
    DemoCorpusOptions o;
    o.takes = 1;
    o.seconds = seconds;
    Motion clip;
    for (auto& m : demo_motions(o))
      if (m.name == "walk_neutral_1") clip = std::move(m.motion);
    const Character target = to.empty() ? stand_in_target(clip.skeleton) : load_character(to);
    using clock = std::chrono::steady_clock;
    auto time = [&](const RetargetOptions& opt) {
      std::vector<double> ms;
      for (int r = 0; r < repeat; ++r) {
        const auto t0 = clock::now();
        const Motion out = retarget(clip, target, opt);
        ms.push_back(std::chrono::duration<double, std::milli>(clock::now() - t0).count());
        if (out.frames != clip.frames) throw Error("retarget returned the wrong number of frames");
      }
      return median(ms);
    };
    RetargetOptions bare;
    bare.lock_feet = false;
    const double plain = time(bare), locked = time({});
    if (json) {
      nlohmann::json j;
      j["target"] = target.path;
      j["frames"] = clip.frames;
      j["source_joints"] = clip.joint_count();
      j["target_joints"] = target.joint_count();
      j["target_triangles"] = target.triangle_count();
      j["retarget_ms"] = plain;
      j["retarget_with_feet_ms"] = locked;
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("retarget %d frames (%.1f s) of %d joints onto %s (%d joints, %d triangles)\n",
                  clip.frames, clip.duration(), clip.joint_count(), target.path.c_str(),
                  target.joint_count(), target.triangle_count());
      std::printf("  joints only:            %.2f ms (median of %d)\n", plain, repeat);
      std::printf("  with the feet planted:  %.2f ms\n", locked);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "saae bench retarget: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace saae::app
