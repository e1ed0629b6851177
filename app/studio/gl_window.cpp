#include "app/studio/gl_window.h"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "core/base/error.h"

namespace saae::app {

GlWindow::GlWindow(int width, int height) {
  context = make_context("glfw", width, height, true);
  auto* window = static_cast<GLFWwindow*>(context->native_window());
  if (!window) throw Error("saae-studio: the window backend gave no window");
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  // Dropped files are kept for the App to take at the start of its next
  // frame, where they become the same commands the Open buttons issue.
  glfwSetWindowUserPointer(window, this);
  glfwSetDropCallback(window, [](GLFWwindow* w, int count, const char** paths) {
    auto* self = static_cast<GlWindow*>(glfwGetWindowUserPointer(w));
    if (!self) return;
    for (int i = 0; i < count; ++i)
      if (paths[i]) self->dropped.emplace_back(paths[i]);
  });
  ImGui_ImplOpenGL3_Init("#version 330 core");
  const std::string driver = gl_driver_description(context->gl());
  software_gl = driver.find("llvmpipe") != std::string::npos || driver.find("softpipe") != std::string::npos ||
                driver.find("swrast") != std::string::npos;
  viewport_scale = software_gl ? 0.5f : 1.0f;
  if (const char* env = std::getenv("SAAE_VIEWPORT_SCALE")) {
    const float s = std::strtof(env, nullptr);
    if (s >= 0.25f && s <= 1.0f) viewport_scale = s;
  }
  const char* direct = std::getenv("SAAE_DIRECT_DRAW");
  back_buffer_kept = (!direct || std::string(direct) != "0") && probe_back_buffer_kept();
}

bool GlWindow::probe_back_buffer_kept() {
  // Two swaps with two colours: a kept back buffer reads back the colour
  // just drawn each time; flipped buffers show the older one (or garbage).
  // Only a software rasteriser is trusted with this, since a GPU driver may
  // keep the pixels on one frame and not on the next.
  if (!software_gl) return false;
  const GlApi& gl = context->gl();
  const float colours[2][3] = {{0.9f, 0.1f, 0.3f}, {0.2f, 0.8f, 0.4f}};
  bool kept = true;
  for (const auto& c : colours) {
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl.ClearColor(c[0], c[1], c[2], 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    context->swap_buffers();
    unsigned char px[4] = {0, 0, 0, 0};
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.ReadPixels(0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, px);
    for (int k = 0; k < 3; ++k) kept = kept && std::abs(px[k] - static_cast<int>(std::lround(c[k] * 255))) <= 2;
  }
  return kept;
}

GlWindow::~GlWindow() {
  if (auto* window = static_cast<GLFWwindow*>(context->native_window())) {
    glfwSetDropCallback(window, nullptr);
    glfwSetWindowUserPointer(window, nullptr);
  }
  release_target(context->gl(), canvas_);
  release_target(context->gl(), view_);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
}

bool GlWindow::should_close() const { return context->should_close(); }

void GlWindow::cancel_close() {
  if (auto* w = static_cast<GLFWwindow*>(context->native_window()))
    glfwSetWindowShouldClose(w, GLFW_FALSE);
}

void GlWindow::begin_frame() {
  context->poll_events();
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
}

void release_target(const GlApi& gl, ColorDepthTarget& t) {
  if (!t.fbo) return;
  gl.DeleteFramebuffers(1, &t.fbo);
  gl.DeleteRenderbuffers(1, &t.color);
  gl.DeleteRenderbuffers(1, &t.depth);
  t = {};
}

bool ensure_target(const GlApi& gl, ColorDepthTarget& t, int w, int h) {
  if (t.fbo && w == t.width && h == t.height) return false;
  release_target(gl, t);
  gl.GenFramebuffers(1, &t.fbo);
  gl.GenRenderbuffers(1, &t.color);
  gl.GenRenderbuffers(1, &t.depth);
  gl.BindRenderbuffer(GL_RENDERBUFFER, t.color);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_RGBA8, w, h);
  gl.BindRenderbuffer(GL_RENDERBUFFER, t.depth);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_DEPTH24_STENCIL8, w, h);
  gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t.color);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, t.depth);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("saae-studio: the driver refused a " + std::to_string(w) + "x" + std::to_string(h) + " framebuffer");
  t.width = w;
  t.height = h;
  return true;
}

void GlWindow::draw_frame(std::vector<ui::Rect> damage, const ui::Rect& viewport, bool viewport_changed,
                          const std::function<void(const Viewport&)>& draw3d) {
  const GlApi& gl = context->gl();
  const int w = context->framebuffer_width(), h = context->framebuffer_height();
  if (w <= 0 || h <= 0) return;  // minimised
  GLuint target = 0;
  if (back_buffer_kept) {
    if (w != direct_w_ || h != direct_h_) canvas_fresh = true;
    direct_w_ = w;
    direct_h_ = h;
  } else {
    if (ensure_target(gl, canvas_, w, h)) canvas_fresh = true;
    target = canvas_.fbo;
  }
  ImDrawData* draw = ImGui::GetDrawData();
  const float dw = std::max(draw->DisplaySize.x, 1.0f), dh = std::max(draw->DisplaySize.y, 1.0f);
  const float sx = w / dw, sy = h / dh;
  if (canvas_fresh) damage = {ui::Rect{0, 0, dw, dh}};
  bool touches = viewport_changed || canvas_fresh;
  for (const ui::Rect& r : damage) touches = touches || ui::overlaps(r, viewport);
  if (touches) ui::add_rect(damage, viewport);
  canvas_fresh = false;

  gl.BindFramebuffer(GL_FRAMEBUFFER, target);
  gl.Viewport(0, 0, w, h);
  gl.Enable(GL_SCISSOR_TEST);
  gl.ClearColor(0.16f, 0.17f, 0.19f, 1.0f);
  auto scissor = [&](const ui::Rect& r) {
    const int x0 = static_cast<int>(r.x * sx), y0 = static_cast<int>(r.y * sy);
    const int x1 = static_cast<int>(std::ceil((r.x + r.w) * sx)), y1 = static_cast<int>(std::ceil((r.y + r.h) * sy));
    gl.Scissor(x0, h - y1, x1 - x0, y1 - y0);
  };
  for (const ui::Rect& r : damage) {
    scissor(r);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }
  gl.Disable(GL_SCISSOR_TEST);
  if (touches) {
    const Viewport vp{target, static_cast<int>(viewport.x * sx), static_cast<int>(h - (viewport.y + viewport.h) * sy),
                      static_cast<int>(viewport.w * sx), static_cast<int>(viewport.h * sy)};
    if (vp.width > 0 && vp.height > 0) {
      if (viewport_scale >= 1.0f) {
        draw3d(vp);
      } else {
        // Drawn small, then stretched into the canvas: the skeleton's soft
        // shading survives the linear filter; the panels stay sharp.
        const int lw = std::max(1, static_cast<int>(std::lround(vp.width * viewport_scale)));
        const int lh = std::max(1, static_cast<int>(std::lround(vp.height * viewport_scale)));
        ensure_target(gl, view_, lw, lh);
        draw3d(Viewport{view_.fbo, 0, 0, lw, lh});
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, view_.fbo);
        gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
        gl.BlitFramebuffer(0, 0, lw, lh, vp.x, vp.y, vp.x + vp.width, vp.y + vp.height, GL_COLOR_BUFFER_BIT,
                           GL_LINEAR);
      }
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, target);
    gl.Viewport(0, 0, w, h);
  }
  // ImGui once per damaged rectangle, every command clipped to it; the
  // backend skips the commands the clip leaves empty.
  for (const ui::Rect& r : damage) {
    std::vector<ImVec4> saved;
    for (int i = 0; i < draw->CmdListsCount; ++i)
      for (ImDrawCmd& c : draw->CmdLists[i]->CmdBuffer) {
        saved.push_back(c.ClipRect);
        c.ClipRect.x = std::max(c.ClipRect.x, r.x + draw->DisplayPos.x);
        c.ClipRect.y = std::max(c.ClipRect.y, r.y + draw->DisplayPos.y);
        c.ClipRect.z = std::min(c.ClipRect.z, r.x + r.w + draw->DisplayPos.x);
        c.ClipRect.w = std::min(c.ClipRect.w, r.y + r.h + draw->DisplayPos.y);
      }
    ImGui_ImplOpenGL3_RenderDrawData(draw);
    std::size_t k = 0;
    for (int i = 0; i < draw->CmdListsCount; ++i)
      for (ImDrawCmd& c : draw->CmdLists[i]->CmdBuffer) c.ClipRect = saved[k++];
  }
  if (back_buffer_kept) return;
  // The whole canvas to the window: one copy, whatever was repainted.
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, canvas_.fbo);
  gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  gl.BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
}

void GlWindow::present() { context->swap_buffers(); }

void GlWindow::framebuffer_size(int& w, int& h) const {
  w = context->framebuffer_width();
  h = context->framebuffer_height();
}

float GlWindow::ui_content_scale() const {
  auto* window = static_cast<GLFWwindow*>(context->native_window());
  if (!window) return 1.0f;
  float sx = 1, sy = 1;
  glfwGetWindowContentScale(window, &sx, &sy);
  int ww = 0, wh = 0, fw = 0, fh = 0;
  glfwGetWindowSize(window, &ww, &wh);
  glfwGetFramebufferSize(window, &fw, &fh);
  const float framebuffer =
      ww > 0 && fw > 0 ? static_cast<float>(fw) / static_cast<float>(ww) : 1.0f;
  const float s = sy / std::max(framebuffer, 1e-3f);
  return std::isfinite(s) && s > 0 ? s : 1.0f;
}

void GlWindow::reload_fonts() {
  // The backend's objects are made again at its next frame, the font
  // texture from the atlas as it is now.
  ImGui_ImplOpenGL3_DestroyDeviceObjects();
  canvas_fresh = true;
}

std::vector<unsigned char> GlWindow::read_pixels(int& w, int& h) const {
  framebuffer_size(w, h);
  const GlApi& gl = context->gl();
  std::vector<unsigned char> rows(static_cast<std::size_t>(w) * h * 4);
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
  // GL's rows run bottom-up; images are top-down.
  std::vector<unsigned char> out(rows.size());
  const std::size_t stride = static_cast<std::size_t>(w) * 4;
  for (int y = 0; y < h; ++y)
    std::copy_n(rows.data() + static_cast<std::size_t>(h - 1 - y) * stride, stride, out.data() + y * stride);
  return out;
}

}  // namespace saae::app
