// render/gl/context_glfw.cpp: the "glfw" backend, a window with a GL 3.3 core
// context for the studio. GLFW is process-wide state, so one window context
// owns glfwInit/glfwTerminate; the studio creates exactly one.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <memory>
#include <string>

#include "core/base/error.h"
#include "render/gl/gl_context.h"

namespace saae {

namespace {

void (*glfw_loader(const char* name, void*))() { return glfwGetProcAddress(name); }

std::string glfw_error_text() {
  const char* desc = nullptr;
  glfwGetError(&desc);
  return desc ? std::string(desc) : std::string("unknown GLFW error");
}

class GlfwContext final : public GlContext {
 public:
  GlfwContext(int w, int h, bool visible) {
    if (!glfwInit())
      throw Error("glfw: cannot initialise (" + glfw_error_text() +
                  "); use the \"osmesa\" backend where there is no display");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
    window_ = glfwCreateWindow(w, h, "SAAE Studio", nullptr, nullptr);
    if (!window_) {
      const std::string why = glfw_error_text();
      glfwTerminate();
      throw Error("glfw: cannot create a window with OpenGL 3.3 core (" + why + ")");
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(1);
    try {
      gl_ = load_gl_api(glfw_loader, nullptr, "glfw");
    } catch (...) {
      glfwDestroyWindow(window_);
      glfwTerminate();
      throw;
    }
  }
  ~GlfwContext() override {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }

  std::string_view backend() const override { return "glfw"; }
  void make_current() override { glfwMakeContextCurrent(window_); }
  const GlApi& gl() const override { return gl_; }
  int framebuffer_width() const override {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return w;
  }
  int framebuffer_height() const override {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return h;
  }
  void swap_buffers() override { glfwSwapBuffers(window_); }
  void poll_events() override { glfwPollEvents(); }
  bool should_close() const override { return glfwWindowShouldClose(window_); }
  void* native_window() const override { return window_; }

 private:
  GLFWwindow* window_ = nullptr;
  GlApi gl_;
};

}  // namespace

std::unique_ptr<GlContext> make_glfw_context(int w, int h, bool visible) {
  return std::make_unique<GlfwContext>(w, h, visible);
}

}  // namespace saae
