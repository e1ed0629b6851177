// app/studio_app.cpp: the studio's wiring.
//
// Sections:
//   1. ImGui session (context, fonts, style, ini file)
//   2. App construction and destruction
//   3. The frame loop, statistics and screenshots
//   4. Commands
#include "app/studio_app.h"

#include <imgui.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/gl_window.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "ui/keys.h"
#include "ui/panels.h"
#include "ui/soft_raster.h"

namespace saae::app {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- 1. ImGui session

ImGuiSession::ImGuiSession(int width, int height, const std::string& ini) : ini_path(ini) {
  IMGUI_CHECKVERSION();
  context = ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = ini_path.empty() ? nullptr : ini_path.c_str();
  io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
  io.DeltaTime = 1.0f / 60.0f;
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowRounding = 3;
  style.FrameRounding = 2;
  style.WindowBorderSize = 1;
  style.Colors[ImGuiCol_WindowBg].w = 0.94f;
  // Built here so that headless frames (and their software screenshots) have
  // the same atlas as windowed ones; the GL backend uploads it again itself.
  unsigned char* pixels = nullptr;
  io.Fonts->GetTexDataAsRGBA32(&pixels, &font_w, &font_h);
  font_rgba.assign(pixels, pixels + static_cast<std::size_t>(font_w) * font_h * 4);
  ui::key::install_key_map(io);
}

ImGuiSession::~ImGuiSession() { ImGui::DestroyContext(context); }

// ---------------------------------------------------------------- 2. App

App::App(StudioOptions o) : options(std::move(o)) {
  config = config_dir(options.config_dir);
  std::string warning;
  settings = load_settings(config, warning);
  if (!warning.empty()) std::fprintf(stderr, "saae-studio: %s\n", warning.c_str());
  ui = settings.ui;
  std::error_code ec;
  fs::create_directories(config, ec);
  imgui = std::make_unique<ImGuiSession>(options.width, options.height,
                                         ec ? std::string() : (fs::path(config) / "imgui.ini").string());
  if (!options.headless) window = std::make_unique<GlWindow>(options.width, options.height, "SAAE Studio");
  // The ImGui font texture the headless rasteriser recognises.
  if (!window) ImGui::GetIO().Fonts->SetTexID(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(1)));
  view.data.recent = settings.recent;
  browse(ui.data_path.empty() || ui.data_path == "demo" ? fs::current_path().string() : ui.data_path);
}

App::~App() {
  if (!options.save_settings) return;
  settings.ui = ui;
  settings.recent = view.data.recent;
  try {
    save_settings(config, settings);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saae-studio: %s\n", e.what());
  }
}

// ---------------------------------------------------------------- 3. Frame loop

void App::frame(double dt) {
  const auto t0 = std::chrono::steady_clock::now();
  ImGuiIO& io = ImGui::GetIO();
  if (window) {
    window->begin_frame();
  } else {
    io.DisplaySize = ImVec2(static_cast<float>(options.width), static_cast<float>(options.height));
    io.DeltaTime = static_cast<float>(std::max(dt, 1e-4));
  }
  ImGui::NewFrame();
  pending.clear();
  ui::studio_frame(view, ui, pending);
  ImGui::Render();
  for (const ui::Command& c : pending) apply(c);
  if (window) {
    window->clear();
    window->render_ui();
  }
  const auto t1 = std::chrono::steady_clock::now();
  view.frame_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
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
  ui::rasterise(*ImGui::GetDrawData(), font, ImGui::GetIO().Fonts->TexID, img);
  w = img.width;
  h = img.height;
  return img.pixels;
}

int App::run() {
  using clock = std::chrono::steady_clock;
  const auto budget = std::chrono::microseconds(16667);  // 60 frames per second at most
  auto last = clock::now();
  int done = 0;
  int status = 0;
  while (options.frames == 0 || done < options.frames) {
    if (window && window->should_close()) break;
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
    nlohmann::json j = {{"frames", done},
                        {"frame_ms_p50", pct(0.50)},
                        {"frame_ms_p95", pct(0.95)},
                        {"frame_ms_max", sorted.empty() ? 0.0 : sorted.back()},
                        {"train_steps", view.training.step},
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

// ---------------------------------------------------------------- 4. Commands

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
    else if (it->path().extension() == ".bvh" || it->path().extension() == ".BVH")
      entries.push_back({name, false});
  }
  std::sort(entries.begin(), entries.end(), [](const ui::FolderEntry& a, const ui::FolderEntry& b) {
    return a.is_folder != b.is_folder ? a.is_folder : a.name < b.name;
  });
  view.data.browse_dir = p.string();
  view.data.browse_entries = std::move(entries);
}

namespace {
template <class... F>
struct overloaded : F... {
  using F::operator()...;
};
template <class... F>
overloaded(F...) -> overloaded<F...>;
}  // namespace

void App::apply(const ui::Command& command) {
  ui::PlaybackView& play = view.play;
  std::visit(overloaded{
                 [&](const ui::cmd::Browse& c) { browse(c.dir); },
                 [&](const ui::cmd::Play& c) { play.playing = c.playing; },
                 [&](const ui::cmd::StepFrames& c) {
                   play.playing = false;
                   if (play.frames > 0) play.frame = ((play.frame + c.delta) % play.frames + play.frames) % play.frames;
                 },
                 [&](const ui::cmd::Seek& c) { play.frame = std::clamp(c.frame, 0, std::max(play.frames - 1, 0)); },
                 [&](const ui::cmd::SetSpeed& c) { play.speed = std::clamp(c.speed, 0.1f, 4.0f); },
                 [&](const ui::cmd::SetLoop& c) { play.loop = c.loop; },
                 [&](const auto&) { view.training.status = "this build has no model yet"; },
             },
             command);
}

}  // namespace saae::app
