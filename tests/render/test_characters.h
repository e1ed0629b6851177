// tests/render/test_characters.h: skinned characters built in code, so that
// the skinned-mesh tests depend on no file: a three-joint "column" (a box
// body blended between hips and chest, a textured box head) and a long
// chain of joints with a tube skinned over up to four of them per vertex.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/character/character.h"
#include "core/motion/kinematics.h"
#include "render/image.h"

namespace saae::test {

// Each joint's inverse bind matrix from the character's rest pose (its
// offsets and rest rotations), so that the rest pose skins to the mesh as
// modelled.
inline void set_inverse_binds(Character& c) {
  Motion rest = make_rest_motion(c.skeleton, 1, 1.0f / 30.0f);
  for (int j = 0; j < c.joint_count(); ++j) rest.rotation(0, j) = c.rest_rotations[j];
  std::vector<Eigen::Vector3f> pos;
  std::vector<Eigen::Quaternionf> rot;
  forward_kinematics(rest, 0, pos, &rot);
  c.inverse_bind.resize(c.joint_count());
  for (int j = 0; j < c.joint_count(); ++j) {
    Eigen::Matrix4f world = Eigen::Matrix4f::Identity();
    world.block<3, 3>(0, 0) = rot[j].toRotationMatrix();
    world.block<3, 1>(0, 3) = pos[j];
    c.inverse_bind[j] = world.inverse();
  }
}

// Appends a box-section tube to `m`: rings at heights `ys` (bottom to top)
// of half-widths hx, hz around (cx, cz), with its own vertices per face so
// that the normals are flat, capped at both ends. `weigh(y)` gives a
// vertex's joints and weights from its height. Triangles wind
// counter-clockwise seen from outside, as glTF's front faces do.
template <typename Weigh>
void add_box_tube(SkinnedMesh& m, float cx, float cz, float hx, float hz,
                  const std::vector<float>& ys, Weigh weigh) {
  auto vertex = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& n, const Eigen::Vector2f& uv) {
    m.positions.push_back(p);
    m.normals.push_back(n);
    m.uvs.push_back(uv);
    std::array<std::uint16_t, 4> j{};
    Eigen::Vector4f w;
    weigh(p.y(), j, w);
    m.joints.push_back(j);
    m.weights.push_back(w);
    return static_cast<std::uint32_t>(m.positions.size() - 1);
  };
  auto triangle = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, const Eigen::Vector3f& n) {
    const Eigen::Vector3f f =
        (m.positions[b] - m.positions[a]).cross(m.positions[c] - m.positions[a]);
    if (f.dot(n) < 0) std::swap(b, c);
    m.indices.insert(m.indices.end(), {a, b, c});
  };
  const Eigen::Vector3f up = Eigen::Vector3f::UnitY();
  const std::array<Eigen::Vector3f, 4> normals{Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX(),
                                               -Eigen::Vector3f::UnitZ(),
                                               -Eigen::Vector3f::UnitX()};
  const float y0 = ys.front(), y1 = ys.back();
  for (int face = 0; face < 4; ++face) {
    const Eigen::Vector3f n = normals[face], r = up.cross(n);
    const float hn = face % 2 == 0 ? hz : hx, hr = face % 2 == 0 ? hx : hz;
    const Eigen::Vector3f centre(cx, 0, cz);
    std::vector<std::uint32_t> left, right;
    for (float y : ys) {
      const float v = (y - y0) / (y1 - y0);
      left.push_back(vertex(centre + n * hn - r * hr + up * y, n, {0.25f * face, 1.0f - v}));
      right.push_back(vertex(centre + n * hn + r * hr + up * y, n, {0.25f * (face + 1), 1.0f - v}));
    }
    for (size_t i = 0; i + 1 < ys.size(); ++i) {
      triangle(left[i], right[i], right[i + 1], n);
      triangle(left[i], right[i + 1], left[i + 1], n);
    }
  }
  for (int end = 0; end < 2; ++end) {
    const float y = end ? y1 : y0;
    const Eigen::Vector3f n = end ? up : Eigen::Vector3f(-up);
    std::array<std::uint32_t, 4> q{};
    for (int k = 0; k < 4; ++k) {
      const float sx = (k == 1 || k == 2) ? 1.0f : -1.0f, sz = k >= 2 ? 1.0f : -1.0f;
      q[k] = vertex({cx + sx * hx, y, cz + sz * hz}, n, {0.5f + 0.5f * sx, 0.5f + 0.5f * sz});
    }
    triangle(q[0], q[1], q[2], n);
    triangle(q[0], q[2], q[3], n);
  }
}

// A 2x2-cell checker of red and yellow, 8x8 texels, as a file holds it (PNG bytes).
inline CharacterTexture checker_texture() {
  Image img(8, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const bool red = ((x / 4) + (y / 4)) % 2 == 0;
      std::uint8_t* p = img.pixel(x, y);
      p[0] = 255, p[1] = red ? 40 : 220, p[2] = 20, p[3] = 255;
    }
  const std::string png = encode_png(img);
  CharacterTexture t;
  t.name = "checker.png";
  t.mime_type = "image/png";
  t.encoded.assign(png.begin(), png.end());
  return t;
}

// Three joints, 1.9 units tall: hips at 0.9 (the root), chest 0.45 above,
// head 0.35 above that. The body box, from the floor to the chest joint and
// on to the head's base, is the hips' below 0.9 and blends into the chest's
// above; the head box, textured with checker_texture(), is the head's. The
// chest's rest rotation is a quarter turn about Y (and the head's the turn
// back), as glTF rigs have non-identity rest rotations.
inline Character column_character() {
  Character c;
  c.path = "column.glb";
  c.name = "column";
  const std::vector<Channel> root{Channel::Xposition, Channel::Yposition, Channel::Zposition,
                                  Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  const std::vector<Channel> rot{Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  auto add = [&](const std::string& name, int parent, Eigen::Vector3f offset) {
    Joint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset;
    j.channels = parent < 0 ? root : rot;
    c.skeleton.joints.push_back(j);
  };
  add("hips", -1, {0, 0.9f, 0});
  add("chest", 0, {0, 0.45f, 0});
  add("head", 1, {0, 0.35f, 0});
  c.skeleton.joints[2].has_end_site = true;
  c.skeleton.joints[2].end_site = {0, 0.3f, 0};
  const Eigen::Quaternionf quarter(Eigen::AngleAxisf(1.5707963f, Eigen::Vector3f::UnitY()));
  c.rest_rotations = {Eigen::Quaternionf::Identity(), quarter, quarter.conjugate()};
  set_inverse_binds(c);
  c.joint_nodes = {0, 1, 2};

  CharacterMaterial body;
  body.name = "body";
  body.base_color = {0.15f, 0.45f, 0.75f, 1.0f};
  CharacterMaterial head;
  head.name = "head";
  head.base_color = {1.0f, 1.0f, 1.0f, 1.0f};
  head.base_color_texture = 0;
  c.materials = {body, head};
  c.textures = {checker_texture()};

  SkinnedMesh b;
  b.name = "body";
  b.material = 0;
  add_box_tube(b, 0, 0, 0.22f, 0.13f, {0.0f, 0.3f, 0.6f, 0.9f, 1.05f, 1.2f, 1.35f, 1.62f},
               [](float y, std::array<std::uint16_t, 4>& j, Eigen::Vector4f& w) {
                 const float t = std::clamp((y - 0.9f) / 0.45f, 0.0f, 1.0f);
                 j = {0, 1, 0, 0};
                 w = {1.0f - t, t, 0, 0};
               });
  SkinnedMesh h;
  h.name = "head";
  h.material = 1;
  add_box_tube(h, 0, 0.02f, 0.14f, 0.14f, {1.66f, 1.8f, 1.95f},
               [](float, std::array<std::uint16_t, 4>& j, Eigen::Vector4f& w) {
                 j = {2, 0, 0, 0};
                 w = {1, 0, 0, 0};
               });
  c.meshes = {b, h};
  return c;
}

// `frames` frames of the column standing in its rest pose, then bending:
// frame f leans the chest by `bend` * f / (frames - 1) degrees about Z (to
// -X, the character's right) and nods the head by half as much, and
// turns the hips a little.
inline Motion column_motion(const Character& c, int frames, float bend) {
  Motion m = make_rest_motion(c.skeleton, frames, 1.0f / 30.0f);
  for (int f = 0; f < frames; ++f) {
    const float t = frames > 1 ? float(f) / float(frames - 1) : 1.0f;
    const float rad = bend * t * 3.14159265f / 180.0f;
    const Eigen::Quaternionf lean(Eigen::AngleAxisf(rad, Eigen::Vector3f::UnitZ()));
    const Eigen::Quaternionf nod(Eigen::AngleAxisf(0.5f * rad, Eigen::Vector3f::UnitX()));
    m.rotation(f, 0) = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f * rad, Eigen::Vector3f::UnitY()));
    // A change in the parent's frame, applied before the rest rotation.
    m.rotation(f, 1) = lean * c.rest_rotations[1];
    m.rotation(f, 2) = nod * c.rest_rotations[2];
  }
  return m;
}

// A chain of `joints` joints rising 0.04 apart from a root at the floor, a
// tube over it whose rings are each skinned to the four joints nearest
// them, weighted by nearness; its motion bends every joint by `bend`
// degrees about Z and a little about X, so that the chain curls.
inline Character chain_character(int joints) {
  Character c;
  c.path = "chain.glb";
  c.name = "chain";
  const float seg = 0.04f;
  for (int j = 0; j < joints; ++j) {
    Joint jt;
    jt.name = "link" + std::to_string(j);
    jt.parent = j - 1;
    jt.offset = j == 0 ? Eigen::Vector3f(0, 0.05f, 0) : Eigen::Vector3f(0, seg, 0);
    jt.channels = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
    if (j == 0)
      jt.channels.insert(jt.channels.begin(),
                         {Channel::Xposition, Channel::Yposition, Channel::Zposition});
    c.skeleton.joints.push_back(jt);
  }
  c.rest_rotations.assign(joints, Eigen::Quaternionf::Identity());
  set_inverse_binds(c);
  CharacterMaterial mat;
  mat.name = "chain";
  mat.base_color = {0.7f, 0.55f, 0.3f, 1.0f};
  c.materials = {mat};
  SkinnedMesh m;
  m.name = "tube";
  m.material = 0;
  std::vector<float> ys;
  for (int i = 0; i <= 3 * joints; ++i) ys.push_back(0.05f + seg * float(i) / 3.0f);
  add_box_tube(m, 0, 0, 0.05f, 0.05f, ys,
               [&](float y, std::array<std::uint16_t, 4>& j, Eigen::Vector4f& w) {
                 const float at = (y - 0.05f) / seg;  // in joints
                 const int base =
                     std::clamp(static_cast<int>(std::floor(at)) - 1, 0, std::max(0, joints - 4));
                 float sum = 0;
                 for (int k = 0; k < 4; ++k) {
                   const int jk = std::min(base + k, joints - 1);
                   j[k] = static_cast<std::uint16_t>(jk);
                   w[k] = 1.0f / (0.3f + std::abs(at - float(jk)));
                   sum += w[k];
                 }
                 w /= sum;
               });
  c.meshes = {m};
  return c;
}

inline Motion chain_motion(const Character& c, float bend) {
  Motion m = make_rest_motion(c.skeleton, 1, 1.0f / 30.0f);
  for (int j = 1; j < c.joint_count(); ++j)
    m.rotation(0, j) =
        Eigen::Quaternionf(Eigen::AngleAxisf(bend * 0.0174533f, Eigen::Vector3f::UnitZ()) *
                           Eigen::AngleAxisf(0.3f * bend * 0.0174533f, Eigen::Vector3f::UnitX()));
  return m;
}

}  // namespace saae::test
