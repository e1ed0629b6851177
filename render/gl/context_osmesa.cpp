// render/gl/context_osmesa.cpp: the "osmesa" backend, a headless GL 3.3 core
// context rendered by Mesa's llvmpipe into a buffer in memory. The renderer
// draws into its own framebuffer objects, so the OSMesa buffer itself is only
// the required default framebuffer.
// <GL/glcorearb.h> (through gl_context.h) must come before <GL/osmesa.h>:
// osmesa.h pulls in the legacy <GL/gl.h>, which would hide glcorearb's
// function-pointer types of OpenGL 1.x.
#include "render/gl/gl_context.h"
// clang-format off
#include <GL/osmesa.h>
// clang-format on

#include <memory>
#include <string>
#include <vector>

#include "core/base/error.h"

namespace saae {

namespace {

void (*osmesa_loader(const char* name, void*))() {
  return reinterpret_cast<void (*)()>(OSMesaGetProcAddress(name));
}

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext(int w, int h) : width_(w), height_(h), buffer_(static_cast<size_t>(w) * h * 4) {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_)
      throw Error("osmesa: cannot create an OpenGL 3.3 core context (is libosmesa6 Mesa >= 17?)");
    make_current();
    gl_ = load_gl_api(osmesa_loader, nullptr, "osmesa");
  }
  ~OsmesaContext() override {
    if (ctx_) OSMesaDestroyContext(ctx_);
  }

  std::string_view backend() const override { return "osmesa"; }
  void make_current() override {
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
      throw Error("osmesa: cannot make the context current");
  }
  const GlApi& gl() const override { return gl_; }
  int framebuffer_width() const override { return width_; }
  int framebuffer_height() const override { return height_; }

 private:
  int width_, height_;
  std::vector<unsigned char> buffer_;
  OSMesaContext ctx_ = nullptr;
  GlApi gl_;
};

}  // namespace

std::unique_ptr<GlContext> make_osmesa_context(int w, int h) {
  return std::make_unique<OsmesaContext>(w, h);
}

}  // namespace saae
