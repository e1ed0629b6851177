#include "render/gl/gl_context.h"

#include <array>
#include <cstdlib>
#include <string>

#include "core/base/error.h"

namespace saae {

// The two backends live in their own files so that the OSMesa and GLFW
// headers never meet (both declare GL entry points of their own).
std::unique_ptr<GlContext> make_osmesa_context(int w, int h);
std::unique_ptr<GlContext> make_glfw_context(int w, int h, bool visible);

std::span<const std::string_view> context_backends() {
  static constexpr std::array<std::string_view, 2> names{"glfw", "osmesa"};
  return names;
}

std::unique_ptr<GlContext> make_context(std::string_view backend, int w, int h, bool visible) {
  if (w <= 0 || h <= 0 || w > 16384 || h > 16384)
    throw Error("GL context: size " + std::to_string(w) + "x" + std::to_string(h) +
                " is out of range (1..16384)");
  if (backend == "osmesa") return make_osmesa_context(w, h);
  if (backend == "glfw") return make_glfw_context(w, h, visible);
  throw Error("GL context: unknown backend '" + std::string(backend) +
              "' (known: glfw, osmesa)");
}

std::string_view default_headless_backend() {
  const char* env = std::getenv("SAAE_GL_BACKEND");
  if (env && *env) return env;
  return "osmesa";
}

std::string gl_driver_description(const GlApi& gl) {
  auto str = [&](GLenum e) {
    const GLubyte* s = gl.GetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return str(GL_VENDOR) + " / " + str(GL_RENDERER) + " / " + str(GL_VERSION);
}

}  // namespace saae
