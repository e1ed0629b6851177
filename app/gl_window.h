// app/gl_window.h: the studio's GLFW window with an OpenGL context, and the
// ImGui platform/renderer backends bound to it.
//
// This is the edge of the program: GLFW and the ImGui backends are touched
// here and nowhere else. Headless runs (tests, --headless) make no window at
// all and run the same ImGui frames without a platform.
#pragma once

#include <string>
#include <vector>

struct GLFWwindow;

namespace saae::app {

struct GlWindow {
  // Throws saae::Error when GLFW or the GL context cannot start (no display).
  GlWindow(int width, int height, const std::string& title);
  ~GlWindow();
  GlWindow(const GlWindow&) = delete;
  GlWindow& operator=(const GlWindow&) = delete;

  bool should_close() const;
  // Polls events and starts ImGui's platform and renderer frames.
  void begin_frame();
  // Renders ImGui's draw data over whatever was drawn.
  void render_ui();
  // Presents the frame.
  void present();
  void framebuffer_size(int& w, int& h) const;
  // Reads the back buffer as top-down RGBA rows (call before end_frame's swap).
  std::vector<unsigned char> read_pixels(int& w, int& h) const;
  // Clears the back buffer to the studio's background colour.
  void clear() const;

  GLFWwindow* handle = nullptr;
};

}  // namespace saae::app
