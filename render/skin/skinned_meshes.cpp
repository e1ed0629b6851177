// render/skin/skinned_meshes.cpp: uploading characters and drawing them.
//
//   1. add / remove: vertex buffers, materials, sRGB textures with mipmaps,
//      the joints' bounding spheres
//   2. prepare: the frame's skinning matrices into the joint texture, bounds
//   3. draw_shadow, draw
#include "render/skin/skinned_meshes.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <glm/gtc/type_ptr.hpp>
#include <string>

#include "core/base/error.h"
#include "core/character/character.h"
#include "render/gl/shader.h"

namespace saae {

namespace {

// One interleaved vertex as skinned.vert.glsl reads it.
struct SkinVertex {
  float position[3];
  float normal[3];
  float uv[2];
  float color[4];  // COLOR_0, white where the mesh has none
  std::uint16_t joints[4];
  float weights[4];
};

// Texture units: the shadow map stays on 0, where the renderer binds it.
constexpr int kBaseTextureUnit = 1;
constexpr int kJointTextureUnit = 2;

GLint loc(const GlApi& gl, GLuint prog, const char* name) {
  return gl.GetUniformLocation(prog, name);
}

}  // namespace

SkinnedMeshes::SkinnedMeshes(const GlApi& api) : gl(&api) {
  prog = build_program(api, "skinned.vert.glsl", "skinned.frag.glsl");
  shadow_prog = build_program(api, "skinned.vert.glsl", "shadow.frag.glsl");
  // A white texel stands in for a material without a texture, so that the
  // sampler always has something bound.
  const std::uint8_t white[4] = {255, 255, 255, 255};
  api.GenTextures(1, &white_tex);
  api.BindTexture(GL_TEXTURE_2D, white_tex);
  api.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, white);
  api.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  api.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  api.GenTextures(1, &joint_tex);
  api.BindTexture(GL_TEXTURE_2D, joint_tex);
  api.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  api.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  api.BindTexture(GL_TEXTURE_2D, 0);
  check_gl(api, "renderer: creating the skinned-mesh resources");
}

SkinnedMeshes::~SkinnedMeshes() {
  for (int id = 0; id < static_cast<int>(characters.size()); ++id) remove(id);
  gl->DeleteTextures(1, &joint_tex);
  gl->DeleteTextures(1, &white_tex);
  gl->DeleteProgram(prog);
  gl->DeleteProgram(shadow_prog);
}

// 1. add / remove --------------------------------------------------------------

int SkinnedMeshes::add(const Character& c, const std::vector<Texture>& decoded) {
  const GlApi& g = *gl;
  const int joints = c.joint_count();
  if (joints <= 0) throw Error(c.path + ": the character has no joints to draw");
  Gpu gpu;
  gpu.live = true;
  gpu.joints = joints;
  // Bounding spheres: first each joint's vertices' box in bind space, then
  // the largest distance from its centre.
  std::vector<glm::vec3> lo(joints, glm::vec3(1e30f)), hi(joints, glm::vec3(-1e30f));
  auto main_joint = [](const SkinnedMesh& m, size_t v) {
    const Eigen::Vector4f& w = m.weights[v];
    int k = 0;
    for (int i = 1; i < 4; ++i)
      if (w[i] > w[k]) k = i;
    return static_cast<int>(m.joints[v][k]);
  };
  for (const SkinnedMesh& m : c.meshes) {
    const size_t n = m.positions.size();
    if (m.joints.size() != n || m.weights.size() != n ||
        (!m.normals.empty() && m.normals.size() != n) || (!m.uvs.empty() && m.uvs.size() != n) ||
        (!m.colors.empty() && m.colors.size() != n))
      throw Error(c.path + ": mesh '" + m.name + "' has attribute arrays of different lengths");
    for (std::uint32_t i : m.indices)
      if (i >= n)
        throw Error(c.path + ": mesh '" + m.name + "' has a triangle index past its vertices");
    std::vector<SkinVertex> vertices(n);
    for (size_t v = 0; v < n; ++v) {
      SkinVertex& out = vertices[v];
      for (int k = 0; k < 3; ++k) {
        out.position[k] = m.positions[v][k];
        out.normal[k] = m.normals.empty() ? 0.0f : m.normals[v][k];
      }
      out.uv[0] = m.uvs.empty() ? 0.0f : m.uvs[v].x();
      out.uv[1] = m.uvs.empty() ? 0.0f : m.uvs[v].y();
      for (int k = 0; k < 4; ++k) out.color[k] = m.colors.empty() ? 1.0f : m.colors[v][k];
      for (int k = 0; k < 4; ++k) {
        if (m.joints[v][k] >= joints && m.weights[v][k] > 0.0f)
          throw Error(c.path + ": mesh '" + m.name + "' weights vertex " + std::to_string(v) +
                      " to joint " + std::to_string(m.joints[v][k]) + ", but the skeleton has " +
                      std::to_string(joints));
        // A zero weight's joint is never read, but it must index the texture.
        out.joints[k] = m.joints[v][k] < joints ? m.joints[v][k] : 0;
        out.weights[k] = m.weights[v][k];
      }
      const int j = main_joint(m, v) < joints ? main_joint(m, v) : 0;
      const glm::vec3 p(out.position[0], out.position[1], out.position[2]);
      lo[j] = glm::min(lo[j], p);
      hi[j] = glm::max(hi[j], p);
    }
    Mesh gm;
    gm.material =
        m.material >= 0 && m.material < static_cast<int>(c.materials.size()) ? m.material : -1;
    gm.index_count = static_cast<GLsizei>(m.indices.size());
    g.GenVertexArrays(1, &gm.vao);
    g.BindVertexArray(gm.vao);
    g.GenBuffers(1, &gm.vbo);
    g.BindBuffer(GL_ARRAY_BUFFER, gm.vbo);
    g.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(SkinVertex)),
                 vertices.data(), GL_STATIC_DRAW);
    const GLsizei stride = sizeof(SkinVertex);
    auto attr = [&](GLuint index, GLint size, GLenum type, size_t offset) {
      g.EnableVertexAttribArray(index);
      g.VertexAttribPointer(index, size, type, GL_FALSE, stride,
                            reinterpret_cast<const void*>(offset));
    };
    attr(0, 3, GL_FLOAT, offsetof(SkinVertex, position));
    attr(1, 3, GL_FLOAT, offsetof(SkinVertex, normal));
    attr(2, 2, GL_FLOAT, offsetof(SkinVertex, uv));
    attr(5, 4, GL_FLOAT, offsetof(SkinVertex, color));
    // Unnormalised: the shader sees the indices as exact floats.
    attr(3, 4, GL_UNSIGNED_SHORT, offsetof(SkinVertex, joints));
    attr(4, 4, GL_FLOAT, offsetof(SkinVertex, weights));
    g.GenBuffers(1, &gm.ibo);
    g.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, gm.ibo);
    g.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(m.indices.size() * sizeof(std::uint32_t)),
                 m.indices.data(), GL_STATIC_DRAW);
    g.BindVertexArray(0);
    gpu.meshes.push_back(gm);
  }
  gpu.spheres.assign(joints, glm::vec4(0.0f));
  for (const SkinnedMesh& m : c.meshes)
    for (size_t v = 0; v < m.positions.size(); ++v) {
      const int j = main_joint(m, v) < joints ? main_joint(m, v) : 0;
      const glm::vec3 centre = 0.5f * (lo[j] + hi[j]);
      const glm::vec3 p(m.positions[v].x(), m.positions[v].y(), m.positions[v].z());
      gpu.spheres[j] = glm::vec4(centre, std::max(gpu.spheres[j].w, glm::length(p - centre)));
    }
  for (const CharacterMaterial& cm : c.materials) {
    Material mat;
    mat.base_color = glm::vec3(cm.base_color.x(), cm.base_color.y(), cm.base_color.z());
    mat.texture =
        cm.base_color_texture >= 0 && cm.base_color_texture < static_cast<int>(decoded.size())
            ? cm.base_color_texture
            : -1;
    mat.double_sided = cm.double_sided;
    gpu.materials.push_back(mat);
  }
  for (const Texture& t : decoded) {
    GLuint tex = 0;
    g.GenTextures(1, &tex);
    g.BindTexture(GL_TEXTURE_2D, tex);
    const bool ok =
        t.width > 0 && t.height > 0 &&
        t.rgba.size() == static_cast<size_t>(t.width) * static_cast<size_t>(t.height) * 4;
    // Base colour textures are sRGB-encoded (glTF 2.0, 3.9.2): an sRGB
    // texture hands the shader linear colour, as the lighting expects.
    const std::uint8_t white[4] = {255, 255, 255, 255};
    g.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    g.TexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, ok ? t.width : 1, ok ? t.height : 1, 0, GL_RGBA,
                 GL_UNSIGNED_BYTE, ok ? t.rgba.data() : white);
    g.GenerateMipmap(GL_TEXTURE_2D);
    g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    g.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    gpu.textures.push_back(tex);
  }
  g.BindTexture(GL_TEXTURE_2D, 0);
  check_gl(g, "renderer: uploading a character");
  // Reuse a free slot, so that ids stay small in a long session.
  for (int id = 0; id < static_cast<int>(characters.size()); ++id)
    if (!characters[id].live) {
      characters[id] = std::move(gpu);
      return id;
    }
  characters.push_back(std::move(gpu));
  return static_cast<int>(characters.size()) - 1;
}

void SkinnedMeshes::remove(int id) {
  if (!holds(id)) return;
  Gpu& c = characters[id];
  for (Mesh& m : c.meshes) {
    gl->DeleteBuffers(1, &m.vbo);
    gl->DeleteBuffers(1, &m.ibo);
    gl->DeleteVertexArrays(1, &m.vao);
  }
  for (GLuint t : c.textures) gl->DeleteTextures(1, &t);
  c = Gpu{};
}

bool SkinnedMeshes::holds(int id) const {
  return id >= 0 && id < static_cast<int>(characters.size()) && characters[id].live;
}

int SkinnedMeshes::triangle_count(int id) const {
  if (!holds(id)) return 0;
  GLsizei n = 0;
  for (const Mesh& m : characters[id].meshes) n += m.index_count / 3;
  return static_cast<int>(n);
}

// 2. prepare ---------------------------------------------------------------------

void SkinnedMeshes::prepare(std::span<const SkinnedDraw> figures, glm::vec3& lo, glm::vec3& hi) {
  texels.clear();
  figure_rows.assign(figures.size(), 0);
  figure_drawn.assign(figures.size(), false);
  int rows = 0;
  for (size_t i = 0; i < figures.size(); ++i) {
    const SkinnedDraw& f = figures[i];
    if (!holds(f.character)) continue;
    const Gpu& c = characters[f.character];
    // A figure with too few matrices (a motion on another skeleton) is not
    // drawn rather than drawn from whatever the texture held before.
    if (static_cast<int>(f.skinning.size()) < c.joints) continue;
    figure_drawn[i] = true;
    figure_rows[i] = rows;
    rows += c.joints;
    for (int j = 0; j < c.joints; ++j) {
      const glm::mat4& m = f.skinning[j];
      texels.insert(texels.end(), glm::value_ptr(m), glm::value_ptr(m) + 16);
      const glm::vec4& s = c.spheres[j];
      if (s.w <= 0.0f) continue;
      const glm::vec3 centre = glm::vec3(m * glm::vec4(glm::vec3(s), 1.0f));
      const float scale = glm::length(glm::vec3(m[0]));
      lo = glm::min(lo, centre - s.w * scale);
      hi = glm::max(hi, centre + s.w * scale);
    }
  }
  if (rows == 0) return;
  const GlApi& g = *gl;
  g.ActiveTexture(GL_TEXTURE0 + kJointTextureUnit);
  g.BindTexture(GL_TEXTURE_2D, joint_tex);
  g.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
  if (rows > joint_rows) {
    GLint max_size = 0;
    g.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
    if (rows > max_size)
      throw Error("renderer: " + std::to_string(rows) +
                  " joints of skinned characters in one frame; the driver takes " +
                  std::to_string(max_size));
    joint_rows = std::max(rows, std::min(2 * joint_rows, static_cast<int>(max_size)));
    g.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, 4, joint_rows, 0, GL_RGBA, GL_FLOAT, nullptr);
  }
  // A column-major mat4 is its four columns in a row: one texel each.
  g.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 4, rows, GL_RGBA, GL_FLOAT, texels.data());
  g.ActiveTexture(GL_TEXTURE0);
}

// 3. draw ------------------------------------------------------------------------

void SkinnedMeshes::draw_shadow(std::span<const SkinnedDraw> figures,
                                const glm::mat4& light_view_proj) const {
  const GlApi& g = *gl;
  bool any = false;
  for (size_t i = 0; i < figures.size() && i < figure_drawn.size(); ++i)
    any = any || figure_drawn[i];
  if (!any) return;
  g.UseProgram(shadow_prog);
  g.UniformMatrix4fv(loc(g, shadow_prog, "u_view_proj"), 1, GL_FALSE,
                     glm::value_ptr(light_view_proj));
  g.Uniform1i(loc(g, shadow_prog, "u_joint_matrices"), kJointTextureUnit);
  g.ActiveTexture(GL_TEXTURE0 + kJointTextureUnit);
  g.BindTexture(GL_TEXTURE_2D, joint_tex);
  g.ActiveTexture(GL_TEXTURE0);
  for (size_t i = 0; i < figures.size() && i < figure_drawn.size(); ++i) {
    if (!figure_drawn[i]) continue;
    g.Uniform1i(loc(g, shadow_prog, "u_joint_base"), figure_rows[i]);
    for (const Mesh& m : characters[figures[i].character].meshes) {
      g.BindVertexArray(m.vao);
      g.DrawElements(GL_TRIANGLES, m.index_count, GL_UNSIGNED_INT, nullptr);
    }
  }
}

void SkinnedMeshes::draw(std::span<const SkinnedDraw> figures, const SkinnedLighting& light) const {
  const GlApi& g = *gl;
  bool any = false;
  for (size_t i = 0; i < figures.size() && i < figure_drawn.size(); ++i)
    any = any || figure_drawn[i];
  if (!any) return;
  const GLuint p = prog;
  g.UseProgram(p);
  g.UniformMatrix4fv(loc(g, p, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(light.view_proj));
  g.Uniform3f(loc(g, p, "u_eye"), light.eye.x, light.eye.y, light.eye.z);
  g.Uniform3f(loc(g, p, "u_key_dir"), light.key_dir.x, light.key_dir.y, light.key_dir.z);
  g.UniformMatrix4fv(loc(g, p, "u_light_view_proj"), 1, GL_FALSE,
                     glm::value_ptr(light.light_view_proj));
  g.Uniform1i(loc(g, p, "u_shadow_map"), 0);
  g.Uniform1f(loc(g, p, "u_shadow_bias"), light.shadow_bias);
  g.Uniform1f(loc(g, p, "u_normal_offset"), light.normal_offset);
  g.Uniform1f(loc(g, p, "u_shadows"), light.shadows ? 1.0f : 0.0f);
  g.Uniform1i(loc(g, p, "u_base_texture"), kBaseTextureUnit);
  g.Uniform1i(loc(g, p, "u_joint_matrices"), kJointTextureUnit);
  const GLint base_color = loc(g, p, "u_base_color"), has_texture = loc(g, p, "u_has_texture");
  const GLint joint_base = loc(g, p, "u_joint_base");
  g.ActiveTexture(GL_TEXTURE0 + kJointTextureUnit);
  g.BindTexture(GL_TEXTURE_2D, joint_tex);
  g.CullFace(GL_BACK);
  for (size_t i = 0; i < figures.size() && i < figure_drawn.size(); ++i) {
    if (!figure_drawn[i]) continue;
    const SkinnedDraw& f = figures[i];
    const Gpu& c = characters[f.character];
    g.Uniform1i(joint_base, figure_rows[i]);
    for (const Mesh& m : c.meshes) {
      const Material mat = m.material >= 0 ? c.materials[m.material] : Material{};
      const glm::vec3 colour = mat.base_color * f.tint;
      g.Uniform3f(base_color, colour.r, colour.g, colour.b);
      g.Uniform1f(has_texture, mat.texture >= 0 ? 1.0f : 0.0f);
      g.ActiveTexture(GL_TEXTURE0 + kBaseTextureUnit);
      g.BindTexture(GL_TEXTURE_2D, mat.texture >= 0 ? c.textures[mat.texture] : white_tex);
      // Back faces of a closed, single-sided mesh are never seen: culling
      // them halves the triangles llvmpipe sets up.
      if (mat.double_sided)
        g.Disable(GL_CULL_FACE);
      else
        g.Enable(GL_CULL_FACE);
      g.BindVertexArray(m.vao);
      g.DrawElements(GL_TRIANGLES, m.index_count, GL_UNSIGNED_INT, nullptr);
    }
  }
  g.Disable(GL_CULL_FACE);
  g.ActiveTexture(GL_TEXTURE0 + kBaseTextureUnit);
  g.BindTexture(GL_TEXTURE_2D, 0);
  g.ActiveTexture(GL_TEXTURE0);
  g.BindTexture(GL_TEXTURE_2D, light.shadow_map);
}

}  // namespace saae
