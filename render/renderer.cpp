// render/renderer.cpp: the frame, pass by pass.
//
//   1. instances: every bone and joint of every figure -> one capsule each;
//      the skinned characters' matrices into their joint texture
//      (render/skin/skinned_meshes.h)
//   2. high only, shadow pass: skinned meshes and capsules into the key
//      light's depth map (orthographic, fitted around the figures of this
//      frame)
//   3. main pass, front to back so hidden pixels are not shaded: skinned
//      meshes, capsules, the skeleton overlays (seen through the meshes),
//      ground, trails, then the sky gradient. The ground is
//        high: one quad with the grid, shadow map and contact occlusion
//              computed per pixel (ground.frag.glsl);
//        fast: a tessellated floor and grid lines lit per vertex, then blob
//              shadows into alpha (MIN blending) and one multiply pass over
//              their rectangle (draw_fast_ground).
//   4. offscreen only: MSAA resolve into the colour texture
#include "render/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/character/character.h"
#include "render/gl/shader.h"
#include "render/skin/skinned_meshes.h"

namespace saae {

namespace {

struct CapsuleInstance {
  float start[3];
  float end[3];
  float color_radius[4];
};

// A unit sphere split at the equator (see capsule.vert.glsl): per vertex a
// direction and the hemisphere flag, plus triangle indices.
// kStacks rings per hemisphere (pole excluded), kSegments around the bone.
void capsule_mesh(int kStacks, int kSegments, std::vector<float>& vertices,
                  std::vector<unsigned short>& indices) {
  const int kRings = 2 * kStacks + 2;
  constexpr float kPi = 3.14159265358979f;
  for (int k = 0; k < kRings; ++k) {
    const bool upper = k > kStacks;
    const float lat = upper ? 0.5f * kPi * float(k - kStacks - 1) / kStacks
                            : -0.5f * kPi + 0.5f * kPi * float(k) / kStacks;
    for (int s = 0; s < kSegments; ++s) {
      const float lon = 2.0f * kPi * float(s) / kSegments;
      vertices.insert(vertices.end(), {std::cos(lat) * std::cos(lon), std::sin(lat),
                                       std::cos(lat) * std::sin(lon), upper ? 1.0f : 0.0f});
    }
  }
  for (int k = 0; k + 1 < kRings; ++k)
    for (int s = 0; s < kSegments; ++s) {
      const auto a = static_cast<unsigned short>(k * kSegments + s);
      const auto b = static_cast<unsigned short>(k * kSegments + (s + 1) % kSegments);
      const auto c = static_cast<unsigned short>(a + kSegments);
      const auto d = static_cast<unsigned short>(b + kSegments);
      indices.insert(indices.end(), {a, c, b, b, c, d});
    }
}

// Capsule meshes from coarse to fine; high quality always uses the finest,
// fast picks by the capsules' radius on screen.
struct CapsuleDetail {
  int stacks, segments;
  float max_radius_px;  // the finest mesh needed for capsules up to this radius
};
constexpr std::array<CapsuleDetail, 3> kCapsuleDetails{
    {{2, 8, 4.0f}, {4, 12, 12.0f}, {6, 18, 1e30f}}};

struct CapsuleMesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei index_count = 0;
};

struct BlobInstance {
  float segment[4];  // x0, z0, x1, z1
  float radius_strength[2];
};

// The fast floor: a (kFloorCells + 1)^2 grid of vertices over [-1, 1]^2,
// each (x, 0, z, 0); fine enough that the per-vertex radial fade is smooth.
constexpr int kFloorCells = 48;
// Bands of the fast sky.
constexpr int kSkyRows = 16;

glm::vec3 tint(const glm::vec3& c, float towards_white) {
  return glm::mix(c, glm::vec3(1.0f), towards_white);
}

// A skinned body is thicker than its skeleton's capsules: its soft shadows
// on the fast ground and its contact shadows are this much wider.
constexpr float kSkinnedShadowScale = 2.0f;
// The skeleton overlay's capsules are thinner than a figure's, so that the
// mesh around them still reads.
constexpr float kOverlayRadiusScale = 0.6f;

// What casts the soft shadows and the contact shadows: every figure, and the
// skeleton of every skinned one, each with the factor its radius takes.
struct ShadowCaster {
  const Figure* figure;
  float radius_scale;
};

std::vector<ShadowCaster> shadow_casters(const Scene& scene) {
  std::vector<ShadowCaster> out;
  for (const Figure& f : scene.figures) out.push_back({&f, 1.0f});
  for (const SkinnedFigure& f : scene.skinned) out.push_back({&f.skeleton, kSkinnedShadowScale});
  return out;
}

// Uploads a static mesh of (x, y, z, w) vertices, attributes 0 (xyz) and
// 1 (w), and its triangle indices into a new vertex array, which it leaves
// bound so the caller can add per-instance attributes.
template <typename Index>
void upload_static_mesh(const GlApi& gl, const std::vector<float>& vertices,
                        const std::vector<Index>& indices, GLuint& vao, GLuint& vbo, GLuint& ibo) {
  gl.GenVertexArrays(1, &vao);
  gl.BindVertexArray(vao);
  gl.GenBuffers(1, &vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
                vertices.data(), GL_STATIC_DRAW);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                         reinterpret_cast<const void*>(3 * sizeof(float)));
  gl.GenBuffers(1, &ibo);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(Index)),
                indices.data(), GL_STATIC_DRAW);
}

}  // namespace

struct Renderer::Resources {
  const GlApi* gl = nullptr;
  RendererOptions options;
  GLuint capsule_prog = 0, shadow_prog = 0, ground_prog = 0, sky_prog = 0, line_prog = 0;
  GLuint flat_prog = 0, sky_fast_prog = 0, blob_prog = 0, darken_prog = 0;
  std::array<CapsuleMesh, kCapsuleDetails.size()> capsules;
  GLuint instance_vbo = 0;
  GLuint empty_vao = 0;
  // Fast ground: the floor mesh (static), grid lines and blob instances
  // (rebuilt every frame).
  GLuint floor_vao = 0, floor_vbo = 0, floor_ibo = 0;
  GLsizei floor_index_count = 0;
  GLuint grid_vao = 0, grid_vbo = 0;
  GLuint blob_vao = 0, blob_vbo = 0;
  std::vector<float> grid_vertices;
  std::vector<BlobInstance> blobs;
  GLuint line_vao = 0, line_vbo = 0;
  GLuint shadow_fbo = 0, shadow_tex = 0;
  std::unique_ptr<SkinnedMeshes> skinned;
  std::vector<SkinnedDraw> skinned_draws;  // this frame's, views of scene.skinned
  // Offscreen target: MSAA colour + depth, resolved into `color_tex`.
  int off_w = 0, off_h = 0, off_samples = 0;
  GLuint msaa_fbo = 0, msaa_color_rb = 0, msaa_depth_rb = 0;
  GLuint resolve_fbo = 0, color_tex = 0, resolve_depth_rb = 0;
  // Scratch buffers reused from frame to frame.
  std::vector<CapsuleInstance> instances, overlay_instances;
  std::vector<float> line_points;

  GLint loc(GLuint prog, const char* name) const { return gl->GetUniformLocation(prog, name); }

  void draw_fast_ground(const Scene& scene, const Camera& camera, const glm::mat4& view_proj,
                        const glm::vec3& eye, const glm::vec3& key_dir, float focal_px,
                        bool shadows);

  void destroy_offscreen() {
    gl->DeleteFramebuffers(1, &msaa_fbo);
    gl->DeleteRenderbuffers(1, &msaa_color_rb);
    gl->DeleteRenderbuffers(1, &msaa_depth_rb);
    gl->DeleteFramebuffers(1, &resolve_fbo);
    gl->DeleteTextures(1, &color_tex);
    gl->DeleteRenderbuffers(1, &resolve_depth_rb);
    msaa_fbo = msaa_color_rb = msaa_depth_rb = resolve_fbo = color_tex = resolve_depth_rb = 0;
    off_w = off_h = 0;
  }

  void ensure_offscreen(int w, int h) {
    if (w == off_w && h == off_h) return;
    destroy_offscreen();
    GLint max_samples = 0;
    gl->GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    off_samples = std::min(options.msaa_samples, static_cast<int>(max_samples));
    gl->GenTextures(1, &color_tex);
    gl->BindTexture(GL_TEXTURE_2D, color_tex);
    gl->TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl->GenFramebuffers(1, &resolve_fbo);
    gl->BindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
    gl->FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_tex, 0);
    if (off_samples <= 1) {
      // Without MSAA the resolve target is drawn into directly and needs depth.
      gl->GenRenderbuffers(1, &resolve_depth_rb);
      gl->BindRenderbuffer(GL_RENDERBUFFER, resolve_depth_rb);
      gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_DEPTH_COMPONENT24, w, h);
      gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                  resolve_depth_rb);
    }
    if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw Error("renderer: the offscreen framebuffer is incomplete");
    if (off_samples > 1) {
      gl->GenRenderbuffers(1, &msaa_color_rb);
      gl->BindRenderbuffer(GL_RENDERBUFFER, msaa_color_rb);
      gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, off_samples, GL_RGBA8, w, h);
      gl->GenRenderbuffers(1, &msaa_depth_rb);
      gl->BindRenderbuffer(GL_RENDERBUFFER, msaa_depth_rb);
      gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, off_samples, GL_DEPTH_COMPONENT24, w, h);
      gl->GenFramebuffers(1, &msaa_fbo);
      gl->BindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
      gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                  msaa_color_rb);
      gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                  msaa_depth_rb);
      if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Error("renderer: the MSAA framebuffer is incomplete");
    }
    gl->BindFramebuffer(GL_FRAMEBUFFER, 0);
    check_gl(*gl, "renderer: creating the offscreen target");
    off_w = w;
    off_h = h;
  }
};

// The fast ground (see the top of the file): floor, grid lines, then the
// blob shadows of every bone and joint along the key light and contact
// spots under the low joints, into alpha with MIN blending, and the pass
// that multiplies the colour by that alpha over the shadows' rectangle.
void Renderer::Resources::draw_fast_ground(const Scene& scene, const Camera& camera,
                                           const glm::mat4& view_proj, const glm::vec3& eye,
                                           const glm::vec3& key_dir, float focal_px, bool shadows) {
  Resources& r = *this;
  const GlApi& gl = *r.gl;
  const float g = scene.ground_y;
  const glm::vec3 gc(camera.target.x, g, camera.target.z);
  const float extent = camera.distance * 8.0f, fade = camera.distance * 3.5f;
  const float spacing = std::max(scene.grid_spacing, 1e-9f);
  // Lines fade out where their cells shrink below about 4 pixels, as the
  // per-pixel grid's did.
  const glm::vec2 line_fade(spacing * focal_px / 4.0f, 5.0f * spacing * focal_px / 4.0f);
  const float lift = 0.002f * camera.distance;
  const GLuint p = r.flat_prog;
  gl.UseProgram(p);
  gl.UniformMatrix4fv(r.loc(p, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
  gl.Uniform3f(r.loc(p, "u_center"), gc.x, gc.y, gc.z);
  gl.Uniform1f(r.loc(p, "u_fade"), fade);
  gl.Uniform3f(r.loc(p, "u_eye"), eye.x, eye.y, eye.z);
  gl.Uniform2f(r.loc(p, "u_line_fade"), line_fade.x, line_fade.y);
  gl.Uniform1f(r.loc(p, "u_lift"), lift);
  gl.Uniform3f(r.loc(p, "u_key_dir"), key_dir.x, key_dir.y, key_dir.z);
  gl.Uniform3f(r.loc(p, "u_offset"), gc.x, gc.y, gc.z);
  gl.Uniform1f(r.loc(p, "u_scale"), extent);
  gl.BindVertexArray(r.floor_vao);
  gl.DrawElements(GL_TRIANGLES, r.floor_index_count, GL_UNSIGNED_INT, nullptr);

  // Grid lines within the fade, and only as far as they are visible, in
  // pieces short enough for the per-vertex fade; minor lines (type 1) and
  // every fifth, major (type 2).
  r.grid_vertices.clear();
  const float piece = fade / 12.0f;
  for (int major = 0; major < 2; ++major) {
    const float step = major ? 5.0f * spacing : spacing;
    const float reach = std::min(fade, (major ? line_fade.y : line_fade.x) + camera.distance);
    const long first_x = std::lround(std::ceil((gc.x - reach) / step)),
               last_x = std::lround(std::floor((gc.x + reach) / step));
    const long first_z = std::lround(std::ceil((gc.z - reach) / step)),
               last_z = std::lround(std::floor((gc.z + reach) / step));
    if (last_x - first_x > 400 || last_z - first_z > 400) continue;  // too dense to see anyway
    const int pieces = std::max(1, static_cast<int>(std::ceil(2.0f * reach / piece)));
    const float type = major ? 2.0f : 1.0f;
    auto line = [&](glm::vec2 a, glm::vec2 b) {
      for (int k = 0; k < pieces; ++k) {
        const glm::vec2 u = glm::mix(a, b, float(k) / pieces),
                        v = glm::mix(a, b, float(k + 1) / pieces);
        r.grid_vertices.insert(r.grid_vertices.end(), {u.x, g, u.y, type, v.x, g, v.y, type});
      }
    };
    for (long i = first_x; i <= last_x; ++i) {
      if (!major && i % 5 == 0) continue;  // drawn as a major line
      const float x = float(i) * step;
      line({x, gc.z - reach}, {x, gc.z + reach});
    }
    for (long i = first_z; i <= last_z; ++i) {
      if (!major && i % 5 == 0) continue;
      const float z = float(i) * step;
      line({gc.x - reach, z}, {gc.x + reach, z});
    }
  }
  if (!r.grid_vertices.empty()) {
    gl.Uniform3f(r.loc(p, "u_offset"), 0.0f, 0.0f, 0.0f);
    gl.Uniform1f(r.loc(p, "u_scale"), 1.0f);
    gl.BindVertexArray(r.grid_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, r.grid_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(r.grid_vertices.size() * sizeof(float)),
                  r.grid_vertices.data(), GL_STREAM_DRAW);
    gl.DrawArrays(GL_LINES, 0, static_cast<GLsizei>(r.grid_vertices.size() / 4));
  }
  if (!shadows) return;

  // Blob shadows. The key light's: each bone and joint projected onto the
  // floor along the light, as wide as it is and a little softer the higher
  // it is. Contact spots: under each joint near the floor, darker and
  // tighter the closer it gets, so a planted foot reads as planted.
  r.blobs.clear();
  const float ky = std::max(key_dir.y, 0.05f);
  auto on_ground = [&](const glm::vec3& q) {
    const float h = std::max(q.y - g, 0.0f);
    return glm::vec2(q.x - key_dir.x * h / ky, q.z - key_dir.z * h / ky);
  };
  constexpr float kKeyShadow = 0.4f, kContact = 0.55f;
  for (const ShadowCaster& caster : shadow_casters(scene)) {
    const Figure& f = *caster.figure;
    const float radius = caster.radius_scale * std::max(scene.bone_radius, 1e-9f);
    for (const Bone& b : f.bones) {
      const glm::vec2 a = on_ground(b.start), c = on_ground(b.end);
      const float h = 0.5f * (std::max(b.start.y - g, 0.0f) + std::max(b.end.y - g, 0.0f));
      r.blobs.push_back({{a.x, a.y, c.x, c.y}, {1.4f * radius + 0.04f * h, kKeyShadow}});
    }
    for (const glm::vec3& j : f.joints) {
      const glm::vec2 a = on_ground(j);
      const float h = std::max(j.y - g, 0.0f);
      r.blobs.push_back({{a.x, a.y, a.x, a.y},
                         {1.4f * radius * scene.joint_radius_scale + 0.04f * h, kKeyShadow}});
      const float near = 1.0f - h / (12.0f * radius);
      if (near > 0.0f)
        r.blobs.push_back(
            {{j.x, j.z, j.x, j.z}, {2.6f * radius + 0.4f * h, kContact * near * near}});
    }
  }
  if (r.blobs.empty()) return;
  // The rectangle has a margin: the blobs are drawn lifted, so they project
  // a little apart from their footprint on the floor.
  glm::vec2 lo(1e30f), hi(-1e30f);
  for (const BlobInstance& b : r.blobs) {
    const float rad = b.radius_strength[0];
    lo = glm::min(
        lo, glm::min(glm::vec2(b.segment[0], b.segment[1]), glm::vec2(b.segment[2], b.segment[3])) -
                rad);
    hi = glm::max(
        hi, glm::max(glm::vec2(b.segment[0], b.segment[1]), glm::vec2(b.segment[2], b.segment[3])) +
                rad);
  }
  gl.BindVertexArray(r.blob_vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, r.blob_vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(r.blobs.size() * sizeof(BlobInstance)),
                r.blobs.data(), GL_STREAM_DRAW);
  gl.UseProgram(r.blob_prog);
  gl.UniformMatrix4fv(r.loc(r.blob_prog, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
  // Above the grid lines, so that lines in the shadow are shadowed too.
  gl.Uniform1f(r.loc(r.blob_prog, "u_ground_y"), g + 2.0f * lift);
  gl.DepthMask(GL_FALSE);
  gl.Enable(GL_BLEND);
  gl.BlendEquation(GL_MIN);
  gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
  gl.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(r.blobs.size()));
  // colour *= destination alpha; alpha = 1 again. The figures wrote alpha 1
  // and no blob passed the depth test over them, so they are unchanged.
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl.BlendEquation(GL_FUNC_ADD);
  gl.BlendFuncSeparate(GL_ZERO, GL_DST_ALPHA, GL_ONE, GL_ZERO);
  gl.Disable(GL_DEPTH_TEST);
  gl.UseProgram(r.darken_prog);
  gl.UniformMatrix4fv(r.loc(r.darken_prog, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
  gl.Uniform1f(r.loc(r.darken_prog, "u_ground_y"), g);
  const float margin = 0.05f * camera.distance;
  const std::array<float, 4> rect{lo.x - margin, lo.y - margin, hi.x + margin, hi.y + margin};
  gl.Uniform4fv(r.loc(r.darken_prog, "u_rect"), 1, rect.data());
  gl.BindVertexArray(r.empty_vao);
  gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  gl.Enable(GL_DEPTH_TEST);
  gl.Disable(GL_BLEND);
  gl.BlendFunc(GL_ONE, GL_ZERO);
  gl.DepthMask(GL_TRUE);
}

RendererOptions renderer_options(RenderQuality quality) {
  RendererOptions o;
  o.quality = quality;
  if (quality == RenderQuality::fast) {
    o.msaa_samples = 1;
    o.shadow_map_size = 64;
  }
  return o;
}

const char* render_quality_name(RenderQuality quality) {
  return quality == RenderQuality::fast ? "fast" : "high";
}

RenderQuality parse_render_quality(const std::string& name) {
  if (name == "high") return RenderQuality::high;
  if (name == "fast") return RenderQuality::fast;
  throw Error("render quality '" + name + "': expected fast or high");
}

Renderer::Renderer(GlContext& context, const RendererOptions& options)
    : context_(context), res_(std::make_unique<Resources>()) {
  Resources& r = *res_;
  r.gl = &context.gl();
  r.options = options;
  r.options.shadow_map_size = std::clamp(options.shadow_map_size, 64, 8192);
  // Fast quality never renders the shadow map; the capsule shader still
  // needs a texture bound to its sampler, so keep the smallest one.
  if (options.quality == RenderQuality::fast) r.options.shadow_map_size = 64;
  const GlApi& gl = *r.gl;
  r.capsule_prog = build_program(gl, "capsule.vert.glsl", "capsule.frag.glsl");
  r.shadow_prog = build_program(gl, "capsule.vert.glsl", "shadow.frag.glsl");
  r.ground_prog = build_program(gl, "ground.vert.glsl", "ground.frag.glsl");
  r.sky_prog = build_program(gl, "sky.vert.glsl", "sky.frag.glsl");
  r.line_prog = build_program(gl, "line.vert.glsl", "line.frag.glsl");
  r.flat_prog = build_program(gl, "flat.vert.glsl", "flat.frag.glsl");
  r.sky_fast_prog = build_program(gl, "sky_fast.vert.glsl", "flat.frag.glsl");
  r.blob_prog = build_program(gl, "blob.vert.glsl", "blob.frag.glsl");
  r.darken_prog = build_program(gl, "darken.vert.glsl", "darken.frag.glsl");
  r.skinned = std::make_unique<SkinnedMeshes>(gl);

  gl.GenBuffers(1, &r.instance_vbo);
  for (size_t d = 0; d < kCapsuleDetails.size(); ++d) {
    std::vector<float> vertices;
    std::vector<unsigned short> indices;
    capsule_mesh(kCapsuleDetails[d].stacks, kCapsuleDetails[d].segments, vertices, indices);
    CapsuleMesh& m = r.capsules[d];
    m.index_count = static_cast<GLsizei>(indices.size());
    upload_static_mesh(gl, vertices, indices, m.vao, m.vbo, m.ibo);
    gl.BindBuffer(GL_ARRAY_BUFFER, r.instance_vbo);
    const GLsizei stride = sizeof(CapsuleInstance);
    const std::array<std::pair<GLint, size_t>, 3> attrs{
        {{3, offsetof(CapsuleInstance, start)},
         {3, offsetof(CapsuleInstance, end)},
         {4, offsetof(CapsuleInstance, color_radius)}}};
    for (GLuint i = 0; i < attrs.size(); ++i) {
      gl.EnableVertexAttribArray(2 + i);
      gl.VertexAttribPointer(2 + i, attrs[i].first, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<const void*>(attrs[i].second));
      gl.VertexAttribDivisor(2 + i, 1);
    }
  }

  // The fast floor, fast grid lines and blob shadows.
  {
    std::vector<float> vertices;
    std::vector<unsigned int> indices;
    const int n = kFloorCells + 1;
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < n; ++i)
        vertices.insert(vertices.end(), {2.0f * float(i) / kFloorCells - 1.0f, 0.0f,
                                         2.0f * float(k) / kFloorCells - 1.0f, 0.0f});
    for (int k = 0; k < kFloorCells; ++k)
      for (int i = 0; i < kFloorCells; ++i) {
        const auto a = static_cast<unsigned int>(k * n + i);
        indices.insert(indices.end(), {a, a + 1, a + n, a + 1, a + n + 1, a + n});
      }
    r.floor_index_count = static_cast<GLsizei>(indices.size());
    upload_static_mesh(gl, vertices, indices, r.floor_vao, r.floor_vbo, r.floor_ibo);

    gl.GenVertexArrays(1, &r.grid_vao);
    gl.BindVertexArray(r.grid_vao);
    gl.GenBuffers(1, &r.grid_vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, r.grid_vbo);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                           reinterpret_cast<const void*>(3 * sizeof(float)));

    gl.GenVertexArrays(1, &r.blob_vao);
    gl.BindVertexArray(r.blob_vao);
    gl.GenBuffers(1, &r.blob_vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, r.blob_vbo);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, sizeof(BlobInstance), nullptr);
    gl.VertexAttribDivisor(0, 1);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(BlobInstance),
                           reinterpret_cast<const void*>(offsetof(BlobInstance, radius_strength)));
    gl.VertexAttribDivisor(1, 1);
  }

  gl.GenVertexArrays(1, &r.empty_vao);
  gl.GenVertexArrays(1, &r.line_vao);
  gl.BindVertexArray(r.line_vao);
  gl.GenBuffers(1, &r.line_vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, r.line_vbo);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  gl.BindVertexArray(0);

  // The shadow map: depth compared in the sampler (hardware 2x2 PCF), and
  // anything outside it counts as lit.
  const int sm = r.options.shadow_map_size;
  gl.GenTextures(1, &r.shadow_tex);
  gl.BindTexture(GL_TEXTURE_2D, r.shadow_tex);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, sm, sm, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
                nullptr);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
  const float border[4] = {1, 1, 1, 1};
  gl.TexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  gl.GenFramebuffers(1, &r.shadow_fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, r.shadow_fbo);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, r.shadow_tex, 0);
  gl.DrawBuffer(GL_NONE);
  gl.ReadBuffer(GL_NONE);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("renderer: the shadow-map framebuffer is incomplete");
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl(gl, "renderer: creating GL resources");
}

Renderer::~Renderer() {
  Resources& r = *res_;
  const GlApi& gl = *r.gl;
  r.destroy_offscreen();
  r.skinned.reset();
  for (GLuint p : {r.capsule_prog, r.shadow_prog, r.ground_prog, r.sky_prog, r.line_prog,
                   r.flat_prog, r.sky_fast_prog, r.blob_prog, r.darken_prog})
    gl.DeleteProgram(p);
  for (const CapsuleMesh& m : r.capsules) {
    gl.DeleteBuffers(1, &m.vbo);
    gl.DeleteBuffers(1, &m.ibo);
    gl.DeleteVertexArrays(1, &m.vao);
  }
  for (GLuint b : {r.instance_vbo, r.line_vbo, r.floor_vbo, r.floor_ibo, r.grid_vbo, r.blob_vbo})
    gl.DeleteBuffers(1, &b);
  for (GLuint v : {r.empty_vao, r.line_vao, r.floor_vao, r.grid_vao, r.blob_vao})
    gl.DeleteVertexArrays(1, &v);
  gl.DeleteFramebuffers(1, &r.shadow_fbo);
  gl.DeleteTextures(1, &r.shadow_tex);
}

void Renderer::draw(const Scene& scene, const Camera& camera, const Viewport& target) {
  Resources& r = *res_;
  const GlApi& gl = *r.gl;
  if (target.width <= 0 || target.height <= 0) return;
  const float aspect = float(target.width) / float(target.height);
  const float radius = std::max(scene.bone_radius, 1e-9f);

  // 1. Instances, and the bounding sphere of everything that casts a shadow.
  r.instances.clear();
  glm::vec3 lo(1e30f), hi(-1e30f);
  auto add = [&](const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, float rad) {
    r.instances.push_back({{a.x, a.y, a.z}, {b.x, b.y, b.z}, {c.r, c.g, c.b, rad}});
    lo = glm::min(lo, glm::min(a, b) - rad);
    hi = glm::max(hi, glm::max(a, b) + rad);
  };
  for (const Figure& f : scene.figures) {
    for (const Bone& b : f.bones) add(b.start, b.end, f.color, radius);
    const glm::vec3 jc = tint(f.color, 0.22f);
    for (const glm::vec3& j : f.joints) add(j, j, jc, radius * scene.joint_radius_scale);
  }
  const GLsizei instance_count = static_cast<GLsizei>(r.instances.size());
  if (instance_count > 0) {
    gl.BindBuffer(GL_ARRAY_BUFFER, r.instance_vbo);
    gl.BufferData(GL_ARRAY_BUFFER,
                  static_cast<GLsizeiptr>(r.instances.size() * sizeof(CapsuleInstance)),
                  r.instances.data(), GL_STREAM_DRAW);
  }
  // The skinned characters: their matrices uploaded, their bounds added to
  // what casts a shadow; and the capsules of the overlays, drawn later.
  r.skinned_draws.clear();
  for (const SkinnedFigure& f : scene.skinned)
    r.skinned_draws.push_back({f.character, f.skinning, f.tint});
  r.skinned->prepare(r.skinned_draws, lo, hi);
  r.overlay_instances.clear();
  for (const SkinnedFigure& f : scene.skinned) {
    if (!f.overlay) continue;
    const float rad = kOverlayRadiusScale * radius;
    const glm::vec3 jc = tint(f.skeleton.color, 0.22f);
    for (const Bone& b : f.skeleton.bones)
      r.overlay_instances.push_back(
          {{b.start.x, b.start.y, b.start.z},
           {b.end.x, b.end.y, b.end.z},
           {f.skeleton.color.r, f.skeleton.color.g, f.skeleton.color.b, rad}});
    for (const glm::vec3& j : f.skeleton.joints)
      r.overlay_instances.push_back(
          {{j.x, j.y, j.z}, {j.x, j.y, j.z}, {jc.r, jc.g, jc.b, rad * scene.joint_radius_scale}});
  }
  const bool casters = lo.x <= hi.x;  // something (capsules or a mesh) is drawn

  // The key light comes from over the viewer's shoulder (40 degrees to the
  // side, 55 up), so the lit side faces the camera and the shadow falls
  // beside the character, where it can be seen on the ground.
  const float az = glm::radians(camera.yaw_deg + 40.0f), el = glm::radians(55.0f);
  const glm::vec3 key_dir(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  const glm::vec3 centre = casters ? 0.5f * (lo + hi) : camera.target;
  const float sphere = casters ? std::max(0.5f * glm::length(hi - lo), radius) : radius;
  const float height_above_ground = std::max(centre.y - scene.ground_y, 0.0f);
  const float light_far = 3.0f * sphere + height_above_ground / std::sin(el) + sphere;
  const glm::mat4 light_view =
      glm::lookAt(centre + key_dir * (2.0f * sphere), centre, glm::vec3(0, 1, 0));
  const glm::mat4 light_proj = glm::ortho(-sphere, sphere, -sphere, sphere, 0.0f, light_far);
  const glm::mat4 light_vp = light_proj * light_view;
  const bool fast = r.options.quality == RenderQuality::fast;
  const bool shadows = scene.shadows && casters && !fast;
  // Fast: the coarsest capsule mesh that stays round at the capsules' size
  // on screen (the figure's distance from the eye sets it, the radius at
  // the camera's target standing for all of them).
  const float focal_px =
      0.5f * float(target.height) / std::tan(0.5f * glm::radians(camera.fov_y_deg));
  const float radius_px =
      scene.joint_radius_scale * radius * focal_px / std::max(camera.distance, 1e-9f);
  size_t detail = kCapsuleDetails.size() - 1;
  if (fast)
    for (size_t d = 0; d < kCapsuleDetails.size(); ++d)
      if (radius_px <= kCapsuleDetails[d].max_radius_px) {
        detail = d;
        break;
      }
  const CapsuleMesh& mesh = r.capsules[detail];
  const float shadow_bias = 0.1f * radius / light_far;

  gl.Disable(GL_CULL_FACE);
  gl.Disable(GL_BLEND);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.DepthMask(GL_TRUE);

  // 2. Shadow pass.
  if (shadows) {
    gl.BindFramebuffer(GL_FRAMEBUFFER, r.shadow_fbo);
    gl.Disable(GL_SCISSOR_TEST);
    gl.Viewport(0, 0, r.options.shadow_map_size, r.options.shadow_map_size);
    gl.ClearDepth(1.0);
    gl.Clear(GL_DEPTH_BUFFER_BIT);
    gl.Enable(GL_POLYGON_OFFSET_FILL);
    gl.PolygonOffset(1.5f, 2.0f);
    r.skinned->draw_shadow(r.skinned_draws, light_vp);
    if (instance_count > 0) {
      gl.UseProgram(r.shadow_prog);
      gl.UniformMatrix4fv(r.loc(r.shadow_prog, "u_view_proj"), 1, GL_FALSE,
                          glm::value_ptr(light_vp));
      gl.BindVertexArray(mesh.vao);
      gl.DrawElementsInstanced(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_SHORT, nullptr,
                               instance_count);
    }
    gl.Disable(GL_POLYGON_OFFSET_FILL);
  }

  // 3. Main pass, confined to the target's viewport.
  gl.BindFramebuffer(GL_FRAMEBUFFER, target.framebuffer);
  gl.Viewport(target.x, target.y, target.width, target.height);
  gl.Enable(GL_SCISSOR_TEST);
  gl.Scissor(target.x, target.y, target.width, target.height);
  gl.Clear(GL_DEPTH_BUFFER_BIT);
  const glm::mat4 view = view_matrix(camera);
  const glm::mat4 proj = projection_matrix(camera, aspect);
  const glm::mat4 view_proj = proj * view;
  const glm::vec3 eye = eye_position(camera);
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, r.shadow_tex);

  SkinnedLighting lighting;
  lighting.view_proj = view_proj;
  lighting.light_view_proj = light_vp;
  lighting.eye = eye;
  lighting.key_dir = key_dir;
  lighting.shadow_bias = shadow_bias;
  lighting.normal_offset = 0.4f * radius;
  lighting.shadows = shadows;
  lighting.shadow_map = r.shadow_tex;
  r.skinned->draw(r.skinned_draws, lighting);

  auto draw_capsules = [&](GLsizei count, bool shadowed) {
    const GLuint p = r.capsule_prog;
    gl.UseProgram(p);
    gl.UniformMatrix4fv(r.loc(p, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
    gl.Uniform3f(r.loc(p, "u_eye"), eye.x, eye.y, eye.z);
    gl.Uniform3f(r.loc(p, "u_key_dir"), key_dir.x, key_dir.y, key_dir.z);
    gl.UniformMatrix4fv(r.loc(p, "u_light_view_proj"), 1, GL_FALSE, glm::value_ptr(light_vp));
    gl.Uniform1i(r.loc(p, "u_shadow_map"), 0);
    gl.Uniform1f(r.loc(p, "u_shadow_bias"), shadow_bias);
    gl.Uniform1f(r.loc(p, "u_normal_offset"), 0.4f * radius);
    gl.Uniform1f(r.loc(p, "u_shadows"), shadowed ? 1.0f : 0.0f);
    gl.BindVertexArray(mesh.vao);
    gl.DrawElementsInstanced(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_SHORT, nullptr, count);
  };
  if (instance_count > 0) draw_capsules(instance_count, shadows);
  if (!r.overlay_instances.empty()) {
    // The overlays are seen through the meshes: squeezed into the front of
    // the depth range they win against everything else and still hide
    // their own far side. Inside the mesh they are in its shadow, so they
    // are lit as if unshadowed, to read as clearly as capsules do.
    gl.BindBuffer(GL_ARRAY_BUFFER, r.instance_vbo);
    gl.BufferData(GL_ARRAY_BUFFER,
                  static_cast<GLsizeiptr>(r.overlay_instances.size() * sizeof(CapsuleInstance)),
                  r.overlay_instances.data(), GL_STREAM_DRAW);
    gl.DepthRange(0.0, 0.01);
    draw_capsules(static_cast<GLsizei>(r.overlay_instances.size()), false);
    gl.DepthRange(0.0, 1.0);
  }

  if (scene.ground && fast) {
    r.draw_fast_ground(scene, camera, view_proj, eye, key_dir, focal_px, casters && scene.shadows);
  } else if (scene.ground) {
    // Contact shadows from the joints nearest the floor, lowest first.
    std::vector<glm::vec4> contacts;
    for (const ShadowCaster& caster : shadow_casters(scene)) {
      const float rad = caster.radius_scale * radius;
      for (const glm::vec3& j : caster.figure->joints)
        if (j.y - scene.ground_y < 12.0f * rad) contacts.emplace_back(j, 2.2f * rad);
    }
    std::sort(contacts.begin(), contacts.end(),
              [](const glm::vec4& a, const glm::vec4& b) { return a.y < b.y; });
    if (contacts.size() > static_cast<size_t>(kMaxContactSpheres))
      contacts.resize(kMaxContactSpheres);
    const GLuint p = r.ground_prog;
    gl.UseProgram(p);
    const glm::vec3 gc(camera.target.x, scene.ground_y, camera.target.z);
    gl.UniformMatrix4fv(r.loc(p, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
    gl.Uniform3f(r.loc(p, "u_center"), gc.x, gc.y, gc.z);
    gl.Uniform1f(r.loc(p, "u_extent"), camera.distance * 8.0f);
    gl.Uniform1f(r.loc(p, "u_fade"), camera.distance * 3.5f);
    gl.Uniform1f(r.loc(p, "u_grid"), std::max(scene.grid_spacing, 1e-9f));
    gl.Uniform3f(r.loc(p, "u_key_dir"), key_dir.x, key_dir.y, key_dir.z);
    gl.UniformMatrix4fv(r.loc(p, "u_light_view_proj"), 1, GL_FALSE, glm::value_ptr(light_vp));
    gl.Uniform1i(r.loc(p, "u_shadow_map"), 0);
    gl.Uniform1f(r.loc(p, "u_shadow_bias"), shadow_bias);
    gl.Uniform1f(r.loc(p, "u_shadows"), shadows ? 1.0f : 0.0f);
    gl.Uniform1i(r.loc(p, "u_contact_count"), static_cast<GLint>(contacts.size()));
    if (!contacts.empty())
      gl.Uniform4fv(r.loc(p, "u_contacts"), static_cast<GLsizei>(contacts.size()),
                    glm::value_ptr(contacts[0]));
    gl.BindVertexArray(r.empty_vao);
    gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  }

  if (!scene.trails.empty()) {
    r.line_points.clear();
    for (const Trail& t : scene.trails)
      for (const glm::vec3& q : t.points)
        r.line_points.insert(r.line_points.end(), {q.x, q.y, q.z});
    gl.BindVertexArray(r.line_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, r.line_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(r.line_points.size() * sizeof(float)),
                  r.line_points.data(), GL_STREAM_DRAW);
    gl.UseProgram(r.line_prog);
    gl.UniformMatrix4fv(r.loc(r.line_prog, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
    GLint first = 0;
    for (const Trail& t : scene.trails) {
      gl.Uniform3f(r.loc(r.line_prog, "u_color"), t.color.r, t.color.g, t.color.b);
      const auto n = static_cast<GLsizei>(t.points.size());
      if (n >= 2) gl.DrawArrays(GL_LINE_STRIP, first, n);
      first += n;
    }
  }

  // Sky last, on the far plane: only the uncovered pixels run its shader.
  gl.DepthFunc(GL_LEQUAL);
  gl.DepthMask(GL_FALSE);
  const GLuint sky = fast ? r.sky_fast_prog : r.sky_prog;
  gl.UseProgram(sky);
  const glm::mat4 inv_view_proj = glm::inverse(view_proj);
  gl.UniformMatrix4fv(r.loc(sky, "u_inv_view_proj"), 1, GL_FALSE, glm::value_ptr(inv_view_proj));
  gl.Uniform3f(r.loc(sky, "u_eye"), eye.x, eye.y, eye.z);
  gl.BindVertexArray(r.empty_vao);
  if (fast) {
    gl.Uniform1i(r.loc(sky, "u_rows"), kSkyRows);
    gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 2 * (kSkyRows + 1));
  } else {
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
  }
  gl.DepthMask(GL_TRUE);
  gl.DepthFunc(GL_LESS);

  gl.BindVertexArray(0);
  gl.UseProgram(0);
  gl.Disable(GL_SCISSOR_TEST);
  check_gl(gl, "renderer: drawing a frame");
}

GLuint Renderer::render_offscreen(const Scene& scene, const Camera& camera, int w, int h) {
  if (w <= 0 || h <= 0 || w > 16384 || h > 16384)
    throw Error("renderer: image size " + std::to_string(w) + "x" + std::to_string(h) +
                " is out of range (1..16384)");
  Resources& r = *res_;
  const GlApi& gl = *r.gl;
  r.ensure_offscreen(w, h);
  const GLuint fbo = r.off_samples > 1 ? r.msaa_fbo : r.resolve_fbo;
  draw(scene, camera, Viewport{fbo, 0, 0, w, h});
  if (r.off_samples > 1) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, r.msaa_fbo);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, r.resolve_fbo);
    gl.BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl(gl, "renderer: resolving the offscreen target");
  return r.color_tex;
}

Image Renderer::read_offscreen() const {
  const Resources& r = *res_;
  const GlApi& gl = *r.gl;
  if (r.off_w == 0) throw Error("renderer: nothing has been rendered offscreen yet");
  Image img(r.off_w, r.off_h);
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, r.resolve_fbo);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, r.off_w, r.off_h, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  check_gl(gl, "renderer: reading the offscreen image");
  // GL's rows run bottom-up; images and PNG files run top-down.
  const size_t row = static_cast<size_t>(r.off_w) * 4;
  for (int y = 0; y < r.off_h / 2; ++y)
    std::swap_ranges(img.rgba.begin() + y * row, img.rgba.begin() + (y + 1) * row,
                     img.rgba.begin() + (r.off_h - 1 - y) * row);
  return img;
}

int Renderer::add_character(const Character& character) {
  // The base colour textures arrive as the file's PNG or JPEG bytes.
  std::vector<SkinnedMeshes::Texture> decoded;
  for (std::size_t i = 0; i < character.textures.size(); ++i) {
    const CharacterTexture& t = character.textures[i];
    const std::string name = character.path + ": texture " + std::to_string(i) +
                             (t.name.empty() ? "" : " '" + t.name + "'");
    Image img = decode_image(
        std::string_view(reinterpret_cast<const char*>(t.encoded.data()), t.encoded.size()), name);
    decoded.push_back({img.width, img.height, std::move(img.rgba)});
  }
  return res_->skinned->add(character, decoded);
}

void Renderer::remove_character(int id) {
  res_->skinned->remove(id);
}

int Renderer::character_triangles(int id) const {
  return res_->skinned->triangle_count(id);
}

Image Renderer::render_image(const Scene& scene, const Camera& camera, int w, int h) {
  render_offscreen(scene, camera, w, h);
  return read_offscreen();
}

}  // namespace saae
