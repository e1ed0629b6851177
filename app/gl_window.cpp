#include "app/gl_window.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <cstdio>

#include "core/error.h"

namespace saae::app {

namespace {
void glfw_error(int code, const char* text) { std::fprintf(stderr, "saae-studio: GLFW error %d: %s\n", code, text); }
}  // namespace

GlWindow::GlWindow(int width, int height, const std::string& title) {
  glfwSetErrorCallback(glfw_error);
  if (!glfwInit()) throw Error("saae-studio: cannot start GLFW (no display? try --headless or xvfb-run)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
  handle = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!handle) {
    glfwTerminate();
    throw Error("saae-studio: cannot open a " + std::to_string(width) + "x" + std::to_string(height) +
                " window with an OpenGL 3.0 context");
  }
  glfwMakeContextCurrent(handle);
  // The loop paces itself (App::run), so presenting never waits for vsync;
  // that keeps frame times honest under Xvfb and on real displays alike.
  glfwSwapInterval(0);
  ImGui_ImplGlfw_InitForOpenGL(handle, true);
  ImGui_ImplOpenGL3_Init("#version 130");
}

GlWindow::~GlWindow() {
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  glfwDestroyWindow(handle);
  glfwTerminate();
}

bool GlWindow::should_close() const { return glfwWindowShouldClose(handle) != 0; }

void GlWindow::begin_frame() {
  glfwPollEvents();
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
}

void GlWindow::clear() const {
  int w = 0, h = 0;
  framebuffer_size(w, h);
  glViewport(0, 0, w, h);
  glClearColor(0.16f, 0.17f, 0.19f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void GlWindow::render_ui() { ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData()); }

void GlWindow::present() { glfwSwapBuffers(handle); }

void GlWindow::framebuffer_size(int& w, int& h) const { glfwGetFramebufferSize(handle, &w, &h); }

std::vector<unsigned char> GlWindow::read_pixels(int& w, int& h) const {
  framebuffer_size(w, h);
  std::vector<unsigned char> rows(static_cast<std::size_t>(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
  // GL's rows run bottom-up; images are top-down.
  std::vector<unsigned char> out(rows.size());
  const std::size_t stride = static_cast<std::size_t>(w) * 4;
  for (int y = 0; y < h; ++y)
    std::copy_n(rows.data() + static_cast<std::size_t>(h - 1 - y) * stride, stride, out.data() + y * stride);
  return out;
}

}  // namespace saae::app
