// render/gl/gl_context.h: an OpenGL 3.3 core context from one of two backends,
// chosen by name at start-up: "glfw" (a window, for the studio) or "osmesa"
// (headless, software llvmpipe: tests, the command line, machines without a
// display). The renderer only sees this interface and the context's own
// function table, so the same drawing code runs in both.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "render/gl/gl_api.h"

namespace saae {

class GlContext {
 public:
  virtual ~GlContext() = default;
  GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  virtual std::string_view backend() const = 0;
  // Makes this context current on the calling thread.
  virtual void make_current() = 0;
  // The GL functions of this context (valid while it is current).
  virtual const GlApi& gl() const = 0;
  // Size in pixels of the default framebuffer (the window's, or OSMesa's buffer).
  virtual int framebuffer_width() const = 0;
  virtual int framebuffer_height() const = 0;
  // Window backends: present the frame, pump events, report a close request.
  virtual void swap_buffers() {}
  virtual void poll_events() {}
  virtual bool should_close() const { return false; }
  // The GLFWwindow* of the "glfw" backend (for the ImGui backend), else null.
  virtual void* native_window() const { return nullptr; }
};

// The backend names make_context accepts.
std::span<const std::string_view> context_backends();

// Creates and makes current a context of `backend` ("glfw" or "osmesa") with a
// default framebuffer of w x h. `visible` applies to windows only. Throws
// saae::Error for an unknown backend or when the context cannot be created
// (no display, no GL 3.3 core), saying which.
std::unique_ptr<GlContext> make_context(std::string_view backend, int w, int h, bool visible);

// The backend from $SAAE_GL_BACKEND, else "osmesa": headless tools use it.
std::string_view default_headless_backend();

// Driver description for logs and benchmarks, e.g. "Mesa / llvmpipe (LLVM 15, 256 bits) / 4.5 (Core Profile) Mesa 22.3.6".
std::string gl_driver_description(const GlApi& gl);

}  // namespace saae
