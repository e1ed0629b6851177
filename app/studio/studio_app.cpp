// app/studio/studio_app.cpp: the studio's wiring.
//
// Sections:
//   1. ImGui session (context, fonts, style, ini file)
//   2. App construction and destruction
//   3. The frame loop, statistics and screenshots
//   4. The viewport's scene and camera
//   5. Commands (browse; the rest is app/studio_commands.cpp)
#include "app/studio/studio_app.h"

#include <imgui.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/studio/gl_window.h"
#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/motion/kinematics.h"
#include "render/motion_scene.h"
#include "ui/keys.h"
#include "ui/panels.h"
#include "ui/soft_raster.h"
#include "ui/ui_scale.h"

namespace saae::app {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- 1. ImGui session

ImGuiSession::ImGuiSession(int width, int height, const std::string& ini) : ini_path(ini) {
  IMGUI_CHECKVERSION();
  context = ImGui::CreateContext();
  // CreateContext makes the new context current only when none is; with
  // another one current (a second App, a test harness) GetIO() would set up
  // that other context and leave it pointing at this session's ini path
  // after this session is gone (it once wrote imgui.ini to a garbage name).
  ImGui::SetCurrentContext(context);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = ini_path.empty() ? nullptr : ini_path.c_str();
  io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
  io.DeltaTime = 1.0f / 60.0f;
  set_scale(1);
  ui::key::install_key_map(io);
}

void ImGuiSession::set_scale(float s) {
  ImGui::SetCurrentContext(context);
  ui::apply_ui_scale(s);
  scale = s;
  // Kept here so that headless frames (and their software screenshots) have
  // the same atlas as windowed ones; the GL backend uploads it again itself.
  unsigned char* pixels = nullptr;
  ImGui::GetIO().Fonts->GetTexDataAsRGBA32(&pixels, &font_w, &font_h);
  font_rgba.assign(pixels, pixels + static_cast<std::size_t>(font_w) * font_h * 4);
}

ImGuiSession::~ImGuiSession() { ImGui::DestroyContext(context); }

// ---------------------------------------------------------------- 2. App

App::App(StudioOptions o) : options(std::move(o)) {
  // Threads are set here, on the UI's thread and before any trainer exists,
  // so that the process-wide part of the setting is made while no other
  // thread computes (see set_threads). The UI decodes on one thread.
  set_threads(1);
  config = config_dir(options.config_dir);
  std::string warning;
  settings = load_settings(config, warning);
  if (!warning.empty()) std::fprintf(stderr, "saae-studio: %s\n", warning.c_str());
  // The session a crash (or a kept run) left: its settings are newer than
  // settings.json's, and its data and model open below.
  std::optional<SessionRecord> last_session;
  if (options.save_settings) {
    last_session = read_session(config, warning);
    if (!warning.empty()) std::fprintf(stderr, "saae-studio: %s\n", warning.c_str());
    if (last_session) {
      settings.ui = last_session->settings.ui;
      settings.sequence = last_session->settings.sequence;
      settings.transition_s = last_session->settings.transition_s;
      settings.recent = last_session->settings.recent;
    }
    session = std::make_unique<SessionWriter>(config);
  }
  ui = settings.ui;
  if (options.ui_size > 0) ui.layout.ui_size = options.ui_size;
  clip_seconds = std::isfinite(ui.export_seconds) ? std::clamp(ui.export_seconds, 0.0f, 36000.0f) : 10.0f;
  view.sequence.segments = settings.sequence;
  view.sequence.transition_s = settings.transition_s;
  std::error_code ec;
  fs::create_directories(config, ec);
  imgui = std::make_unique<ImGuiSession>(options.width, options.height,
                                         ec ? std::string() : (fs::path(config) / "imgui.ini").string());
  if (!options.headless) {
    window = std::make_unique<GlWindow>(options.width, options.height);
    // The live viewport redraws every frame on software GL too, so it uses
    // the fast quality (no MSAA, blob shadows); screenshots stay high.
    renderer = std::make_unique<Renderer>(*window->context, renderer_options(RenderQuality::fast));
  }
  // The ImGui font texture the headless rasteriser recognises.
  if (!window) ImGui::GetIO().Fonts->SetTexID(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(1)));
  view.data.recent = settings.recent;
  browse(ui.data_path.empty() || ui.data_path == "demo" ? fs::current_path().string() : ui.data_path);
  view.exporting.gltf_available = true;
  view.exporting.ffmpeg_available = !find_ffmpeg().empty();
  // The demo corpus at first start, so there is something to look at at once.
  const std::string data = !options.data.empty()                         ? options.data
                           : last_session && !last_session->data.empty() ? last_session->data
                           : !settings.last_data.empty()                 ? settings.last_data
                                                                         : "demo";
  open_dataset(data);
  if (!view.data.error.empty() && options.data.empty() && data != "demo") {
    // Last session's folder is gone: say so, and fall back to the demo.
    const std::string why = view.data.error;
    open_dataset("demo");
    view.data.error = why;
  }
  if (!options.model.empty()) apply(ui::cmd::LoadModel{options.model});
  else if (last_session)
    recover(*last_session);
  // Last session's character, if it can still be read (else the menu says why).
  view.character.recent = settings.character_recent;
  if (!settings.character.empty()) load_character_file(settings.character);
  first_sight();
  // The first map is in before the first frame, as the dataset and the
  // model are: the studio opens with its Latent map drawn and a model's
  // label latents known.
  wait_for_map();
  if (options.train) apply(ui::cmd::StartTraining{ui.train});
}

Renderer& App::image_renderer() {
  if (window) return *renderer;
  if (!offscreen) {
    offscreen = make_context("osmesa", 16, 16, false);
    renderer = std::make_unique<Renderer>(*offscreen);
  }
  offscreen->make_current();
  return *renderer;
}

App::~App() {
  // A read still running would outlive the App's members it reports to.
  if (dataset_loading.valid()) dataset_loading.wait();
  if (session) end_session();
  if (!options.save_settings) return;
  settings.ui = ui;
  // What plays from a saved model opens the next session; an unsaved one
  // cannot, so the last saved one stays.
  if (bundle && !bundle_file.empty()) {
    const ui::GenerateView& g = view.gen;
    settings.last = {fs::absolute(bundle_file).string(), g.activity, g.emotion_a, g.emotion_b, g.emotion_mix, g.z, g.origin};
  }
  settings.recent = view.data.recent;
  settings.character_recent = view.character.recent;
  settings.character = character.character ? character.character->path : std::string();
  settings.sequence = view.sequence.segments;
  settings.transition_s = view.sequence.transition_s;
  try {
    save_settings(config, settings);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saae-studio: %s\n", e.what());
  }
}

// ---------------------------------------------------------------- 3. Frame loop

void App::frame(double dt) {
  const auto t0 = std::chrono::steady_clock::now();
  ImGui::SetCurrentContext(imgui->context);  // this App's, whichever was current
  ImGuiIO& io = ImGui::GetIO();
  update_scale();  // before the backends' frame, which uploads a rebuilt font atlas
  if (window) {
    window->begin_frame();
  } else {
    io.DisplaySize = ImVec2(static_cast<float>(options.width), static_cast<float>(options.height));
    io.DeltaTime = static_cast<float>(std::max(dt, 1e-4));
  }
  map_age += dt;
  tick_age += dt;
  tick = tick_age >= 0.5;
  if (tick) tick_age = 0;
  poll_training_prep();
  poll_trainer();
  poll_map();
  poll_dataset();
  ImGui::NewFrame();
  pending.clear();
  // Files dropped on the window since the last frame, opened before the
  // panels' own commands.
  if (window && !window->dropped.empty()) {
    pending.push_back(ui::cmd::DropFiles{std::move(window->dropped)});
    window->dropped.clear();
  }
  ui::studio_frame(view, ui, pending);
  ImGui::Render();
  for (const ui::Command& c : pending) apply(c);
  if (sized_for != std::pair(ui.train.window, ui.train.seed)) size_training_to_data();
  // A drag's undo step closes once nothing is held.
  if (!ImGui::IsAnyItemActive()) undo_gesture = false;
  if (regenerate) decode_current();
  update_compare();
  advance(dt);
  if (video) advance_video(10.0);
  autosave(dt);
  if (window) {
    const ui::Rect vr = ui.layout.viewport;
    if (io.DisplaySize.x != last_w || io.DisplaySize.y != last_h) damage.first = true;
    last_w = io.DisplaySize.x;
    last_h = io.DisplaySize.y;
    const std::vector<ui::Rect> rects = ui::damaged_rects(damage, *ImGui::GetDrawData(), last_w, last_h);
    Scene scene;
    Camera camera;
    SceneKey key;
    key.visible = vr.w > 0 && vr.h > 0 && stage_scene(vr.w / vr.h, scene, camera, *renderer);
    if (key.visible) {
      key.frame = view.play.frame;
      key.motion = motion_version;
      key.yaw = camera.yaw_deg;
      key.pitch = camera.pitch_deg;
      key.distance = camera.distance;
      key.tx = camera.target.x;
      key.ty = camera.target.y;
      key.tz = camera.target.z;
      key.compare = compare_version;
      key.character = 2 * character.version + (ui.character_skeleton ? 1 : 0);
    }
    const bool changed = !(key == last_scene);
    last_scene = key;
    window->draw_frame(rects, vr, changed, [&](const Viewport& vp) {
      if (key.visible) renderer->draw(scene, camera, vp);
    });
  }
  const auto t1 = std::chrono::steady_clock::now();
  // The status line's figure changes on the tick, not every frame, so it
  // does not make the menu bar repaint all the time.
  if (tick) {
    view.frame_ms = frame_ms.empty() ? std::chrono::duration<double, std::milli>(t1 - t0).count() : frame_ms.back();
  }
}

void App::update_scale() {
  // The monitor's content scale over the framebuffer's (1 on X11 and
  // Windows; on a Retina Mac the framebuffer already has the pixels) times
  // the user's UI size: the fonts and the style are built again when it
  // changes (View > UI size, or the window moved to another monitor).
  ui.layout.ui_size = ui::clamp_ui_size(ui.layout.ui_size);
  const float content = window ? window->ui_content_scale() : 1.0f;
  const float scale =
      std::clamp(std::round(content * ui.layout.ui_size * 20.0f) / 20.0f, 0.5f, 4.0f);
  if (scale != imgui->scale) {
    imgui->set_scale(scale);
    if (window)
      window->reload_fonts();
    else
      ImGui::GetIO().Fonts->SetTexID(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(1)));
    damage.first = true;
  }
  ui.layout.scale = scale;
}

std::vector<unsigned char> App::screenshot_rgba(int& w, int& h) {
  if (window) return window->read_pixels(w, h);
  ui::RgbaImage font{imgui->font_w, imgui->font_h, imgui->font_rgba};
  ui::RgbaImage img{options.width, options.height, {}};
  img.pixels.resize(static_cast<std::size_t>(img.width) * img.height * 4);
  for (std::size_t i = 0; i < img.pixels.size(); i += 4) {
    img.pixels[i] = 41;
    img.pixels[i + 1] = 43;
    img.pixels[i + 2] = 48;
    img.pixels[i + 3] = 255;
  }
  // The viewport through the renderer on an OSMesa context, made on first use
  // so that headless runs without screenshots need no GL at all.
  const ui::Rect r = ui.layout.viewport;
  const int vw = static_cast<int>(r.w), vh = static_cast<int>(r.h), vx = static_cast<int>(r.x),
            vy = static_cast<int>(r.y);
  if (const std::optional<Image> shot_view = render_view(vw, vh)) {
    const Image& shot = *shot_view;
    for (int y = 0; y < vh && vy + y < img.height; ++y)
      for (int x = 0; x < vw && vx + x < img.width; ++x)
        std::copy_n(shot.pixel(x, y), 4, &img.pixels[(static_cast<std::size_t>(vy + y) * img.width + vx + x) * 4]);
  }
  ui::rasterise(*ImGui::GetDrawData(), font, ImGui::GetIO().Fonts->TexID, img);
  w = img.width;
  h = img.height;
  return img.pixels;
}

std::optional<Image> App::render_view(int w, int h) {
  Scene scene;
  Camera camera;
  Renderer& target = image_renderer();
  if (w <= 0 || h <= 0 || !stage_scene(static_cast<float>(w) / h, scene, camera, target)) return std::nullopt;
  return target.render_image(scene, camera, w, h);
}

int App::run() {
  using clock = std::chrono::steady_clock;
  const auto budget = std::chrono::microseconds(16667);  // 60 frames per second at most
  auto last = clock::now();
  int done = 0;
  int status = 0;
  while (options.frames == 0 || done < options.frames) {
    if (window && window->should_close()) {
      // Asked first when something would be lost (quit_dialog).
      window->cancel_close();
      apply(ui::cmd::Quit{});
    }
    if (quit_now) break;
    const auto start = clock::now();
    const double dt = std::chrono::duration<double>(start - last).count();
    last = start;
    frame(done == 0 ? 1.0 / 60 : dt);
    const bool last_frame = options.frames > 0 && done + 1 == options.frames;
    if (last_frame && !options.screenshot.empty()) {
      try {
        int w = 0, h = 0;
        const auto rgba = screenshot_rgba(w, h);
        std::string png;
        stbi_write_png_to_func(
            [](void* ctx, void* data, int size) { static_cast<std::string*>(ctx)->append(static_cast<char*>(data), size); },
            &png, w, h, 4, rgba.data(), w * 4);
        write_file_atomic(options.screenshot, png);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "saae-studio: %s\n", e.what());
        status = 1;
      }
    }
    if (window) window->present();
    frame_ms.push_back(std::chrono::duration<double, std::milli>(clock::now() - start).count());
    ++done;
    const auto used = clock::now() - start;
    if (used < budget) std::this_thread::sleep_for(budget - used);
  }
  if (!options.stats.empty()) {
    std::vector<double> sorted = frame_ms;
    std::sort(sorted.begin(), sorted.end());
    auto pct = [&](double p) {
      if (sorted.empty()) return 0.0;
      return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(std::ceil(p * sorted.size())) - (p > 0))];
    };
    nlohmann::json j = {
        {"frames", done},
        {"frame_ms_p50", pct(0.50)},
        {"frame_ms_p95", pct(0.95)},
        {"frame_ms_max", sorted.empty() ? 0.0 : sorted.back()},
        {"train_steps", view.training.step},
        {"model_steps", model_steps()},
        {"recovered", recovered.empty() ? nlohmann::json(nullptr) : nlohmann::json(recovered)},
        {"width", options.width},
        {"height", options.height},
        {"headless", window == nullptr}};
    try {
      write_file_atomic(options.stats, j.dump(2) + "\n");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "saae-studio: %s\n", e.what());
      status = 1;
    }
  }
  return status;
}

// ---------------------------------------------------------------- 4. Viewport

std::vector<Actor> App::compare_actors(const std::vector<CompareActor>& cast, bool overlaid) {
  std::vector<Actor> actors;
  float sep = 0;
  if (!overlaid)
    for (const CompareActor& c : cast) {
      Eigen::Vector3f lo, hi;
      motion_bounds(c.motion, lo, hi);
      sep = std::max(sep, std::max(hi.x() - lo.x(), 0.45f * (hi.y() - lo.y())) * 1.3f);
    }
  const float mid = 0.5f * static_cast<float>(cast.size() - 1);
  for (std::size_t i = 0; i < cast.size(); ++i) {
    const CompareActor& c = cast[i];
    actors.push_back(Actor{&c.motion, c.color, (static_cast<float>(i) - mid) * sep, &c.contacts});
  }
  return actors;
}

std::vector<Actor> App::clip_actors(const Motion& motion, const Motion* reference) {
  std::vector<Actor> actors;
  Actor gen{&motion, actor_color(0), 0.0f};
  if (reference) {
    // A body width apart: the original left (blue), the model's version
    // right (orange).
    Eigen::Vector3f lo, hi;
    motion_bounds(*reference, lo, hi);
    const float sep = std::max(hi.x() - lo.x(), 0.45f * (hi.y() - lo.y())) * 1.3f;
    actors.push_back(Actor{reference, actor_color(1), -0.5f * sep});
    gen.x_offset = 0.5f * sep;
  }
  actors.push_back(gen);
  return actors;
}

bool App::stage_scene(float aspect, Scene& scene, Camera& camera, Renderer& target) {
  if (!view.play.has_motion || generated.frames == 0) return false;
  const bool compare = ui.compare.on && !compare_cast.empty();
  const bool pair = reference && ui.side_by_side && reference->frames > 0;
  std::vector<Actor> actors = compare ? compare_actors(compare_cast, ui.compare.overlaid)
                                      : clip_actors(generated, pair ? &*reference : nullptr);
  try {
    dress_actors(character, target, actors, ui.character_skeleton);
    update_character_view();
    const Stage stage = make_stage(actors);
    // The compared clips loop at their own length while the playing one runs on.
    const int frame = compare ? view.play.frame % std::max(stage.frames, 1)
                              : std::clamp(view.play.frame, 0, generated.frames - 1);
    Marks marks;
    if (compare) {
      marks.trail_frames = ui.compare.trails ? ui.compare.trail_frames : 0;
      marks.contacts = ui.compare.contacts;
    }
    scene = make_scene(actors, stage, frame, marks);
    camera.yaw_deg = ui.camera.yaw_deg;
    camera.pitch_deg = ui.camera.pitch_deg;
    frame_camera(camera, actors, stage, ui.camera.follow ? frame : 0, aspect);
    camera.distance *= ui.camera.zoom;
    camera.target += glm::vec3(ui.camera.pan[0], ui.camera.pan[1], ui.camera.pan[2]) * stage.size;
  } catch (const std::exception&) {
    return false;  // a degenerate motion (no joints): nothing to draw
  }
  return true;
}

// ---------------------------------------------------------------- 5. Commands

void App::browse(const std::string& dir) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(dir.empty() ? fs::current_path() : fs::path(dir), ec);
  if (ec || !fs::is_directory(p, ec)) {
    view.data.error = dir + ": not a folder";
    return;
  }
  std::vector<ui::FolderEntry> entries;
  for (fs::directory_iterator it(p, fs::directory_options::skip_permission_denied, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::error_code e2;
    if (it->is_directory(e2))
      entries.push_back({name, true});
    else if (const std::string ext = it->path().extension().string();
             ext == ".bvh" || ext == ".BVH" || ext == ".glb" || ext == ".gltf")
      entries.push_back({name, false});
  }
  std::sort(entries.begin(), entries.end(), [](const ui::FolderEntry& a, const ui::FolderEntry& b) {
    return a.is_folder != b.is_folder ? a.is_folder : a.name < b.name;
  });
  view.data.browse_dir = p.string();
  view.data.browse_entries = std::move(entries);
}

}  // namespace saae::app
