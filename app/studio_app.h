// app/studio_app.h: the studio application, one object that owns everything.
//
// App owns, in this order, the ImGui context, the window (absent when
// headless), the UI state, the dataset, the model and the trainer; members
// are destroyed in reverse, so the trainer thread is joined before the data
// and model it reads go away, and the window before the ImGui context its
// backends live in. There are no file-level statics anywhere in the studio.
//
// Each frame: take the trainer's newest snapshot (never waiting on it), copy
// what the panels need into a StudioView, run the panels (which emit
// Commands), apply the commands (re-decoding the generated motion when its
// labels or code changed), advance playback, draw, present. Tests construct
// an App with headless = true and drive frame() with synthetic ImGui input.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "app/studio_settings.h"
#include "ui/studio_state.h"

struct ImGuiContext;

namespace saae::app {

struct GlWindow;

struct StudioOptions {
  std::string data;        // a folder, "demo", or empty: the last one, or the demo at first start
  std::string model;       // a model file to load at start
  bool train = false;      // start training at once
  int frames = 0;          // run this many frames and exit; 0: until the window closes
  std::string screenshot;  // PNG of the last frame
  std::string stats;       // frame-time statistics JSON
  int width = 1280, height = 800;
  bool headless = false;   // no window: ImGui frames without a platform
  std::string config_dir;  // empty: $SAAE_STUDIO_CONFIG_DIR, $XDG_CONFIG_HOME/saae-studio, ~/.config/saae-studio
  bool save_settings = true;
};

// Owns the ImGui context (created first, destroyed last).
struct ImGuiSession {
  ImGuiSession(int width, int height, const std::string& ini_path);
  ~ImGuiSession();
  ImGuiSession(const ImGuiSession&) = delete;
  ImGuiSession& operator=(const ImGuiSession&) = delete;
  ImGuiContext* context = nullptr;
  std::string ini_path;  // ImGui keeps a pointer to it
  std::vector<unsigned char> font_rgba;  // the font atlas, for headless screenshots
  int font_w = 0, font_h = 0;
};

struct App {
  explicit App(StudioOptions options);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // The frame loop: returns the process exit code.
  int run();
  // One frame of dt seconds (headless: the caller sets ImGui's input first).
  void frame(double dt);
  // Applies one command; failures go into the view's error fields.
  void apply(const ui::Command& command);

  // The latest statistics: frame times in ms (all frames run so far).
  std::vector<double> frame_ms;

  StudioOptions options;
  std::string config;       // the configuration folder
  StudioSettings settings;
  std::unique_ptr<ImGuiSession> imgui;
  std::unique_ptr<GlWindow> window;  // null when headless
  ui::UiState ui;
  ui::StudioView view;
  std::vector<ui::Command> pending;

 private:
  void browse(const std::string& dir);
  void write_outputs();
  std::vector<unsigned char> screenshot_rgba(int& w, int& h);
};

}  // namespace saae::app
