// render/renderer.h: the skeleton renderer, one interface for both context
// backends. Draws a Scene seen by a Camera: a sky gradient, a gridded ground
// with the key light's shadow and soft contact shadows, the figures as lit
// instanced capsules, characters as their skinned meshes (uploaded once by
// add_character, skinned on the GPU each frame), and trails.
//
// Two qualities. `high` (stills, goldens): 4x MSAA, a per-pixel grid, the
// key light's shadow map with PCF on the ground and on the figures, and
// contact occlusion per ground pixel. `fast` (the studio's live viewport):
// what llvmpipe can fill cheaply, since it is fragment bound. The sky and
// ground are lit per vertex, the grid is line geometry, the shadows are
// soft capsules projected from each bone along the key light plus contact
// spots under the low joints, drawn as small alpha quads, capsules are
// tessellated for their size on screen, and there is no MSAA by default.
// The fast shadows are kept in the target's alpha channel for a moment, so
// a fast target needs one (the offscreen target has; RGBA windows do too).
//
// It draws either into a framebuffer the caller owns (the window, or the
// studio's viewport) or into its own offscreen target (MSAA, resolved into a
// texture the UI can show and tests read back). All GL calls go through the
// context's function table; the context must be current.
#pragma once

#include <memory>
#include <string>

#include "render/camera.h"
#include "render/gl/gl_context.h"
#include "render/image.h"
#include "render/scene.h"

namespace saae {

struct Character;

struct Viewport {
  GLuint framebuffer = 0;  // 0: the context's default framebuffer
  int x = 0, y = 0, width = 0, height = 0;
};

enum class RenderQuality { high, fast };

struct RendererOptions {
  int msaa_samples = 4;        // of the offscreen target; 0 or 1 disables MSAA
  int shadow_map_size = 1024;  // high quality only
  RenderQuality quality = RenderQuality::high;
};

// The usual options of each quality: high {4x MSAA, 1024 shadow map},
// fast {no MSAA, no shadow map}.
RendererOptions renderer_options(RenderQuality quality);
// "high" / "fast" and back; parse throws saae::Error naming the value.
const char* render_quality_name(RenderQuality quality);
RenderQuality parse_render_quality(const std::string& name);

class Renderer {
 public:
  // Compiles the shaders and creates the meshes; throws saae::Error (with
  // the shader's name and the driver's log) if the driver refuses them.
  explicit Renderer(GlContext& context, const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws into `target` (its viewport only; the rest is left as it was).
  void draw(const Scene& scene, const Camera& camera, const Viewport& target);

  // Draws into the offscreen target of w x h (created or resized as needed)
  // and resolves it; returns the GL texture holding the colour (RGBA8, rows
  // bottom-up as GL stores them) for ImGui::Image or further use.
  GLuint render_offscreen(const Scene& scene, const Camera& camera, int w, int h);
  // The last offscreen render read back, top row first.
  Image read_offscreen() const;
  // render_offscreen then read_offscreen.
  Image render_image(const Scene& scene, const Camera& camera, int w, int h);

  // Uploads a character's meshes, materials and textures (a Character of
  // core/character/character.h) and returns the id a SkinnedFigure names.
  // Throws saae::Error naming its file on skin data the GPU cannot take.
  int add_character(const Character& character);
  // Frees an id of add_character; figures that still name it are not drawn.
  void remove_character(int id);
  // The triangles of a held character (0 for an id it does not hold).
  int character_triangles(int id) const;

  GlContext& context() const { return context_; }

 private:
  struct Resources;
  GlContext& context_;
  std::unique_ptr<Resources> res_;
};

}  // namespace saae
