// render/skin/skinned_meshes.h: the characters a Renderer holds on the GPU
// (core/character/character.h: meshes, weights, materials, textures) and the
// passes that draw them, skinned in the vertex shader (skinned.vert.glsl).
//
// A character is uploaded once, when it is loaded, and drawn every frame
// from its joints' skinning matrices alone: a frame costs one small texture
// upload (four RGBA32F texels a joint) whatever the mesh's size. The
// renderer calls prepare() once a frame, before its shadow pass, then
// draw_shadow() and draw() with the same figures. Like render/gl, this
// folder is below the renderer's own files: the renderer hands it each
// frame's figures as SkinnedDraws (render/scene.h's SkinnedFigure, less
// what the capsules draw).
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "render/gl/gl_api.h"

namespace saae {

struct Character;

// One character to draw this frame: the id add() returned, one skinning
// matrix per joint (world(j) * inverse_bind(j)), and a tint of its materials.
struct SkinnedDraw {
  int character = -1;
  std::span<const glm::mat4> skinning;
  glm::vec3 tint{1.0f};
};

// The key light and the camera, as the capsules' shader gets them.
struct SkinnedLighting {
  glm::mat4 view_proj{1.0f}, light_view_proj{1.0f};
  glm::vec3 eye{0.0f}, key_dir{0.0f, 1.0f, 0.0f};
  float shadow_bias = 0.0f, normal_offset = 0.0f;
  bool shadows = false;
  GLuint shadow_map = 0;  // bound to texture unit 0 by the caller
};

struct SkinnedMeshes {
  struct Mesh {
    GLuint vao = 0, vbo = 0, ibo = 0;
    GLsizei index_count = 0;
    int material = -1;
  };
  struct Material {
    glm::vec3 base_color{0.6f};
    int texture = -1;  // index into Gpu::textures
    bool double_sided = false;
  };
  struct Gpu {
    bool live = false;
    int joints = 0;
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    std::vector<GLuint> textures;
    // Per joint, the bounding sphere (bind space centre, radius) of the
    // vertices it moves most, so that a frame's bounds (for the shadow
    // map's fit) cost one matrix product a joint, not a skinned mesh.
    std::vector<glm::vec4> spheres;
  };

  const GlApi* gl = nullptr;
  GLuint prog = 0, shadow_prog = 0;
  GLuint joint_tex = 0, white_tex = 0;
  int joint_rows = 0;  // the joint texture's height
  std::vector<Gpu> characters;
  std::vector<float> texels;       // scratch: this frame's matrices
  std::vector<int> figure_rows;    // scratch: each figure's first row
  std::vector<bool> figure_drawn;  // scratch: each figure names a live character

  explicit SkinnedMeshes(const GlApi& gl);
  ~SkinnedMeshes();
  SkinnedMeshes(const SkinnedMeshes&) = delete;
  SkinnedMeshes& operator=(const SkinnedMeshes&) = delete;

  // A decoded base colour texture (RGBA8 sRGB, rows top to bottom); the
  // renderer decodes the character's PNG and JPEG bytes into these.
  struct Texture {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;
  };
  // Uploads `character`'s meshes and materials, and `textures` (its
  // textures decoded, in their order); returns its id. Throws saae::Error
  // naming the character's file on a vertex that names a joint the skeleton
  // does not have, or attribute arrays of different lengths.
  int add(const Character& character, const std::vector<Texture>& textures);
  void remove(int id);
  bool holds(int id) const;
  int triangle_count(int id) const;

  // Uploads the matrices of every figure whose character is held, and grows
  // lo/hi by its bounds. Figures naming no held character are skipped.
  void prepare(std::span<const SkinnedDraw> figures, glm::vec3& lo, glm::vec3& hi);
  // Depth into the bound shadow framebuffer.
  void draw_shadow(std::span<const SkinnedDraw> figures, const glm::mat4& light_view_proj) const;
  // The lit, textured meshes into the bound framebuffer.
  void draw(std::span<const SkinnedDraw> figures, const SkinnedLighting& light) const;
};

}  // namespace saae
