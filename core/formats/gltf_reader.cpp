// core/formats/gltf_reader.cpp: see core/formats/gltf_reader.h.
//
// Sections: reading accessors; node transforms; the skeleton; the nodes
// above it; loading bytes.
#include "core/formats/gltf_reader.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>

#include "core/base/error.h"
#include "core/motion/motion.h"

namespace saae::gltf_read {

namespace {

// Normalised integers as the spec maps them to [-1, 1] or [0, 1].
float normalised_component(const unsigned char* p, int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return std::max(v / 127.0f, -1.0f);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return *p / 255.0f;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return std::max(v / 32767.0f, -1.0f);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v / 65535.0f;
    }
    default:
      return 0.0f;  // rejected before (UNSIGNED_INT is never normalised)
  }
}

std::uint32_t unsigned_component(const unsigned char* p, int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// Where an accessor's elements are, once every size the file gives has been
// checked against the buffer it points into.
struct ElementWalk {
  const unsigned char* base = nullptr;  // null: the spec's all-zeros accessor
  size_t count = 0, stride = 0;
  int comps = 0, csize = 0, component_type = 0;
  bool normalized = false;
};

ElementWalk walk(const Reader& rd, int index, int type, const std::string& what) {
  const tinygltf::Model& model = rd.model;
  if (index < 0 || index >= static_cast<int>(model.accessors.size()))
    rd.fail(what + " refers to accessor " + std::to_string(index) + ", which does not exist");
  const tinygltf::Accessor& a = model.accessors[index];
  const std::string where = what + " (accessor " + std::to_string(index) + ")";
  if (a.type != type) rd.fail(where + " has the wrong element type");
  if (a.sparse.isSparse) rd.fail(where + " is a sparse accessor, which SAAE does not read");
  ElementWalk w;
  w.comps = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  w.csize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  w.component_type = a.componentType;
  w.normalized = a.normalized;
  w.count = a.count;
  if (w.comps <= 0 || w.csize <= 0) rd.fail(where + " has an unknown component type");
  // The count is checked before allocating: an accessor without a
  // bufferView costs no bytes in the file however large its count.
  if (a.count > static_cast<size_t>(kMaxMotionSamples))
    rd.fail(where + " claims " + std::to_string(a.count) + " elements, more than the " +
            std::to_string(kMaxMotionSamples) + " SAAE reads");
  if (a.bufferView < 0) return w;
  if (a.bufferView >= static_cast<int>(model.bufferViews.size()))
    rd.fail(where + " refers to bufferView " + std::to_string(a.bufferView) +
            ", which does not exist");
  const tinygltf::BufferView& bv = model.bufferViews[a.bufferView];
  if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model.buffers.size()))
    rd.fail(where + ": its bufferView refers to a buffer that does not exist");
  const std::vector<unsigned char>& buf = model.buffers[bv.buffer].data;
  const size_t elem = static_cast<size_t>(w.comps) * w.csize;
  w.stride = bv.byteStride ? bv.byteStride : elem;
  // Sizes come from the file: compare without sums that could wrap.
  if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset)
    rd.fail(where + ": its bufferView runs past the end of buffer " + std::to_string(bv.buffer) +
            " (" + std::to_string(buf.size()) + " bytes)");
  if (w.stride < elem)
    rd.fail(where + " has a byteStride of " + std::to_string(w.stride) + " bytes, less than its " +
            std::to_string(elem) + "-byte elements");
  if (a.count > 0 && (a.byteOffset > bv.byteLength || elem > bv.byteLength - a.byteOffset ||
                      (a.count - 1) > (bv.byteLength - a.byteOffset - elem) / w.stride))
    rd.fail(where + " runs past the end of its bufferView");
  w.base = buf.data() + bv.byteOffset + a.byteOffset;
  return w;
}

// tinygltf's image callback: keep the encoded bytes (PNG, JPEG) as they are,
// since decoding them is the renderer's business, not core's.
bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  image->width = image->height = 0;
  return true;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  for (char& c : s)
    if (c == '\n') c = ' ';
  return s;
}

std::uint32_t le32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return u[0] | (u[1] << 8) | (u[2] << 16) | (static_cast<std::uint32_t>(u[3]) << 24);
}

}  // namespace

// ---------------------------------------------------------------------------
// Reading accessors

void Reader::fail(const std::string& msg) const {
  throw Error(file + ": " + msg);
}

std::vector<float> Reader::floats(int index, int type, const std::string& what) const {
  const ElementWalk w = walk(*this, index, type, what);
  const std::string where = what + " (accessor " + std::to_string(index) + ")";
  if (w.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT && !w.normalized)
    fail(where + " holds integers that are not normalised; this data must be float");
  std::vector<float> out(w.count * w.comps, 0.0f);
  if (!w.base) return out;
  for (size_t i = 0; i < w.count; ++i) {
    const unsigned char* e = w.base + i * w.stride;
    for (int c = 0; c < w.comps; ++c)
      out[i * w.comps + c] = normalised_component(e + c * w.csize, w.component_type);
  }
  for (float v : out)
    if (!std::isfinite(v)) fail(where + " holds a value that is not finite");
  return out;
}

std::vector<std::uint32_t> Reader::uints(int index, int type, const std::string& what) const {
  const ElementWalk w = walk(*this, index, type, what);
  const std::string where = what + " (accessor " + std::to_string(index) + ")";
  if (w.normalized || (w.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                       w.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                       w.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
    fail(where + " must hold unsigned integers that are not normalised");
  std::vector<std::uint32_t> out(w.count * w.comps, 0u);
  if (!w.base) return out;
  for (size_t i = 0; i < w.count; ++i) {
    const unsigned char* e = w.base + i * w.stride;
    for (int c = 0; c < w.comps; ++c)
      out[i * w.comps + c] = unsigned_component(e + c * w.csize, w.component_type);
  }
  return out;
}

std::string_view Reader::view_bytes(int index, const std::string& what) const {
  if (index < 0 || index >= static_cast<int>(model.bufferViews.size()))
    fail(what + " refers to bufferView " + std::to_string(index) + ", which does not exist");
  const tinygltf::BufferView& bv = model.bufferViews[index];
  if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model.buffers.size()))
    fail(what + ": its bufferView refers to a buffer that does not exist");
  const std::vector<unsigned char>& buf = model.buffers[bv.buffer].data;
  if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset)
    fail(what + ": its bufferView runs past the end of its buffer");
  return {reinterpret_cast<const char*>(buf.data()) + bv.byteOffset, bv.byteLength};
}

// ---------------------------------------------------------------------------
// Node transforms

// A node's local transform as translation, rotation and scale; a matrix is
// decomposed, and refused if it shears or mirrors.
Trs node_trs(const Reader& rd, int index) {
  const tinygltf::Node& n = rd.model.nodes[index];
  const std::string who = "node " + std::to_string(index) + " ('" + n.name + "')";
  Trs x;
  if (n.matrix.size() == 16) {
    Eigen::Matrix4d m;
    for (int k = 0; k < 16; ++k) m.data()[k] = n.matrix[k];  // column-major, as Eigen
    x.t = m.block<3, 1>(0, 3);
    Eigen::Matrix3d a = m.block<3, 3>(0, 0);
    for (int c = 0; c < 3; ++c) x.s[c] = a.col(c).norm();
    if (!(x.s.minCoeff() > 1e-12)) rd.fail(who + " has a degenerate matrix");
    for (int c = 0; c < 3; ++c) a.col(c) /= x.s[c];
    if (!(a.transpose() * a).isIdentity(1e-4) || a.determinant() < 0)
      rd.fail(who + " has a matrix that shears or mirrors, which a skeleton cannot");
    x.r = Eigen::Quaterniond(a).normalized();
    return x;
  }
  if (!n.matrix.empty())
    rd.fail(who + " has a matrix of " + std::to_string(n.matrix.size()) + " numbers");
  if (n.translation.size() == 3)
    x.t = Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
  if (n.rotation.size() == 4) {
    x.r = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    if (!(x.r.norm() > 1e-6)) rd.fail(who + " has a zero rotation quaternion");
    x.r.normalize();
  }
  if (n.scale.size() == 3) x.s = Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]);
  return x;
}

Eigen::Matrix4d trs_matrix(const Trs& x) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = x.r.toRotationMatrix() * x.s.asDiagonal();
  m.block<3, 1>(0, 3) = x.t;
  return m;
}

bool unit_scale(const Eigen::Vector3d& s) {
  return (s - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff() <= 1e-3;
}

// ---------------------------------------------------------------------------
// The skeleton: the first skin's joints, closed under "the nodes between a
// joint and the joints' common root", in depth-first order.

SkeletonNodes skeleton_nodes(const Reader& rd) {
  const tinygltf::Model& m = rd.model;
  const int N = static_cast<int>(m.nodes.size());
  std::vector<int> parent(N, -1);
  for (int i = 0; i < N; ++i)
    for (int c : m.nodes[i].children) {
      if (c < 0 || c >= N)
        rd.fail("node " + std::to_string(i) + " has a child " + std::to_string(c) +
                " that does not exist");
      if (parent[c] >= 0 || c == i)
        rd.fail("node " + std::to_string(c) + " has more than one parent");
      parent[c] = i;
    }
  auto path_up = [&](int node) {
    std::vector<int> path;
    for (int k = node; k >= 0; k = parent[k]) {
      if (static_cast<int>(path.size()) > N) rd.fail("the node hierarchy has a cycle");
      path.push_back(k);
    }
    return path;
  };
  const tinygltf::Skin& skin = m.skins[0];
  if (skin.joints.empty()) rd.fail("the first skin has no joints");
  for (int j : skin.joints)
    if (j < 0 || j >= N)
      rd.fail("the first skin names joint node " + std::to_string(j) + ", which does not exist");

  // The common root: the first node on the first joint's way up that every
  // joint passes through.
  std::vector<std::set<int>> up;
  for (int j : skin.joints) {
    const std::vector<int> p = path_up(j);
    up.emplace_back(p.begin(), p.end());
  }
  int root = -1;
  for (int k : path_up(skin.joints[0])) {
    bool common = true;
    for (const auto& s : up) common = common && s.count(k);
    if (common) {
      root = k;
      break;
    }
  }
  if (root < 0) rd.fail("the first skin's joints have no common root node");

  std::set<int> members;
  for (int j : skin.joints)
    for (int k = j; k != root; k = parent[k]) members.insert(k);
  members.insert(root);

  SkeletonNodes out;
  std::vector<std::pair<int, int>> stack{{root, -1}};  // (node, parent's joint index)
  while (!stack.empty()) {
    const auto [node, p] = stack.back();
    stack.pop_back();
    out.order.push_back(node);
    out.parent.push_back(p);
    const int me = static_cast<int>(out.order.size()) - 1;
    const auto& kids = m.nodes[node].children;
    for (auto it = kids.rbegin(); it != kids.rend(); ++it)
      if (members.count(*it)) stack.push_back({*it, me});
  }
  for (int k = parent[root]; k >= 0; k = parent[k]) out.ancestors.insert(out.ancestors.begin(), k);
  return out;
}

// ---------------------------------------------------------------------------
// The nodes above the skeleton

AboveRoot above_root(const Reader& rd, const SkeletonNodes& sn) {
  Eigen::Matrix4d above_m = Eigen::Matrix4d::Identity();
  for (int k : sn.ancestors) above_m = above_m * trs_matrix(node_trs(rd, k));
  Eigen::Matrix3d a3 = above_m.block<3, 3>(0, 0);
  const double s_above = a3.col(0).norm();
  if (!(s_above > 1e-12) || std::abs(a3.col(1).norm() - s_above) > 1e-4 * s_above ||
      std::abs(a3.col(2).norm() - s_above) > 1e-4 * s_above)
    rd.fail("the nodes above the skeleton scale it unevenly, which SAAE cannot bake in");
  a3 /= s_above;
  if (!(a3.transpose() * a3).isIdentity(1e-4) || a3.determinant() < 0)
    rd.fail("the nodes above the skeleton shear or mirror it, which SAAE cannot bake in");
  AboveRoot out;
  out.r = Eigen::Quaterniond(a3);
  out.t = above_m.block<3, 1>(0, 3);
  out.s = s_above;
  return out;
}

void bake_above(const AboveRoot& above, bool root, Eigen::Vector3d& t, Eigen::Quaterniond& r) {
  if (root) {
    t = above.t + above.s * (above.r * t);
    r = above.r * r;
  } else {
    t *= above.s;
  }
}

Trs joint_rest(const Reader& rd, int node, const std::string& why) {
  const Trs rest = node_trs(rd, node);
  if (!unit_scale(rest.s))
    rd.fail("joint node " + std::to_string(node) + " ('" + rd.model.nodes[node].name +
            "') is scaled" + why);
  return rest;
}

std::string joint_name(const tinygltf::Model& m, int node) {
  return m.nodes[node].name.empty() ? "node" + std::to_string(node) : m.nodes[node].name;
}

// ---------------------------------------------------------------------------
// Image URIs

std::string uri_to_path(const std::string& uri) {
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      out += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

std::string mime_of_uri(const std::string& uri) {
  std::string ext = std::filesystem::path(uri).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  return "";
}

// ---------------------------------------------------------------------------
// Loading bytes

tinygltf::Model load_model(std::string_view bytes, const std::string& name,
                           const std::string& base_dir) {
  std::string ext = std::filesystem::path(name).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (bytes.empty()) throw Error(name + ": the file is empty");
  if (ext == ".glb" && !glb)
    throw Error(name +
                ": not a binary glTF (GLB) file: it does not start with the magic bytes 'glTF'");
  if (bytes.size() > 0xffffffffu) throw Error(name + ": larger than glTF's 4 GiB limit");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&keep_encoded_image, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  bool ok;
  if (glb) {
    if (bytes.size() < 20)
      throw Error(name + ": truncated GLB: " + std::to_string(bytes.size()) +
                  " bytes, shorter than its headers");
    const std::uint32_t version = le32(bytes.data() + 4), length = le32(bytes.data() + 8);
    if (version != 2)
      throw Error(name + ": GLB version " + std::to_string(version) + "; only glTF 2.0 is read");
    if (length > bytes.size())
      throw Error(name + ": truncated GLB: its header declares " + std::to_string(length) +
                  " bytes but the file has " + std::to_string(bytes.size()));
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                     reinterpret_cast<const unsigned char*>(bytes.data()),
                                     static_cast<unsigned int>(bytes.size()), base_dir);
  } else {
    ok = loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                    static_cast<unsigned int>(bytes.size()), base_dir);
  }
  if (!ok)
    throw Error(name + ": not a readable glTF file: " +
                trimmed(err.empty() ? "tinygltf gave no reason" : err));
  return model;
}

}  // namespace saae::gltf_read
