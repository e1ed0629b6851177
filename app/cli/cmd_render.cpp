// saae render IN.bvh [IN2.bvh ...] -o OUT.png (or --data demo --clip NAME):
// one frame, a contact sheet of the whole clip, or a preview video of it
// (--video OUT.mp4|OUT.gif), rendered headless (OSMesa by default, so it
// works with no display). Several inputs stand side by side, each in its own
// colour; a model file is drawn as the clip `saae generate` makes with the
// same arguments. Sheets and videos carry a caption naming each input (the
// clip, or the labels it was generated for), so a picture says what it shows.
// With --character C every input is retargeted onto C's skeleton and drawn
// as C's skinned mesh (--skeleton draws the skeleton over it).
// Also `saae bench render`: milliseconds per frame of the renderer.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "app/cli/model_args.h"
#include "core/formats/bvh.h"
#include "core/data/dataset.h"
#include "core/data/demo_corpus.h"
#include "core/base/error.h"
#include "core/character/character.h"
#include "core/retarget/retarget.h"
#include "render/contact_sheet.h"
#include "render/gl/gl_context.h"
#include "render/motion_scene.h"
#include "render/renderer.h"
#include "render/video.h"

namespace saae::app {

namespace {

struct Size {
  int w = 0, h = 0;
};

// "512x384" -> {512, 384}; throws saae::Error on anything else.
Size parse_size(const std::string& s) {
  Size out;
  char x = 0;
  char rest = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &out.w, &x, &out.h, &rest) != 3 || (x != 'x' && x != 'X') ||
      out.w < 16 || out.h < 16 || out.w > 8192 || out.h > 8192)
    throw Error("--size '" + s + "': expected WIDTHxHEIGHT, each 16..8192 (e.g. 512x512)");
  return out;
}

struct CameraArg {
  float yaw = 30.0f, pitch = 12.0f, distance = 0.0f;  // distance 0: framed automatically
};

// "yaw,pitch" or "yaw,pitch,distance" (degrees, degrees, the clip's units).
CameraArg parse_camera(const std::string& s) {
  CameraArg c;
  char rest = 0;
  const int n = std::sscanf(s.c_str(), "%f,%f,%f%c", &c.yaw, &c.pitch, &c.distance, &rest);
  if ((n != 2 && n != 3) || c.pitch < -89.0f || c.pitch > 89.0f || c.distance < 0.0f)
    throw Error("--camera '" + s +
                "': expected YAW,PITCH[,DISTANCE] in degrees (pitch -89..89) and the clip's units");
  return c;
}

// What a model input generates (the options of `saae generate`).
struct GenerateArgs {
  ClipArgs clip;
  std::string latent = "label";
};

bool is_model_file(const std::string& p) {
  return p.size() > 12 && p.compare(p.size() - 12, 12, ".safetensors") == 0;
}

// The clips named `clips` of a dataset: the built-in demo corpus (its
// generated motions, as the goldens use them) or any dataset folder that
// load_dataset reads, with its motions kept.
void load_dataset_clips(const std::string& data, const std::vector<std::string>& clips,
                        std::vector<Motion>& motions, std::vector<std::string>& captions) {
  auto unknown = [&](const std::string& name, const std::string& where, const std::string& a,
                     const std::string& b, const std::string& c) {
    return Error("--clip '" + name + "': no such clip in " + where + " (e.g. " + a + ", " + b + ", " +
                 c + ")");
  };
  if (data == "demo") {
    std::vector<LabelledMotion> corpus = demo_motions();
    for (const std::string& name : clips) {
      auto it = std::find_if(corpus.begin(), corpus.end(),
                             [&](const LabelledMotion& m) { return m.name == name; });
      if (it == corpus.end())
        throw unknown(name, "the demo corpus", corpus.front().name, corpus[corpus.size() / 2].name,
                      corpus.back().name);
      motions.push_back(it->motion);
      captions.push_back(it->name);  // the demo's names are ACTIVITY_EMOTION_TAKE
    }
    return;
  }
  DatasetOptions opt;
  opt.keep_motions = true;
  Dataset d = load_dataset(data, opt);
  if (d.clips.empty()) throw Error(data + ": the dataset has no clips");
  for (const std::string& name : clips) {
    // By the dataset's name for the clip (folders: ACTIVITY/EMOTION/STEM)
    // or, when that is unambiguous, by the file's stem alone.
    auto it = std::find_if(d.clips.begin(), d.clips.end(), [&](const Clip& c) { return c.name == name; });
    if (it == d.clips.end()) {
      auto by_stem = [&](const Clip& c) {
        return c.name.size() > name.size() && c.name.compare(c.name.size() - name.size(), name.size(), name) == 0 &&
               c.name[c.name.size() - name.size() - 1] == '/';
      };
      it = std::find_if(d.clips.begin(), d.clips.end(), by_stem);
      if (it != d.clips.end() && std::find_if(std::next(it), d.clips.end(), by_stem) != d.clips.end())
        throw Error("--clip '" + name + "': several clips of " + data + " are called that; give the full name, e.g. " +
                    it->name);
    }
    if (it == d.clips.end())
      throw unknown(name, data, d.clips.front().name, d.clips[d.clips.size() / 2].name, d.clips.back().name);
    if (!it->motion) throw Error(data + ": clip '" + name + "' was loaded without its motion");
    motions.push_back(*it->motion);
    captions.push_back(it->name + " (" + d.activities.at(it->activity) + ", " + d.emotions.at(it->emotion) + ")");
  }
}

// What a generated clip was made from, in a caption: its labels (or its
// sequence) and seed, and the model file's name.
std::string model_caption(const std::string& path, const ClipArgs& a) {
  std::string what;
  if (!a.sequence.empty()) {
    what = a.sequence;
    for (char& c : what)
      if (c == ',') c = '>';
  } else {
    what = a.activity.empty() && a.emotion.empty()
               ? std::string("unconditional")
               : a.activity + (a.activity.empty() || a.emotion.empty() ? "" : ", ") + a.emotion;
  }
  return what + ", seed " + std::to_string(a.seed) + " (" + std::filesystem::path(path).filename().string() + ")";
}

// Loads every input, refusing what this command cannot draw: BVH files,
// model files (a clip generated as `saae generate` does), and clips of a
// dataset (`--data DIR|demo --clip NAME`, repeatable).
// `captions` gets one line per input saying what it is.
std::vector<Motion> load_inputs(const std::vector<std::string>& paths, const std::string& data,
                                const std::vector<std::string>& clips, const char* who,
                                const GenerateArgs& gen = {}, std::vector<std::string>* captions = nullptr) {
  std::vector<Motion> motions;
  std::vector<std::string> names;
  if (!clips.empty() && data.empty()) throw Error("--clip needs --data DIR (or --data demo)");
  if (!data.empty() && clips.empty()) throw Error("--data needs --clip NAME (the clip to draw)");
  if (!data.empty()) load_dataset_clips(data, clips, motions, names);
  for (const std::string& p : paths) {
    if (is_model_file(p)) {
      ModelBundle bundle = load_model_file(p);
      apply_latent_choice(bundle, gen.latent);
      motions.push_back(generate_clip(who, bundle, p, gen.clip));
      names.push_back(model_caption(p, gen.clip));
      continue;
    }
    BvhReadResult r = load_bvh(p);
    for (const auto& w : r.warnings) std::fprintf(stderr, "saae %s: warning: %s\n", who, w.c_str());
    motions.push_back(std::move(r.motion));
    names.push_back(std::filesystem::path(p).filename().string());
  }
  if (captions) *captions = std::move(names);
  return motions;
}

// The caption's colour of actor i: its body colour, lightened to read on the band.
std::uint32_t caption_colour(int i) {
  const glm::vec3 c = 0.45f * actor_color(i) + glm::vec3(0.55f);
  auto byte = [](float v) { return static_cast<std::uint32_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); };
  return byte(c.r) << 24 | byte(c.g) << 16 | byte(c.b) << 8 | 0xFFu;
}

// How the actors are drawn when they are on a character (--character): its
// mesh in the renderer, and whether its skeleton is drawn over it.
struct Dressing {
  const Character* character = nullptr;
  int mesh = -1;
  bool skeleton = false;
};

// Side by side along X, centred, each in its palette colour; on the
// character where there is one (several are told apart by a tint of their
// colour on its materials).
std::vector<Actor> place_actors(const std::vector<Motion>& motions, const Dressing& dressing = {}) {
  std::vector<Actor> actors;
  for (size_t i = 0; i < motions.size(); ++i) {
    Actor a{&motions[i], actor_color(int(i)), 0.0f};
    a.character = dressing.character;
    a.character_mesh = dressing.mesh;
    a.skeleton_overlay = dressing.skeleton;
    if (motions.size() > 1) a.mesh_tint = glm::mix(glm::vec3(1.0f), a.color, 0.5f);
    actors.push_back(a);
  }
  if (actors.size() > 1) {
    // Space them by the widest character's largest pose, plus a little air.
    float spacing = 0.0f;
    for (const Actor& a : actors) {
      const Stage s = make_stage(std::span<const Actor>(&a, 1));
      spacing = std::max(spacing, std::max(s.pose_extent.x, 0.35f * s.size) * 1.25f);
    }
    for (size_t i = 0; i < actors.size(); ++i)
      actors[i].x_offset = (float(i) - 0.5f * float(actors.size() - 1)) * spacing;
  }
  return actors;
}

}  // namespace

int cmd_render(int argc, char** argv) {
  CLI::App cli{
      "Render one frame of a BVH clip or a contact sheet of N frames spread over it to a PNG, or the\n"
      "whole clip as a preview video (--video OUT.mp4 through ffmpeg, or OUT.gif with nothing installed).\n"
      "Several inputs are drawn side by side, each in its own colour; sheets and videos are captioned\n"
      "with what each input is. Headless (OSMesa) by default."};
  cli.name("saae render");
  std::vector<std::string> inputs;
  std::string out, size_arg, camera_arg, backend(default_headless_backend());
  std::string data;
  std::vector<std::string> clips;
  int frame = 0, sheet = 0, columns = 0;
  bool trails = false, rows = false, no_caption = false;
  std::string video;
  double video_fps = 0;
  GenerateArgs gen;
  cli.add_option("INPUT", inputs,
                 "BVH file(s) or model file(s) (.safetensors: a generated clip); several are drawn side "
                 "by side");
  cli.add_option("--data", data, "Dataset folder, or 'demo' for the built-in corpus (with --clip)");
  cli.add_option("--clip", clips, "Clip of the --data dataset by name, e.g. walk_happy_1 (repeat for "
                                  "side by side)");
  add_clip_options(cli, gen.clip, "Model inputs");
  cli.add_option("--latent", gen.latent, std::string("Model inputs: ") + kLatentHelp)
      ->check(CLI::IsMember({"label", "prior"}));
  auto* out_opt = cli.add_option("-o,--output", out, "PNG file to write");
  auto* video_opt = cli.add_option("--video", video,
                                   "Write the whole clip as a video instead: OUT.mp4 (H.264, needs ffmpeg) or OUT.gif");
  out_opt->excludes(video_opt);
  auto* fps_opt = cli.add_option("--fps", video_fps, "--video: frames per second (default: the clip's, at most 30)")
                      ->check(CLI::Range(1.0, 120.0));
  fps_opt->needs(video_opt);
  auto* frame_opt = cli.add_option("--frame", frame, "Frame to render (default 0)")->check(CLI::NonNegativeNumber);
  auto* sheet_opt = cli.add_option("--sheet", sheet, "Contact sheet of N frames spread over the clip")
                        ->check(CLI::Range(1, 256));
  frame_opt->excludes(sheet_opt);
  video_opt->excludes(frame_opt)->excludes(sheet_opt);
  cli.add_flag("--rows", rows, "--sheet: one row per input, each captioned (as the paper's Fig. 2), instead of "
                               "all inputs side by side in every tile")
      ->needs(sheet_opt);
  cli.add_flag("--no-caption", no_caption, "Sheets and videos without their caption");
  cli.add_option("--columns", columns, "Tiles per row of the contact sheet (default: about square)")
      ->check(CLI::Range(1, 256));
  cli.add_option("--size", size_arg,
                 "WIDTHxHEIGHT of the image, of each tile with --sheet, or of the video (default 512x512, "
                 "256x256 tiles, 640x480 video)");
  cli.add_option("--camera", camera_arg,
                 "YAW,PITCH[,DISTANCE]: degrees about the up axis and above the horizon; the distance "
                 "in the clip's units (default 30,12 and framed on the clip)");
  cli.add_flag("--trails", trails, "Draw the paths of the root and the feet over the clip");
  std::string character_path;
  bool skeleton = false;
  auto* character_opt = cli.add_option(
      "--character", character_path,
      "A character to draw every input on: a .glb or .gltf with a skin (drawn as its skinned mesh, with its "
      "materials) or a .bvh skeleton; each input is retargeted onto its skeleton");
  cli.add_flag("--skeleton", skeleton, "--character: draw the skeleton over the character's mesh")->needs(character_opt);
  std::string quality;
  cli.add_option("--quality", quality,
                 "high (4x MSAA, shadow map; the default for stills) or fast (the studio's live viewport "
                 "look; the default for videos)")
      ->check(CLI::IsMember({"high", "fast"}));
  cli.add_option("--backend", backend, "GL context backend: osmesa (headless) or glfw")
      ->check(CLI::IsMember({"osmesa", "glfw"}));
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  if (out.empty() && video.empty()) {
    std::fprintf(stderr, "saae render: give -o OUT.png or --video OUT.mp4|OUT.gif (see --help)\n");
    return 2;
  }
  if (quality.empty()) quality = video.empty() ? "high" : "fast";
  try {
    const Size size =
        parse_size(size_arg.empty() ? (sheet > 0 ? "256x256" : !video.empty() ? "640x480" : "512x512") : size_arg);
    // Before any rendering: a video that cannot be written is said at once.
    if (!video.empty() && video_format(video) == VideoFormat::mp4 && find_ffmpeg().empty())
      throw Error(ffmpeg_missing_message(video));
    const CameraArg cam_arg = camera_arg.empty() ? CameraArg{} : parse_camera(camera_arg);
    if (inputs.empty() && clips.empty()) {
      std::fprintf(stderr, "saae render: give a BVH file, a model file or --data DIR --clip NAME (see --help)\n");
      return 2;
    }
    std::vector<std::string> captions;
    std::vector<Motion> motions = load_inputs(inputs, data, clips, "render", gen, &captions);
    Character character;
    if (!character_path.empty()) {
      character = load_character(character_path);
      for (std::size_t i = 0; i < motions.size(); ++i) {
        motions[i] = retarget(motions[i], character);
        if (i < captions.size()) captions[i] += " on " + character.name;
      }
    }
    std::vector<std::uint32_t> caption_colours;
    for (std::size_t i = 0; i < captions.size(); ++i) caption_colours.push_back(caption_colour(static_cast<int>(i)));
    if (no_caption) captions.clear();
    auto context = make_context(backend, 16, 16, false);
    Renderer renderer(*context, renderer_options(parse_render_quality(quality)));
    Dressing dressing;
    if (!character_path.empty()) {
      dressing.character = &character;
      dressing.mesh = character.has_mesh() ? renderer.add_character(character) : -1;
      dressing.skeleton = skeleton;
    }
    const std::vector<Actor> actors = place_actors(motions, dressing);
    const Stage stage = make_stage(actors);
    if (frame >= stage.frames)
      throw Error("--frame " + std::to_string(frame) + ": the clip has " + std::to_string(stage.frames) +
                  " frames (0.." + std::to_string(stage.frames - 1) + ")");
    Camera cam;
    cam.yaw_deg = cam_arg.yaw;
    cam.pitch_deg = cam_arg.pitch;
    Image img;
    if (!video.empty()) {
      // Every frame of the longest clip, resampled to the video's rate.
      const double clip_fps = motions[0].frame_time > 0 ? 1.0 / motions[0].frame_time : 30.0;
      const double fps = video_fps > 0 ? video_fps : std::min(clip_fps, 30.0);
      const int count = std::max(1, static_cast<int>(std::floor((stage.frames - 1) / clip_fps * fps)) + 1);
      VideoWriter writer(video, size.w, size.h, fps);
      for (int i = 0; i < count; ++i) {
        const int f = std::min(stage.frames - 1, static_cast<int>(std::lround(i / fps * clip_fps)));
        frame_camera(cam, actors, stage, f, float(size.w) / float(size.h));
        if (cam_arg.distance > 0) cam.distance = cam_arg.distance;
        Image shot = renderer.render_image(make_scene(actors, stage, f, trails), cam, size.w, size.h);
        draw_caption(shot, captions, caption_colours);
        writer.add_frame(shot);
      }
      writer.finish();
      std::printf("%s: %dx%d, %d frames at %.3g fps (%.2f s)\n", video.c_str(), size.w, size.h, count, fps,
                  count / fps);
      return 0;
    }
    if (sheet > 0 && rows && actors.size() > 1) {
      // One row per input, each framed on its own and named.
      std::vector<Image> strips;
      for (std::size_t i = 0; i < actors.size(); ++i) {
        Actor solo = actors[i];
        solo.x_offset = 0;
        const std::span<const Actor> one(&solo, 1);
        SheetOptions opt;
        opt.frames = sheet;
        opt.columns = sheet;
        opt.tile_width = size.w;
        opt.tile_height = size.h;
        opt.trails = trails;
        if (i < captions.size()) {
          opt.caption = {captions[i]};
          opt.caption_colours = {caption_colours[i]};
        }
        strips.push_back(render_contact_sheet(renderer, one, make_stage(one), cam, opt));
      }
      img = tile_images(strips, 1, 0x808080FFu);
    } else if (sheet > 0) {
      SheetOptions opt;
      opt.frames = sheet;
      opt.tile_width = size.w;
      opt.tile_height = size.h;
      opt.columns = columns;
      opt.trails = trails;
      opt.caption = captions;
      opt.caption_colours = caption_colours;
      if (cam_arg.distance > 0) {
        // A fixed distance: still centred on each frame, but not re-fitted.
        opt.auto_frame = false;
        frame_camera(cam, actors, stage, 0, float(size.w) / float(size.h));
        cam.distance = cam_arg.distance;
      }
      img = render_contact_sheet(renderer, actors, stage, cam, opt);
    } else {
      frame_camera(cam, actors, stage, frame, float(size.w) / float(size.h));
      if (cam_arg.distance > 0) cam.distance = cam_arg.distance;
      img = renderer.render_image(make_scene(actors, stage, frame, trails), cam, size.w, size.h);
    }
    write_png(out, img);
    std::printf("%s: %dx%d, %s\n", out.c_str(), img.width, img.height,
                sheet > 0 ? (std::to_string(sheet) + " frames").c_str()
                          : ("frame " + std::to_string(frame)).c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "saae render: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

int cmd_bench_render(int argc, char** argv) {
  CLI::App cli{"Time the renderer headless: milliseconds per frame (draw, MSAA resolve, readback)."};
  cli.name("saae bench render");
  std::vector<std::string> inputs;
  std::string size_arg = "512x512", backend(default_headless_backend());
  int frames = 60, samples = 4, shadow_map = 1024;
  bool json = false, no_shadows = false, no_ground = false;
  std::vector<std::string> clips;
  std::string data;
  cli.add_option("INPUT", inputs, "BVH file(s) to draw (several: side by side); default: the demo walk");
  cli.add_option("--data", data, "Dataset folder, or 'demo' for the built-in corpus (with --clip)");
  cli.add_option("--clip", clips, "Clip of the --data dataset (default: demo walk_neutral_1)");
  cli.add_flag("--no-shadows", no_shadows, "Without the shadow map and contact shadows");
  cli.add_flag("--no-ground", no_ground, "Without the ground (sky and characters only)");
  cli.add_option("--size", size_arg, "WIDTHxHEIGHT (default 512x512)");
  cli.add_option("--frames", frames, "Frames to time (default 60)")->check(CLI::Range(1, 100000));
  auto* msaa_opt = cli.add_option("--msaa", samples,
                                  "MSAA samples of the offscreen target (default: 4 high, 1 fast; 1 = off)")
                       ->check(CLI::Range(1, 16));
  std::string quality = "high";
  cli.add_option("--quality", quality, "high (default) or fast (the studio's live viewport)")
      ->check(CLI::IsMember({"high", "fast"}));
  cli.add_option("--backend", backend, "GL context backend: osmesa (headless) or glfw")
      ->check(CLI::IsMember({"osmesa", "glfw"}));
  cli.add_option("--shadow-map", shadow_map, "Shadow-map size in texels (high quality; default 1024)")
      ->check(CLI::Range(64, 8192));
  cli.add_flag("--json", json, "Print the figures as JSON");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  using clock = std::chrono::steady_clock;
  try {
    const Size size = parse_size(size_arg);
    if (inputs.empty() && clips.empty()) {
      data = "demo";
      clips.push_back("walk_neutral_1");
    }
    const std::vector<Motion> motions = load_inputs(inputs, data, clips, "bench render");
    const std::vector<Actor> actors = place_actors(motions);
    const Stage stage = make_stage(actors);
    auto context = make_context(backend, 16, 16, false);
    RendererOptions options = renderer_options(parse_render_quality(quality));
    if (msaa_opt->count() > 0) options.msaa_samples = samples;
    samples = options.msaa_samples;
    if (options.quality == RenderQuality::high) options.shadow_map_size = shadow_map;
    Renderer renderer(*context, options);
    Camera cam;
    const float aspect = float(size.w) / float(size.h);
    // One untimed frame compiles llvmpipe's shader variants.
    frame_camera(cam, actors, stage, 0, aspect);
    renderer.render_image(make_scene(actors, stage, 0, false), cam, size.w, size.h);
    double scene_s = 0, render_s = 0;
    long long checksum = 0;
    // Process CPU time (all of llvmpipe's threads) beside the wall clock: on
    // a shared machine the wall clock mostly measures the other processes.
    const std::clock_t cpu0 = std::clock();
    for (int i = 0; i < frames; ++i) {
      const int f = i % stage.frames;
      const auto t0 = clock::now();
      frame_camera(cam, actors, stage, f, aspect);
      Scene scene = make_scene(actors, stage, f, false);
      scene.shadows = !no_shadows;
      scene.ground = !no_ground;
      const auto t1 = clock::now();
      const Image img = renderer.render_image(scene, cam, size.w, size.h);
      const auto t2 = clock::now();
      checksum += img.rgba[img.rgba.size() / 2];
      scene_s += std::chrono::duration<double>(t1 - t0).count();
      render_s += std::chrono::duration<double>(t2 - t1).count();
    }
    const double cpu_ms_per_frame = 1000.0 * double(std::clock() - cpu0) / CLOCKS_PER_SEC / frames;
    const double ms_per_frame = 1000.0 * (scene_s + render_s) / frames;
    const double ms_render = 1000.0 * render_s / frames;
    const char* threads = std::getenv("LP_NUM_THREADS");
    const std::string driver = gl_driver_description(context->gl());
    if (json) {
      nlohmann::json j;
      j["benchmark"] = "render";
      j["width"] = size.w;
      j["height"] = size.h;
      j["frames"] = frames;
      j["quality"] = quality;
      j["msaa"] = samples;
      j["shadows"] = !no_shadows;
      j["shadow_map"] = shadow_map;
      j["ground"] = !no_ground;
      j["joints"] = motions[0].joint_count();
      j["characters"] = motions.size();
      j["ms_per_frame"] = ms_per_frame;
      j["ms_render_readback"] = ms_render;
      j["cpu_ms_per_frame"] = cpu_ms_per_frame;
      j["ms_scene_build"] = 1000.0 * scene_s / frames;
      j["backend"] = backend;
      j["driver"] = driver;
      j["lp_num_threads"] = threads ? threads : "";
      j["checksum"] = checksum;
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("render %dx%d, %d frames, %s quality, msaa %d, %s\n", size.w, size.h, frames,
                  quality.c_str(), samples, driver.c_str());
      std::printf("  %.2f ms/frame (render + readback %.2f ms, scene %.2f ms), %.2f ms CPU/frame, "
                  "LP_NUM_THREADS=%s\n",
                  ms_per_frame, ms_render, 1000.0 * scene_s / frames, cpu_ms_per_frame,
                  threads ? threads : "(default)");
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "saae bench render: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace saae::app
