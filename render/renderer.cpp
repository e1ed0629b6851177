// render/renderer.cpp: the frame, pass by pass.
//
//   1. instances: every bone and joint of every figure -> one capsule each
//   2. shadow pass: capsules into the key light's depth map (orthographic,
//      fitted around the figures of this frame)
//   3. main pass: sky gradient, ground (grid, shadow, contact shadows),
//      capsules, trails
//   4. offscreen only: MSAA resolve into the colour texture
#include "render/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "render/shader.h"

namespace saae {

namespace {

struct CapsuleInstance {
  float start[3];
  float end[3];
  float color_radius[4];
};

// A unit sphere split at the equator (see capsule.vert.glsl): per vertex a
// direction and the hemisphere flag, plus triangle indices.
void capsule_mesh(std::vector<float>& vertices, std::vector<unsigned short>& indices) {
  constexpr int kStacks = 6;     // rings per hemisphere, pole excluded
  constexpr int kSegments = 18;  // around the bone
  constexpr int kRings = 2 * kStacks + 2;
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

glm::vec3 tint(const glm::vec3& c, float towards_white) { return glm::mix(c, glm::vec3(1.0f), towards_white); }

}  // namespace

struct Renderer::Resources {
  const GlApi* gl = nullptr;
  RendererOptions options;
  GLuint capsule_prog = 0, shadow_prog = 0, ground_prog = 0, sky_prog = 0, line_prog = 0;
  GLuint capsule_vao = 0, mesh_vbo = 0, mesh_ibo = 0, instance_vbo = 0;
  GLsizei mesh_index_count = 0;
  GLuint empty_vao = 0;
  GLuint line_vao = 0, line_vbo = 0;
  GLuint shadow_fbo = 0, shadow_tex = 0;
  // Offscreen target: MSAA colour + depth, resolved into `color_tex`.
  int off_w = 0, off_h = 0, off_samples = 0;
  GLuint msaa_fbo = 0, msaa_color_rb = 0, msaa_depth_rb = 0;
  GLuint resolve_fbo = 0, color_tex = 0, resolve_depth_rb = 0;
  // Scratch buffers reused from frame to frame.
  std::vector<CapsuleInstance> instances;
  std::vector<float> line_points;

  GLint loc(GLuint prog, const char* name) const { return gl->GetUniformLocation(prog, name); }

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
      gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_color_rb);
      gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaa_depth_rb);
      if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Error("renderer: the MSAA framebuffer is incomplete");
    }
    gl->BindFramebuffer(GL_FRAMEBUFFER, 0);
    check_gl(*gl, "renderer: creating the offscreen target");
    off_w = w;
    off_h = h;
  }
};

Renderer::Renderer(GlContext& context, const RendererOptions& options)
    : context_(context), res_(std::make_unique<Resources>()) {
  Resources& r = *res_;
  r.gl = &context.gl();
  r.options = options;
  r.options.shadow_map_size = std::clamp(options.shadow_map_size, 64, 8192);
  const GlApi& gl = *r.gl;
  r.capsule_prog = build_program(gl, "capsule.vert.glsl", "capsule.frag.glsl");
  r.shadow_prog = build_program(gl, "capsule.vert.glsl", "shadow.frag.glsl");
  r.ground_prog = build_program(gl, "ground.vert.glsl", "ground.frag.glsl");
  r.sky_prog = build_program(gl, "sky.vert.glsl", "sky.frag.glsl");
  r.line_prog = build_program(gl, "line.vert.glsl", "line.frag.glsl");

  std::vector<float> vertices;
  std::vector<unsigned short> indices;
  capsule_mesh(vertices, indices);
  r.mesh_index_count = static_cast<GLsizei>(indices.size());
  gl.GenVertexArrays(1, &r.capsule_vao);
  gl.BindVertexArray(r.capsule_vao);
  gl.GenBuffers(1, &r.mesh_vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, r.mesh_vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
                vertices.data(), GL_STATIC_DRAW);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                         reinterpret_cast<const void*>(3 * sizeof(float)));
  gl.GenBuffers(1, &r.mesh_ibo);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r.mesh_ibo);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(unsigned short)),
                indices.data(), GL_STATIC_DRAW);
  gl.GenBuffers(1, &r.instance_vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, r.instance_vbo);
  const GLsizei stride = sizeof(CapsuleInstance);
  const std::array<std::pair<GLint, size_t>, 3> attrs{
      {{3, offsetof(CapsuleInstance, start)}, {3, offsetof(CapsuleInstance, end)},
       {4, offsetof(CapsuleInstance, color_radius)}}};
  for (GLuint i = 0; i < attrs.size(); ++i) {
    gl.EnableVertexAttribArray(2 + i);
    gl.VertexAttribPointer(2 + i, attrs[i].first, GL_FLOAT, GL_FALSE, stride,
                           reinterpret_cast<const void*>(attrs[i].second));
    gl.VertexAttribDivisor(2 + i, 1);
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
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, sm, sm, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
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
  for (GLuint p : {r.capsule_prog, r.shadow_prog, r.ground_prog, r.sky_prog, r.line_prog})
    gl.DeleteProgram(p);
  for (GLuint b : {r.mesh_vbo, r.mesh_ibo, r.instance_vbo, r.line_vbo}) gl.DeleteBuffers(1, &b);
  for (GLuint v : {r.capsule_vao, r.empty_vao, r.line_vao}) gl.DeleteVertexArrays(1, &v);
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
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(r.instances.size() * sizeof(CapsuleInstance)),
                  r.instances.data(), GL_STREAM_DRAW);
  }

  // The key light comes from over the viewer's shoulder (40 degrees to the
  // side, 55 up), so the lit side faces the camera and the shadow falls
  // beside the character, where it can be seen on the ground.
  const float az = glm::radians(camera.yaw_deg + 40.0f), el = glm::radians(55.0f);
  const glm::vec3 key_dir(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  const glm::vec3 centre = instance_count > 0 ? 0.5f * (lo + hi) : camera.target;
  const float sphere = instance_count > 0 ? std::max(0.5f * glm::length(hi - lo), radius) : radius;
  const float height_above_ground = std::max(centre.y - scene.ground_y, 0.0f);
  const float light_far = 3.0f * sphere + height_above_ground / std::sin(el) + sphere;
  const glm::mat4 light_view = glm::lookAt(centre + key_dir * (2.0f * sphere), centre, glm::vec3(0, 1, 0));
  const glm::mat4 light_proj = glm::ortho(-sphere, sphere, -sphere, sphere, 0.0f, light_far);
  const glm::mat4 light_vp = light_proj * light_view;
  const bool shadows = scene.shadows && instance_count > 0;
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
    gl.UseProgram(r.shadow_prog);
    gl.UniformMatrix4fv(r.loc(r.shadow_prog, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(light_vp));
    gl.BindVertexArray(r.capsule_vao);
    gl.DrawElementsInstanced(GL_TRIANGLES, r.mesh_index_count, GL_UNSIGNED_SHORT, nullptr, instance_count);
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

  // Sky: behind everything, so no depth.
  gl.Disable(GL_DEPTH_TEST);
  gl.DepthMask(GL_FALSE);
  gl.UseProgram(r.sky_prog);
  const glm::mat4 inv_view_proj = glm::inverse(view_proj);
  gl.UniformMatrix4fv(r.loc(r.sky_prog, "u_inv_view_proj"), 1, GL_FALSE, glm::value_ptr(inv_view_proj));
  gl.Uniform3f(r.loc(r.sky_prog, "u_eye"), eye.x, eye.y, eye.z);
  gl.BindVertexArray(r.empty_vao);
  gl.DrawArrays(GL_TRIANGLES, 0, 3);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthMask(GL_TRUE);

  if (scene.ground) {
    // Contact shadows from the joints nearest the floor, lowest first.
    std::vector<glm::vec4> contacts;
    for (const Figure& f : scene.figures)
      for (const glm::vec3& j : f.joints)
        if (j.y - scene.ground_y < 12.0f * radius) contacts.emplace_back(j, 2.2f * radius);
    std::sort(contacts.begin(), contacts.end(),
              [](const glm::vec4& a, const glm::vec4& b) { return a.y < b.y; });
    if (contacts.size() > static_cast<size_t>(kMaxContactSpheres)) contacts.resize(kMaxContactSpheres);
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

  if (instance_count > 0) {
    const GLuint p = r.capsule_prog;
    gl.UseProgram(p);
    gl.UniformMatrix4fv(r.loc(p, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
    gl.Uniform3f(r.loc(p, "u_eye"), eye.x, eye.y, eye.z);
    gl.Uniform3f(r.loc(p, "u_key_dir"), key_dir.x, key_dir.y, key_dir.z);
    gl.UniformMatrix4fv(r.loc(p, "u_light_view_proj"), 1, GL_FALSE, glm::value_ptr(light_vp));
    gl.Uniform1i(r.loc(p, "u_shadow_map"), 0);
    gl.Uniform1f(r.loc(p, "u_shadow_bias"), shadow_bias);
    gl.Uniform1f(r.loc(p, "u_normal_offset"), 0.4f * radius);
    gl.Uniform1f(r.loc(p, "u_shadows"), shadows ? 1.0f : 0.0f);
    gl.BindVertexArray(r.capsule_vao);
    gl.DrawElementsInstanced(GL_TRIANGLES, r.mesh_index_count, GL_UNSIGNED_SHORT, nullptr, instance_count);
  }

  if (!scene.trails.empty()) {
    r.line_points.clear();
    for (const Trail& t : scene.trails)
      for (const glm::vec3& q : t.points) r.line_points.insert(r.line_points.end(), {q.x, q.y, q.z});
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

Image Renderer::render_image(const Scene& scene, const Camera& camera, int w, int h) {
  render_offscreen(scene, camera, w, h);
  return read_offscreen();
}

}  // namespace saae
