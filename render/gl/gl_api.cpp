#include "render/gl/gl_api.h"

#include <cstdio>
#include <string>

#include "core/base/error.h"

namespace saae {

GlApi load_gl_api(GlProcLoader load, void* user, const char* backend) {
  GlApi gl;
#define SAAE_GL_LOAD(suffix, name)                                                        \
  gl.name = reinterpret_cast<PFNGL##suffix##PROC>(load("gl" #name, user));                \
  if (!gl.name)                                                                           \
    throw Error(std::string(backend) + ": the OpenGL driver does not provide gl" #name    \
                " (OpenGL 3.3 core is required)");
  SAAE_GL_FUNCTIONS(SAAE_GL_LOAD)
#undef SAAE_GL_LOAD
  return gl;
}

void check_gl(const GlApi& gl, const char* what) {
  const GLenum e = gl.GetError();
  if (e == GL_NO_ERROR) return;
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(e));
  throw Error(std::string(what) + ": GL error " + buf);
}

}  // namespace saae
