// app/studio/gl_window.h: the studio's window: the renderer's "glfw" context (an
// OpenGL 3.3 core window) with the ImGui GLFW and OpenGL3 backends bound to it.
//
// This is the edge of the program: the ImGui backends are touched here and
// nowhere else. Headless runs (tests, --headless) make no window at all and
// run the same ImGui frames without a platform.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <functional>

#include "render/gl/gl_context.h"
#include "render/renderer.h"
#include "ui/damage.h"

namespace saae::app {

// An offscreen framebuffer with a colour and a depth-stencil renderbuffer.
struct ColorDepthTarget {
  GLuint fbo = 0, color = 0, depth = 0;
  int width = 0, height = 0;
};
// (Re)creates t at w x h if its size differs; true when it did. Throws
// saae::Error if the driver refuses the framebuffer.
bool ensure_target(const GlApi& gl, ColorDepthTarget& t, int w, int h);
void release_target(const GlApi& gl, ColorDepthTarget& t);

struct GlWindow {
  // Throws saae::Error when the context cannot start (no display).
  GlWindow(int width, int height);
  ~GlWindow();
  GlWindow(const GlWindow&) = delete;
  GlWindow& operator=(const GlWindow&) = delete;

  bool should_close() const;
  // Takes back a close request (the user is asked first, and may cancel).
  void cancel_close();
  // Polls events and starts ImGui's platform and renderer frames.
  void begin_frame();
  // Draws a frame into the window's canvas, an offscreen framebuffer that
  // keeps its pixels between frames, then copies it to the window. Only
  // `damage` (display coordinates) is repainted: cleared, the 3D view drawn by
  // draw3d if the damage reaches `viewport` (which is then repainted whole),
  // and ImGui's draw data drawn clipped to it. With software GL this is what
  // keeps a frame cheap when only a slider or a plot changed.
  void draw_frame(std::vector<ui::Rect> damage, const ui::Rect& viewport, bool viewport_changed,
                  const std::function<void(const Viewport&)>& draw3d);
  // Presents the frame.
  void present();
  // Paths dropped on the window since the last take (GLFW's drop callback).
  std::vector<std::string> dropped;
  // True when the canvas was (re)created this frame: everything is repainted.
  bool canvas_fresh = true;
  void framebuffer_size(int& w, int& h) const;
  // The monitor's content scale (glfwGetWindowContentScale) over the
  // framebuffer's own scale: the factor the UI is drawn larger by.
  float ui_content_scale() const;
  // Uploads ImGui's font atlas again, after it was rebuilt at a new scale.
  void reload_fonts();
  // Reads the back buffer as top-down RGBA rows (call before present).
  std::vector<unsigned char> read_pixels(int& w, int& h) const;

  std::unique_ptr<GlContext> context;
  // The 3D view is drawn at this fraction of the window's resolution and
  // scaled up with linear filtering. With software GL (llvmpipe) the
  // rasteriser's fragment work dominates a frame, so the default there is
  // 0.5 (a quarter of the pixels); with a GPU it is 1. SAAE_VIEWPORT_SCALE
  // (0.25-1) overrides it.
  float viewport_scale = 1.0f;
  bool software_gl = false;
  // True when the window's back buffer keeps its pixels across a swap (Mesa's
  // software rasteriser copies it to the window instead of flipping): the
  // frame is then drawn straight into it, saving a full-window copy per
  // frame. Otherwise an offscreen canvas keeps the last frame.
  bool back_buffer_kept = false;

 private:
  bool probe_back_buffer_kept();
  ColorDepthTarget canvas_;  // the last frame, when the back buffer does not keep it
  ColorDepthTarget view_;    // the 3D view at viewport_scale
  int direct_w_ = 0, direct_h_ = 0;  // the back buffer's size when drawing into it
};

}  // namespace saae::app
