// saae bench character CHARACTER.glb: the frame time of the studio's live
// viewport with a skinned character playing. A clip (the demo walk, or
// --motion IN.bvh) is retargeted onto the character once, then drawn frame
// after frame as the viewport draws it (fast quality, into an offscreen
// target of the viewport's size, waited for with glFinish but not read
// back), and the same frames again as the capsules of its skeleton alone.
// Reported: p50 / p95 / max ms per frame of each, what the mesh adds, the
// CPU's share of a frame (the joints' skinning matrices), and, for scale,
// what skinning the mesh on the CPU instead would cost a frame.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/character/character.h"
#include "core/data/demo_corpus.h"
#include "core/formats/bvh.h"
#include "core/retarget/retarget.h"
#include "render/gl/gl_context.h"
#include "render/motion_scene.h"
#include "render/renderer.h"

namespace saae::app {

namespace {

// The q-quantile of `v` (nearest rank), 0 when empty.
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

struct Timings {
  std::vector<double> frame_ms, scene_ms;
};

}  // namespace

int cmd_bench_character(int argc, char** argv) {
  CLI::App cli{
      "Time the studio's live viewport (fast quality, offscreen, no readback) with a skinned "
      "character "
      "playing a retargeted clip, against the same frames drawn as capsules: p50/p95 ms per frame, "
      "the "
      "skinning matrices' CPU cost, and what CPU skinning would cost instead."};
  cli.name("saae bench character");
  std::string character_path, motion_path, size_arg = "640x560",
                                           backend(default_headless_backend());
  std::string quality = "fast";
  int frames = 300;
  bool json = false;
  cli.add_option("CHARACTER", character_path, "A .glb or .gltf with a skinned mesh")->required();
  cli.add_option("--motion", motion_path,
                 "A BVH clip to play (default: the demo corpus's walk_neutral_1)");
  cli.add_option(
      "--size", size_arg,
      "WIDTHxHEIGHT of the viewport (default 640x560, about the studio's at its 1280x800 window)");
  cli.add_option("--frames", frames, "Frames to time, each way (default 300)")
      ->check(CLI::Range(10, 100000));
  cli.add_option("--quality", quality, "fast (the studio's live viewport; default) or high")
      ->check(CLI::IsMember({"high", "fast"}));
  cli.add_option("--backend", backend, "GL context backend: osmesa (headless) or glfw")
      ->check(CLI::IsMember({"osmesa", "glfw"}));
  cli.add_flag("--json", json, "Print the figures as JSON");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  using clock = std::chrono::steady_clock;
  auto ms = [](clock::time_point a, clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  try {
    int w = 0, h = 0;
    char x = 0, rest = 0;
    if (std::sscanf(size_arg.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < 16 ||
        h < 16 || w > 8192 || h > 8192)
      throw Error("--size '" + size_arg + "': expected WIDTHxHEIGHT, each 16..8192");
    const Character character = load_character(character_path);
    if (!character.has_mesh()) throw Error(character_path + ": the character has no mesh to draw");
    Motion source;
    if (motion_path.empty()) {
      for (LabelledMotion& m : demo_motions())
        if (m.name == "walk_neutral_1") source = std::move(m.motion);
    } else {
      source = load_bvh(motion_path).motion;
    }
    if (source.frames == 0) throw Error("the clip to play has no frames");
    const auto r0 = clock::now();
    const Motion motion = retarget(source, character);
    const double retarget_ms = ms(r0, clock::now());

    auto context = make_context(backend, 16, 16, false);
    Renderer renderer(*context, renderer_options(parse_render_quality(quality)));
    const int mesh = renderer.add_character(character);
    Actor skinned{&motion, actor_color(0), 0.0f};
    skinned.character = &character;
    skinned.character_mesh = mesh;
    const Actor capsules{&motion, actor_color(0), 0.0f};
    const GlApi& gl = context->gl();

    auto run = [&](const Actor& actor) {
      const std::vector<Actor> actors{actor};
      const Stage stage = make_stage(actors);
      Camera cam;
      frame_camera(cam, actors, stage, 0, float(w) / float(h));
      // One untimed frame compiles llvmpipe's shader variants.
      renderer.render_offscreen(make_scene(actors, stage, 0, false), cam, w, h);
      gl.Finish();
      Timings t;
      for (int i = 0; i < frames; ++i) {
        const int f = i % stage.frames;
        const auto t0 = clock::now();
        const Scene scene = make_scene(actors, stage, f, false);
        const auto t1 = clock::now();
        renderer.render_offscreen(scene, cam, w, h);
        gl.Finish();
        const auto t2 = clock::now();
        t.scene_ms.push_back(ms(t0, t1));
        t.frame_ms.push_back(ms(t0, t2));
      }
      return t;
    };
    const Timings mesh_t = run(skinned), capsule_t = run(capsules);

    // The CPU's part: the skinning matrices alone, and for comparison the
    // whole mesh skinned on the CPU (what a renderer without GPU skinning
    // would do every frame before uploading the vertices again).
    std::vector<double> matrices_ms, cpu_skin_ms;
    std::vector<Eigen::Matrix4f> skinning;
    double sink = 0;
    for (int i = 0; i < std::min(frames, 100); ++i) {
      const int f = i % motion.frames;
      const auto t0 = clock::now();
      skinning_matrices(character, motion, f, skinning);
      const auto t1 = clock::now();
      for (const SkinnedMesh& m : character.meshes) sink += skin_positions(m, skinning).back().y();
      const auto t2 = clock::now();
      matrices_ms.push_back(ms(t0, t1));
      cpu_skin_ms.push_back(ms(t1, t2));
    }
    const double p95_mesh = quantile(mesh_t.frame_ms, 0.95),
                 p95_caps = quantile(capsule_t.frame_ms, 0.95);
    const std::string driver = gl_driver_description(gl);
    if (json) {
      nlohmann::json j;
      j["benchmark"] = "character";
      j["character"] = character.name;
      j["joints"] = character.joint_count();
      j["triangles"] = character.triangle_count();
      j["width"] = w;
      j["height"] = h;
      j["frames"] = frames;
      j["quality"] = quality;
      j["retarget_ms"] = retarget_ms;
      j["clip_frames"] = motion.frames;
      j["frame_ms_p50"] = quantile(mesh_t.frame_ms, 0.5);
      j["frame_ms_p95"] = p95_mesh;
      j["frame_ms_max"] = quantile(mesh_t.frame_ms, 1.0);
      j["capsules_frame_ms_p50"] = quantile(capsule_t.frame_ms, 0.5);
      j["capsules_frame_ms_p95"] = p95_caps;
      j["mesh_adds_ms_p95"] = p95_mesh - p95_caps;
      j["scene_ms_p50"] = quantile(mesh_t.scene_ms, 0.5);
      j["skinning_matrices_ms_p50"] = quantile(matrices_ms, 0.5);
      j["cpu_skinning_ms_p50"] = quantile(cpu_skin_ms, 0.5);
      j["meets_60fps_p95"] = p95_mesh < 16.7;
      j["backend"] = backend;
      j["driver"] = driver;
      j["checksum"] = sink;
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("character %s: %d joints, %d triangles; %dx%d %s quality, %d frames, %s\n",
                  character.name.c_str(), character.joint_count(), character.triangle_count(), w, h,
                  quality.c_str(), frames, driver.c_str());
      std::printf("  retargeting the %d-frame clip once: %.2f ms\n", motion.frames, retarget_ms);
      std::printf(
          "  skinned mesh: p50 %.2f ms, p95 %.2f ms, max %.2f ms per frame (goal: p95 under 16.7 "
          "ms: %s)\n",
          quantile(mesh_t.frame_ms, 0.5), p95_mesh, quantile(mesh_t.frame_ms, 1.0),
          p95_mesh < 16.7 ? "met" : "missed");
      std::printf("  capsules only: p50 %.2f ms, p95 %.2f ms; the mesh adds %.2f ms at p95\n",
                  quantile(capsule_t.frame_ms, 0.5), p95_caps, p95_mesh - p95_caps);
      std::printf(
          "  CPU per frame: scene %.3f ms, of which skinning matrices %.3f ms; skinning the mesh "
          "on the CPU "
          "instead would add %.2f ms\n",
          quantile(mesh_t.scene_ms, 0.5), quantile(matrices_ms, 0.5), quantile(cpu_skin_ms, 0.5));
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "saae bench character: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace saae::app
