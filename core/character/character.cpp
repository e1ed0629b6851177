// core/character/character.cpp: see core/character/character.h.
//
// Sections:
//   1. The rig: joints, bind pose, inverse bind matrices.
//   2. Meshes: skinned primitives and rigid ones hung on a joint.
//   3. Materials and their images.
//   4. Loading files; BVH skeletons.
//   5. Posing and skinning on the CPU.
#include "core/character/character.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/formats/bvh.h"
#include "core/formats/gltf.h"
#include "core/formats/gltf_reader.h"
#include "core/motion/kinematics.h"

namespace saae {

namespace {

using namespace gltf_read;

// World transforms of the rest pose, as 4x4 matrices (rotation and
// translation only: the rig has no scale once the nodes above are baked in).
std::vector<Eigen::Matrix4f> rest_world(const Skeleton& sk,
                                        const std::vector<Eigen::Quaternionf>& rest) {
  std::vector<Eigen::Matrix4f> world(sk.joint_count());
  for (int j = 0; j < sk.joint_count(); ++j) {
    Eigen::Matrix4f local = Eigen::Matrix4f::Identity();
    local.block<3, 3>(0, 0) = rest[j].toRotationMatrix();
    local.block<3, 1>(0, 3) = sk.joints[j].offset;
    const int p = sk.joints[j].parent;
    world[j] = p < 0 ? local : Eigen::Matrix4f(world[p] * local);
  }
  return world;
}

// 1. The rig ----------------------------------------------------------------

void read_rig(const Reader& rd, const SkeletonNodes& sn, Character& c) {
  const tinygltf::Model& m = rd.model;
  const AboveRoot above = above_root(rd, sn);
  const int J = static_cast<int>(sn.order.size());
  c.skeleton.joints.resize(J);
  c.rest_rotations.resize(J);
  c.joint_nodes = sn.order;
  c.above_rotation = above.r.cast<float>();
  c.above_translation = above.t.cast<float>();
  c.above_scale = static_cast<float>(above.s);
  for (int j = 0; j < J; ++j) {
    const int node = sn.order[j];
    const Trs rest = joint_rest(rd, node, " in its rest pose; SAAE rigs have no scale");
    Joint& jt = c.skeleton.joints[j];
    jt.name = joint_name(m, node);
    jt.parent = sn.parent[j];
    Eigen::Vector3d t = rest.t;
    Eigen::Quaterniond r = rest.r;
    bake_above(above, jt.parent < 0, t, r);
    jt.offset = t.cast<float>();
    c.rest_rotations[j] = r.normalized().cast<float>();
    if (jt.parent < 0)
      jt.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition,
                     Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
    else
      jt.channels = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  }

  // Inverse bind matrices: the skin's, for its joints, scaled by the nodes
  // above (so that skinning with forward kinematics of the baked rig, which
  // has no scale, lands where the file's scaled world puts the vertices);
  // the rest pose's own for the nodes between joints that the skin leaves out.
  const std::vector<Eigen::Matrix4f> world = rest_world(c.skeleton, c.rest_rotations);
  c.inverse_bind.resize(J);
  for (int j = 0; j < J; ++j) c.inverse_bind[j] = world[j].inverse();
  const tinygltf::Skin& skin = m.skins[0];
  std::map<int, int> joint_of;
  for (int j = 0; j < J; ++j) joint_of[sn.order[j]] = j;
  if (skin.inverseBindMatrices >= 0) {
    const std::vector<float> ibm =
        rd.floats(skin.inverseBindMatrices, TINYGLTF_TYPE_MAT4, "the skin's inverse bind matrices");
    if (ibm.size() != skin.joints.size() * 16)
      rd.fail("the skin has " + std::to_string(skin.joints.size()) + " joints but " +
              std::to_string(ibm.size() / 16) + " inverse bind matrices");
    Eigen::Matrix4f scale = Eigen::Matrix4f::Identity();
    scale.block<3, 3>(0, 0) *= c.above_scale;
    for (size_t k = 0; k < skin.joints.size(); ++k) {
      Eigen::Matrix4f b;
      for (int e = 0; e < 16; ++e) b.data()[e] = ibm[k * 16 + e];  // column-major, as Eigen
      c.inverse_bind[joint_of.at(skin.joints[k])] = scale * b;
    }
  }
}

// 2. Meshes -----------------------------------------------------------------

int attribute(const tinygltf::Primitive& p, const char* name) {
  const auto it = p.attributes.find(name);
  return it == p.attributes.end() ? -1 : it->second;
}

// Face normals summed at each vertex, for primitives that come without.
std::vector<Eigen::Vector3f> face_normals(const std::vector<Eigen::Vector3f>& pos,
                                          const std::vector<std::uint32_t>& idx) {
  std::vector<Eigen::Vector3f> n(pos.size(), Eigen::Vector3f::Zero());
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    const Eigen::Vector3f f = (pos[idx[t + 1]] - pos[idx[t]]).cross(pos[idx[t + 2]] - pos[idx[t]]);
    for (int k = 0; k < 3; ++k) n[idx[t + k]] += f;
  }
  for (auto& v : n) v = v.norm() > 0 ? Eigen::Vector3f(v.normalized()) : Eigen::Vector3f::UnitY();
  return n;
}

// One triangle primitive. `skin_joint` maps the file's JOINTS_0 values (skin
// joint slots) to skeleton joints; with `rigid` >= 0 the primitive has no
// skin and hangs on that joint, its vertices taken to bind space by
// `to_bind`.
SkinnedMesh read_primitive(const Reader& rd, const tinygltf::Primitive& p, const std::string& what,
                           const std::vector<int>& skin_joint, int rigid,
                           const Eigen::Matrix4f& to_bind) {
  SkinnedMesh mesh;
  mesh.material = p.material;
  const int pos_acc = attribute(p, "POSITION");
  if (pos_acc < 0) rd.fail(what + " has no POSITION attribute");
  // A bound before anything is allocated: an accessor without a buffer
  // costs no bytes in the file however many vertices it claims.
  if (pos_acc < static_cast<int>(rd.model.accessors.size()) &&
      rd.model.accessors[pos_acc].count > kMaxCharacterVertices)
    rd.fail(what + " claims " + std::to_string(rd.model.accessors[pos_acc].count) +
            " vertices, more than the " + std::to_string(kMaxCharacterVertices) + " SAAE draws");
  const std::vector<float> pos = rd.floats(pos_acc, TINYGLTF_TYPE_VEC3, what + " POSITION");
  const size_t V = pos.size() / 3;
  mesh.positions.resize(V);
  for (size_t v = 0; v < V; ++v) {
    const Eigen::Vector4f x =
        to_bind * Eigen::Vector4f(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2], 1.0f);
    mesh.positions[v] = x.head<3>();
  }
  if (p.indices >= 0) {
    mesh.indices = rd.uints(p.indices, TINYGLTF_TYPE_SCALAR, what + " indices");
    for (std::uint32_t i : mesh.indices)
      if (i >= V)
        rd.fail(what + " has a triangle index " + std::to_string(i) + " past its " +
                std::to_string(V) + " vertices");
  } else {
    mesh.indices.resize(V);
    for (size_t v = 0; v < V; ++v) mesh.indices[v] = static_cast<std::uint32_t>(v);
  }
  mesh.indices.resize(mesh.indices.size() / 3 * 3);

  if (const int a = attribute(p, "NORMAL"); a >= 0) {
    const std::vector<float> n = rd.floats(a, TINYGLTF_TYPE_VEC3, what + " NORMAL");
    if (n.size() != pos.size())
      rd.fail(what + " has " + std::to_string(n.size() / 3) + " normals for " + std::to_string(V) +
              " vertices");
    const Eigen::Matrix3f r = to_bind.block<3, 3>(0, 0);
    mesh.normals.resize(V);
    for (size_t v = 0; v < V; ++v) {
      const Eigen::Vector3f x = r * Eigen::Vector3f(n[3 * v], n[3 * v + 1], n[3 * v + 2]);
      mesh.normals[v] = x.norm() > 0 ? Eigen::Vector3f(x.normalized()) : Eigen::Vector3f::UnitY();
    }
  } else {
    mesh.normals = face_normals(mesh.positions, mesh.indices);
  }
  if (const int a = attribute(p, "TEXCOORD_0"); a >= 0) {
    const std::vector<float> uv = rd.floats(a, TINYGLTF_TYPE_VEC2, what + " TEXCOORD_0");
    if (uv.size() != 2 * V)
      rd.fail(what + " has " + std::to_string(uv.size() / 2) + " texture coordinates for " +
              std::to_string(V) + " vertices");
    mesh.uvs.resize(V);
    for (size_t v = 0; v < V; ++v) mesh.uvs[v] = {uv[2 * v], uv[2 * v + 1]};
  }
  if (const int a = attribute(p, "COLOR_0"); a >= 0) {
    if (a >= static_cast<int>(rd.model.accessors.size()))
      rd.fail(what + " COLOR_0 refers to an accessor that does not exist");
    const int type = rd.model.accessors[a].type;
    if (type != TINYGLTF_TYPE_VEC3 && type != TINYGLTF_TYPE_VEC4)
      rd.fail(what + " COLOR_0 is neither VEC3 nor VEC4");
    const int comps = type == TINYGLTF_TYPE_VEC3 ? 3 : 4;
    const std::vector<float> col = rd.floats(a, type, what + " COLOR_0");
    if (col.size() != comps * V)
      rd.fail(what + " has colours for " + std::to_string(col.size() / comps) + " of its " +
              std::to_string(V) + " vertices");
    mesh.colors.resize(V);
    for (size_t v = 0; v < V; ++v)
      mesh.colors[v] = {col[comps * v], col[comps * v + 1], col[comps * v + 2],
                        comps == 4 ? col[comps * v + 3] : 1.0f};
  }

  mesh.joints.assign(V, {0, 0, 0, 0});
  mesh.weights.assign(V, Eigen::Vector4f(1, 0, 0, 0));
  if (rigid >= 0) {
    for (auto& j : mesh.joints) j = {static_cast<std::uint16_t>(rigid), 0, 0, 0};
    return mesh;
  }
  const int ja = attribute(p, "JOINTS_0"), wa = attribute(p, "WEIGHTS_0");
  if (ja < 0 || wa < 0) rd.fail(what + " is skinned but has no JOINTS_0 and WEIGHTS_0");
  const std::vector<std::uint32_t> jv = rd.uints(ja, TINYGLTF_TYPE_VEC4, what + " JOINTS_0");
  const std::vector<float> wv = rd.floats(wa, TINYGLTF_TYPE_VEC4, what + " WEIGHTS_0");
  if (jv.size() != 4 * V || wv.size() != 4 * V)
    rd.fail(what + " has joints or weights for other than its " + std::to_string(V) + " vertices");
  for (size_t v = 0; v < V; ++v) {
    Eigen::Vector4f w(wv[4 * v], wv[4 * v + 1], wv[4 * v + 2], wv[4 * v + 3]);
    for (int k = 0; k < 4; ++k) {
      if (w[k] < 0) rd.fail(what + " vertex " + std::to_string(v) + " has a negative weight");
      if (w[k] == 0) continue;  // an unused slot may name any joint
      const std::uint32_t slot = jv[4 * v + k];
      if (slot >= skin_joint.size())
        rd.fail(what + " vertex " + std::to_string(v) + " names skin joint " +
                std::to_string(slot) + " of " + std::to_string(skin_joint.size()));
      mesh.joints[v][k] = static_cast<std::uint16_t>(skin_joint[slot]);
    }
    const float sum = w.sum();
    if (!std::isfinite(sum))
      rd.fail(what + " vertex " + std::to_string(v) + " has weights too large to add up");
    mesh.weights[v] = sum > 1e-8f ? Eigen::Vector4f(w / sum) : Eigen::Vector4f(1, 0, 0, 0);
  }
  return mesh;
}

void read_meshes(const Reader& rd, const SkeletonNodes& sn, Character& c) {
  const tinygltf::Model& m = rd.model;
  const int N = static_cast<int>(m.nodes.size());
  std::map<int, int> joint_of;
  for (size_t j = 0; j < sn.order.size(); ++j) joint_of[sn.order[j]] = static_cast<int>(j);
  std::vector<int> skin_joint;
  for (int node : m.skins[0].joints) skin_joint.push_back(joint_of.at(node));
  std::vector<int> parent(N, -1);
  for (int i = 0; i < N; ++i)
    for (int ch : m.nodes[i].children)
      if (ch >= 0 && ch < N) parent[ch] = i;
  const std::vector<Eigen::Matrix4f> world = rest_world(c.skeleton, c.rest_rotations);

  for (int i = 0; i < N; ++i) {
    const tinygltf::Node& n = m.nodes[i];
    if (n.mesh < 0) continue;
    if (n.mesh >= static_cast<int>(m.meshes.size()))
      rd.fail("node " + std::to_string(i) + " names mesh " + std::to_string(n.mesh) +
              ", which does not exist");
    int rigid = -1;
    Eigen::Matrix4f to_bind = Eigen::Matrix4f::Identity();
    if (n.skin != 0) {
      // A mesh with no skin (or another skin) is drawn only when it hangs
      // under a joint: it moves with that joint, as a helmet on a head.
      Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
      int k = i, steps = 0;
      while (k >= 0 && !joint_of.count(k)) {
        if (++steps > N)
          rd.fail("the node hierarchy above node " + std::to_string(i) + " has a cycle");
        local = trs_matrix(node_trs(rd, k)) * local;
        k = parent[k];
      }
      if (k < 0 || n.skin > 0) continue;
      rigid = joint_of.at(k);
      Eigen::Matrix4f l = local.cast<float>();
      l.block<3, 1>(0, 3) *= c.above_scale;
      to_bind = world[rigid] * l;
    }
    const tinygltf::Mesh& mesh = m.meshes[n.mesh];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& prim = mesh.primitives[p];
      if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES)
        continue;  // points and lines are not a body
      const std::string what = "mesh " + std::to_string(n.mesh) + " ('" + mesh.name +
                               "') primitive " + std::to_string(p);
      SkinnedMesh sm = read_primitive(rd, prim, what, skin_joint, rigid, to_bind);
      if (sm.material >= static_cast<int>(m.materials.size()))
        rd.fail(what + " names material " + std::to_string(sm.material) + ", which does not exist");
      sm.name = mesh.name.empty() ? "mesh" + std::to_string(n.mesh) : mesh.name;
      if (!sm.indices.empty()) c.meshes.push_back(std::move(sm));
    }
  }
}

// 3. Materials and images -----------------------------------------------------

void read_materials(const Reader& rd, const std::string& base_dir, Character& c) {
  const tinygltf::Model& m = rd.model;
  std::map<int, int> texture_of_image;
  for (size_t i = 0; i < m.materials.size(); ++i) {
    const tinygltf::Material& mat = m.materials[i];
    CharacterMaterial out;
    out.name = mat.name;
    out.double_sided = mat.doubleSided;
    const auto& f = mat.pbrMetallicRoughness.baseColorFactor;
    if (f.size() == 4) out.base_color = Eigen::Vector4d(f[0], f[1], f[2], f[3]).cast<float>();
    const int tex = mat.pbrMetallicRoughness.baseColorTexture.index;
    if (tex >= 0 && tex < static_cast<int>(m.textures.size())) {
      const int src = m.textures[tex].source;
      if (src >= 0 && src < static_cast<int>(m.images.size())) {
        if (!texture_of_image.count(src)) {
          const tinygltf::Image& img = m.images[src];
          CharacterTexture t;
          t.name = img.name.empty() ? (img.uri.empty() ? "image " + std::to_string(src) : img.uri)
                                    : img.name;
          t.mime_type = img.mimeType;
          if (img.bufferView >= 0) {
            const std::string_view b =
                rd.view_bytes(img.bufferView, "image " + std::to_string(src));
            t.encoded.assign(b.begin(), b.end());
          } else if (!img.image.empty()) {
            t.encoded = img.image;  // a data URI, kept encoded by the loader
          } else if (!img.uri.empty()) {
            const std::string path =
                (std::filesystem::path(base_dir) / uri_to_path(img.uri)).string();
            const std::string bytes = read_file(path);  // throws naming the image file
            t.encoded.assign(bytes.begin(), bytes.end());
            if (t.mime_type.empty()) t.mime_type = mime_of_uri(img.uri);
          }
          texture_of_image[src] = static_cast<int>(c.textures.size());
          c.textures.push_back(std::move(t));
        }
        out.base_color_texture = texture_of_image[src];
      }
    }
    c.materials.push_back(out);
  }
}

// 4. Files --------------------------------------------------------------------

Character character_of_bvh(const std::string& path) {
  Character c;
  const Motion m = load_bvh(path).motion;
  c.skeleton = m.skeleton;
  c.rest_rotations.assign(c.joint_count(), Eigen::Quaternionf::Identity());
  if (m.frames > 0 && degenerate_rest(c.skeleton, c.rest_rotations))
    c.rest_rotations.assign(m.rotations.begin(), m.rotations.begin() + c.joint_count());
  c.joint_nodes.assign(c.joint_count(), -1);
  const std::vector<Eigen::Matrix4f> world = rest_world(c.skeleton, c.rest_rotations);
  for (const auto& w : world) c.inverse_bind.push_back(w.inverse());
  return c;
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext;
}

}  // namespace

int Character::triangle_count() const {
  int n = 0;
  for (const auto& m : meshes) n += m.triangle_count();
  return n;
}

Character parse_character(std::string_view bytes, const std::string& name,
                          const std::string& base_dir) {
  const tinygltf::Model model = load_model(bytes, name, base_dir);
  const Reader rd{model, name};
  if (model.skins.empty()) rd.fail("no skin: a character needs a skinned skeleton to be posed");
  const SkeletonNodes sn = skeleton_nodes(rd);
  if (sn.order.size() > 65535) rd.fail("the skin has more than 65,535 joints");
  Character c;
  c.path = name;
  c.name = std::filesystem::path(name).stem().string();
  read_rig(rd, sn, c);
  read_meshes(rd, sn, c);
  read_materials(rd, base_dir, c);
  return c;
}

Character load_character(const std::string& path) {
  const std::string ext = lower_extension(path);
  Character c;
  if (ext == ".bvh") {
    c = character_of_bvh(path);
  } else if (ext == ".glb" || ext == ".gltf") {
    const std::string bytes = read_file(path);
    std::string dir = std::filesystem::path(path).parent_path().string();
    c = parse_character(bytes, path, dir.empty() ? "." : dir);
  } else {
    throw Error(path +
                ": not a character file: give a .glb or .gltf with a skin, or a .bvh skeleton");
  }
  c.path = path;
  c.name = std::filesystem::path(path).stem().string();
  return c;
}

// 5. Posing and skinning ---------------------------------------------------------

bool degenerate_rest(const Skeleton& skeleton,
                     const std::vector<Eigen::Quaternionf>& rest_rotations) {
  if (skeleton.joint_count() < 3) return false;
  Motion m = make_rest_motion(skeleton, 1, 1.0f);
  for (int j = 0; j < skeleton.joint_count(); ++j) m.rotation(0, j) = rest_rotations[j];
  std::vector<Eigen::Vector3f> pos;
  forward_kinematics(m, 0, pos);
  // The root is left out: BVH roots often sit far from the body (Bandai
  // Namco's is on the ground, 4.5 m behind the hips).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  for (int j = 0; j < skeleton.joint_count(); ++j)
    if (skeleton.joints[j].parent >= 0) mean += pos[j].cast<double>(), ++n;
  mean /= double(std::max(n, 1));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int j = 0; j < skeleton.joint_count(); ++j)
    if (skeleton.joints[j].parent >= 0)
      cov += (pos[j].cast<double>() - mean) * (pos[j].cast<double>() - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  // The second spread under about a seventh of the first (a variance under
  // 2%): a line, not a body. A person's T- or A-pose is about as wide as tall;
  // Bandai Namco's rest, every bone along X, has a second spread of 8%.
  return ev[2] > 0 && ev[1] < 0.02 * ev[2];
}

Motion rest_motion(const Character& character, int frames, float frame_time) {
  Motion m = make_rest_motion(character.skeleton, frames, frame_time);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < character.joint_count(); ++j)
      m.rotation(f, j) = character.rest_rotations[j];
  return m;
}

void skinning_matrices(const Character& character, const Motion& motion, int frame,
                       std::vector<Eigen::Matrix4f>& out) {
  std::vector<Eigen::Vector3f> pos;
  std::vector<Eigen::Quaternionf> rot;
  forward_kinematics(motion, frame, pos, &rot);
  const int J = character.joint_count();
  out.resize(J);
  for (int j = 0; j < J; ++j) {
    Eigen::Matrix4f w = Eigen::Matrix4f::Identity();
    w.block<3, 3>(0, 0) = rot[j].toRotationMatrix();
    w.block<3, 1>(0, 3) = pos[j];
    out[j] = w * character.inverse_bind[j];
  }
}

std::vector<Eigen::Vector3f> skin_positions(const SkinnedMesh& mesh,
                                            const std::vector<Eigen::Matrix4f>& skinning) {
  std::vector<Eigen::Vector3f> out(mesh.positions.size());
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
    for (int k = 0; k < 4; ++k)
      if (mesh.weights[v][k] != 0) m += mesh.weights[v][k] * skinning[mesh.joints[v][k]];
    out[v] = (m * mesh.positions[v].homogeneous()).head<3>();
  }
  return out;
}

float character_height(const Character& character) {
  const Motion rest = rest_motion(character);
  float lo = INFINITY, hi = -INFINITY;
  if (character.has_mesh()) {
    std::vector<Eigen::Matrix4f> skin;
    skinning_matrices(character, rest, 0, skin);
    for (const auto& mesh : character.meshes)
      for (const auto& p : skin_positions(mesh, skin)) {
        lo = std::min(lo, p.y());
        hi = std::max(hi, p.y());
      }
  } else {
    for (const auto& p : world_positions(rest)) {
      lo = std::min(lo, p.y());
      hi = std::max(hi, p.y());
    }
  }
  return hi > lo ? hi - lo : 0.0f;
}

}  // namespace saae
