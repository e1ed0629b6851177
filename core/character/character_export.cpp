// core/character/character_export.cpp: see core/character/character_export.h.
#include "core/character/character_export.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/formats/gltf.h"
#include "core/formats/gltf_buffer.h"
#include "core/formats/gltf_reader.h"

namespace saae {

namespace {

// Every buffer folded into the first, so that a GLB's one BIN chunk holds
// them all and no external .bin is left behind.
void merge_buffers(tinygltf::Model& m) {
  if (m.buffers.empty()) m.buffers.emplace_back();
  std::vector<size_t> base(m.buffers.size(), 0);
  for (size_t b = 1; b < m.buffers.size(); ++b) {
    std::vector<unsigned char>& into = m.buffers[0].data;
    into.resize((into.size() + 3) & ~size_t{3}, 0);
    base[b] = into.size();
    into.insert(into.end(), m.buffers[b].data.begin(), m.buffers[b].data.end());
  }
  for (auto& bv : m.bufferViews)
    if (bv.buffer > 0 && bv.buffer < static_cast<int>(m.buffers.size())) {
      bv.byteOffset += base[bv.buffer];
      bv.buffer = 0;
    }
  m.buffers.resize(1);
  m.buffers[0].uri.clear();
}

// Every image inside the buffer, by a bufferView: a data URI's bytes (kept
// encoded by the reader) or an external file's, read from beside the
// character's file.
void embed_images(tinygltf::Model& m, const std::string& dir, BufferWriter& out) {
  for (size_t i = 0; i < m.images.size(); ++i) {
    tinygltf::Image& img = m.images[i];
    if (img.bufferView >= 0 && img.uri.empty()) {
      img.image.clear();
      continue;
    }
    std::string bytes;
    if (!img.image.empty()) {
      bytes.assign(img.image.begin(), img.image.end());
    } else if (!img.uri.empty()) {
      bytes = read_file((std::filesystem::path(dir) / gltf_read::uri_to_path(img.uri)).string());
      if (img.mimeType.empty()) img.mimeType = gltf_read::mime_of_uri(img.uri);
    }
    if (bytes.empty())
      throw Error("image " + std::to_string(i) + " ('" + img.name + "') has no data to embed");
    img.bufferView = out.view(bytes.data(), bytes.size(), 0);
    if (img.mimeType.empty()) img.mimeType = "image/png";
    img.uri.clear();
    img.image.clear();
  }
}

}  // namespace

std::string write_character_gltf(const Character& c, const Motion& motion,
                                 const CharacterExportOptions& options, bool binary) {
  if (motion.joint_count() != c.joint_count())
    throw Error(c.path + ": the motion has " + std::to_string(motion.joint_count()) +
                " joints, the character " + std::to_string(c.joint_count()));
  if (c.joint_nodes.empty() || c.joint_nodes[0] < 0) {
    GltfExportOptions o;
    o.name = options.animation_name;
    return write_gltf(motion, o, binary);
  }
  const std::string bytes = read_file(c.path);
  std::string dir = std::filesystem::path(c.path).parent_path().string();
  tinygltf::Model m = gltf_read::load_model(bytes, c.path, dir.empty() ? "." : dir);
  if (m.nodes.size() <=
      static_cast<size_t>(*std::max_element(c.joint_nodes.begin(), c.joint_nodes.end())))
    throw Error(c.path + ": the file has changed since the character was loaded");
  m.animations.clear();
  merge_buffers(m);
  BufferWriter out{m};
  embed_images(m, dir.empty() ? "." : dir, out);

  const int F = motion.frames, J = motion.joint_count();
  std::vector<float> times(F);
  for (int f = 0; f < F; ++f)
    times[f] = static_cast<float>(f * static_cast<double>(motion.frame_time));
  const int input = out.floats(times, TINYGLTF_TYPE_SCALAR, 1, /*bounds=*/true);
  tinygltf::Animation anim;
  anim.name = options.animation_name;
  const Eigen::Quaternionf above_inv = c.above_rotation.conjugate();
  auto channel = [&](int node, const char* path, const std::vector<float>& values, int type,
                     int comps) {
    tinygltf::AnimationSampler s;
    s.input = input;
    s.output = out.floats(values, type, comps, false);
    s.interpolation = "LINEAR";
    anim.samplers.push_back(s);
    tinygltf::AnimationChannel ch;
    ch.sampler = static_cast<int>(anim.samplers.size()) - 1;
    ch.target_node = node;
    ch.target_path = path;
    anim.channels.push_back(ch);
  };
  for (int j = 0; j < J; ++j) {
    const bool root = c.skeleton.joints[j].parent < 0;
    std::vector<float> q, t;
    bool moves = false;
    for (int f = 0; f < F; ++f) {
      Eigen::Quaternionf r = motion.rotation(f, j);
      Eigen::Vector3f x = motion.translation(f, j);
      if (root) {
        r = above_inv * r;
        x = above_inv * (x - c.above_translation);
      }
      x /= c.above_scale;
      if (f > 0 && q.size() >= 4) {
        // Keep each key on the hemisphere of the one before, so that LINEAR
        // slerps the short way.
        const Eigen::Quaternionf prev(q[q.size() - 1], q[q.size() - 4], q[q.size() - 3],
                                      q[q.size() - 2]);
        if (prev.dot(r) < 0) r.coeffs() = -r.coeffs();
      }
      for (int k = 0; k < 4; ++k) q.push_back(r.coeffs()[k]);  // x y z w
      for (int k = 0; k < 3; ++k) t.push_back(x[k]);
      moves = moves || (motion.translation(f, j) - c.skeleton.joints[j].offset).norm() >
                           1e-6f * (1 + c.skeleton.joints[j].offset.norm());
    }
    channel(c.joint_nodes[j], "rotation", q, TINYGLTF_TYPE_VEC4, 4);
    if (moves || root) channel(c.joint_nodes[j], "translation", t, TINYGLTF_TYPE_VEC3, 3);
  }
  m.animations.push_back(anim);
  m.buffers[0].data.resize((m.buffers[0].data.size() + 3) & ~size_t{3}, 0);
  m.asset.generator = "SAAE Studio";

  tinygltf::TinyGLTF writer;
  std::ostringstream stream;
  if (!writer.WriteGltfSceneToStream(&m, stream, /*prettyPrint=*/!binary, binary))
    throw Error(c.path + ": tinygltf could not serialise the animated character");
  return stream.str();
}

void save_character_gltf(const std::string& path, const Character& c, const Motion& motion,
                         const CharacterExportOptions& options) {
  if (!is_gltf_path(path)) throw Error(path + ": a glTF file name must end in .glb or .gltf");
  const std::string ext = std::filesystem::path(path).extension().string();
  const bool binary = ext.size() == 4 && (ext[3] == 'b' || ext[3] == 'B');
  write_file_atomic(path, write_character_gltf(c, motion, options, binary));
}

}  // namespace saae
