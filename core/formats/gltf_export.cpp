// core/formats/gltf_export.cpp: Motion -> glTF 2.0 (see core/formats/gltf.h).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/formats/gltf.h"
#include "core/formats/gltf_buffer.h"
#include "core/formats/tinygltf_config.h"
#include "core/motion/bone_mesh.h"

namespace saae {

float skeleton_extent(const Skeleton& skeleton) {
  if (skeleton.joints.empty()) return 0.0f;
  const std::vector<Eigen::Vector3f> rest = rest_world_positions(skeleton, 1.0f);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = Eigen::Vector3f::Constant(std::numeric_limits<float>::lowest());
  auto grow = [&](const Eigen::Vector3f& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const Joint& jt = skeleton.joints[j];
    if (jt.parent >= 0 || skeleton.joint_count() == 1) grow(rest[j]);
    if (jt.has_end_site) grow(rest[j] + jt.end_site);
  }
  if (lo.x() > hi.x()) return 0.0f;  // a lone root with nothing below it
  return (hi - lo).maxCoeff();
}

SourceUnits units_for_scale(float scale) {
  // Function-local constant table of the units mocap files come in.
  struct Named {
    const char* name;
    float scale;
  };
  static constexpr Named table[] = {
      {"metres", 1.0f}, {"centimetres", 0.01f}, {"millimetres", 0.001f}, {"inches", 0.0254f}};
  for (const Named& n : table)
    if (std::abs(scale - n.scale) <= 1e-6f * n.scale) return {n.name, n.scale};
  return {"custom", scale};
}

SourceUnits detect_source_units(const Skeleton& skeleton) {
  return units_for_scale(skeleton_extent(skeleton) > 3.0f ? 0.01f : 1.0f);
}

bool is_gltf_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".glb" || ext == ".gltf";
}

namespace {

tinygltf::Value channels_value(const Joint& jt) {
  tinygltf::Value::Array names;
  for (Channel c : jt.channels) names.emplace_back(std::string(channel_name(c)));
  return tinygltf::Value(std::move(names));
}

tinygltf::Value vec3_value(const Eigen::Vector3f& v) {
  tinygltf::Value::Array a;
  for (int i = 0; i < 3; ++i) a.emplace_back(static_cast<double>(v[i]));
  return tinygltf::Value(std::move(a));
}

void add_mesh(tinygltf::Model& model, BufferWriter& out, const Skeleton& skeleton, float scale,
              float extent) {
  const BoneMesh mesh = make_bone_mesh(skeleton, scale, extent);
  if (mesh.positions.empty()) return;  // a single joint has no bones to draw
  std::vector<float> pos, nrm, wts;
  std::vector<std::uint16_t> jts;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    for (int c = 0; c < 3; ++c) pos.push_back(mesh.positions[i][c]);
    for (int c = 0; c < 3; ++c) nrm.push_back(mesh.normals[i][c]);
    for (int c = 0; c < 4; ++c) jts.push_back(mesh.joints[i][c]);
    for (int c = 0; c < 4; ++c) wts.push_back(mesh.weights[i][c]);
  }
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] =
      out.floats(pos, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["NORMAL"] =
      out.floats(nrm, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["JOINTS_0"] = out.accessor(
      out.view(jts.data(), jts.size() * sizeof(std::uint16_t), TINYGLTF_TARGET_ARRAY_BUFFER),
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, mesh.joints.size());
  prim.attributes["WEIGHTS_0"] =
      out.floats(wts, TINYGLTF_TYPE_VEC4, 4, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (mesh.positions.size() <= 65535) {
    std::vector<std::uint16_t> idx(mesh.indices.begin(), mesh.indices.end());
    prim.indices =
        out.accessor(out.view(idx.data(), idx.size() * sizeof(std::uint16_t),
                              TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, idx.size());
  } else {
    prim.indices = out.accessor(
        out.view(mesh.indices.data(), mesh.indices.size() * sizeof(std::uint32_t),
                 TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
        TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, mesh.indices.size());
  }
  tinygltf::Material mat;
  mat.name = "bone";
  mat.pbrMetallicRoughness.baseColorFactor = {0.72, 0.74, 0.78, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.6;
  model.materials.push_back(mat);
  prim.material = 0;

  tinygltf::Mesh m;
  m.name = "bones";
  m.primitives.push_back(prim);
  model.meshes.push_back(m);
  // A skinned mesh node sits at the scene root with no transform of its own:
  // the spec ignores both for skinned meshes, and the validator warns.
  tinygltf::Node node;
  node.name = "body";
  node.mesh = 0;
  node.skin = 0;
  model.nodes.push_back(node);
  model.scenes[0].nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
}

tinygltf::Model build_model(const Motion& motion, const GltfExportOptions& options) {
  const Skeleton& sk = motion.skeleton;
  const int J = sk.joint_count();
  if (J == 0) throw Error("the motion has no joints");
  if (motion.frames <= 0) throw Error("the motion has no frames");
  if (!(motion.frame_time > 0)) throw Error("the motion's frame time is not positive");
  if (J > 65535)
    throw Error("the skeleton has more joints than glTF joint indices can name here (65535)");
  for (int j = 1; j < J; ++j)
    if (sk.joints[j].parent < 0)
      throw Error("the skeleton has more than one root (joint '" + sk.joints[j].name +
                  "'); a glTF skin needs one");
  if (motion.rotations.size() != static_cast<size_t>(motion.frames) * J ||
      motion.translations.size() != static_cast<size_t>(motion.frames) * J)
    throw Error("the motion's arrays do not match its frames and joints");
  if (!(options.scale >= 0) || !std::isfinite(options.scale))
    throw Error("the scale must be a positive number of metres per unit");

  const float extent = skeleton_extent(sk);
  const SourceUnits units =
      options.scale > 0 ? units_for_scale(options.scale) : detect_source_units(sk);
  const float s = units.scale;

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "SAAE Studio";
  {
    tinygltf::Value::Object extras;
    extras["source_units"] = tinygltf::Value(units.name);
    extras["scale"] = tinygltf::Value(static_cast<double>(s));
    extras["frames"] = tinygltf::Value(motion.frames);
    extras["frame_time"] = tinygltf::Value(static_cast<double>(motion.frame_time));
    model.asset.extras = tinygltf::Value(std::move(extras));
  }
  model.buffers.emplace_back();
  model.scenes.emplace_back();
  model.scenes[0].name = "scene";
  model.scenes[0].nodes.push_back(0);
  model.defaultScene = 0;
  BufferWriter out{model};

  // Joint nodes: index j is joint j, in the rest pose (offset, no rotation).
  for (int j = 0; j < J; ++j) {
    const Joint& jt = sk.joints[j];
    tinygltf::Node node;
    node.name = jt.name.empty() ? "joint" + std::to_string(j) : jt.name;
    const Eigen::Vector3f t = jt.offset * s;
    if (!t.isZero(0.0f)) node.translation = {t.x(), t.y(), t.z()};
    tinygltf::Value::Object bvh;
    bvh["channels"] = channels_value(jt);
    if (jt.has_end_site) bvh["end_site"] = vec3_value(jt.end_site * s);
    tinygltf::Value::Object extras;
    extras["bvh"] = tinygltf::Value(std::move(bvh));
    node.extras = tinygltf::Value(std::move(extras));
    model.nodes.push_back(node);
    if (jt.parent >= 0) model.nodes[jt.parent].children.push_back(j);
  }

  // The skin: every joint, bound in the rest pose. Rest world rotations are
  // the identity, so each inverse bind matrix is a translation by minus the
  // rest world position (column-major, as glTF stores matrices).
  const std::vector<Eigen::Vector3f> rest = rest_world_positions(sk, s);
  std::vector<float> ibm;
  for (int j = 0; j < J; ++j) {
    Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
    m.block<3, 1>(0, 3) = -rest[j];
    for (int k = 0; k < 16; ++k) ibm.push_back(m.data()[k]);
  }
  tinygltf::Skin skin;
  skin.name = "skeleton";
  skin.skeleton = 0;
  for (int j = 0; j < J; ++j) skin.joints.push_back(j);
  skin.inverseBindMatrices = out.floats(ibm, TINYGLTF_TYPE_MAT4, 16, false);
  model.skins.push_back(skin);

  // The animation. One time accessor serves every sampler.
  tinygltf::Animation anim;
  anim.name = options.name.empty() ? "motion" : options.name;
  std::vector<float> times(motion.frames);
  for (int f = 0; f < motion.frames; ++f)
    times[f] = static_cast<float>(static_cast<double>(f) * motion.frame_time);
  const int input = out.floats(times, TINYGLTF_TYPE_SCALAR, 1, true);
  auto add_channel = [&](int joint, const char* path, int output) {
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = output;
    sampler.interpolation = "LINEAR";
    anim.samplers.push_back(sampler);
    tinygltf::AnimationChannel ch;
    ch.sampler = static_cast<int>(anim.samplers.size()) - 1;
    ch.target_node = joint;
    ch.target_path = path;
    anim.channels.push_back(ch);
  };
  // A translation that never leaves the offset needs no channel; tolerate
  // float noise of a millionth of the skeleton's size.
  const float still = 1e-6f * std::max(extent, 1e-6f);
  for (int j = 0; j < J; ++j) {
    bool moves = j == 0;
    for (int f = 0; f < motion.frames && !moves; ++f)
      moves = (motion.translation(f, j) - sk.joints[j].offset).cwiseAbs().maxCoeff() > still;
    if (moves) {
      std::vector<float> t;
      for (int f = 0; f < motion.frames; ++f)
        for (int c = 0; c < 3; ++c) t.push_back(motion.translation(f, j)[c] * s);
      add_channel(j, "translation", out.floats(t, TINYGLTF_TYPE_VEC3, 3, false));
    }
    // Unit quaternions, normalised in double, each on the hemisphere of the
    // one before so that interpolation between frames takes the short way.
    std::vector<float> q;
    Eigen::Quaterniond prev = Eigen::Quaterniond::Identity();
    for (int f = 0; f < motion.frames; ++f) {
      Eigen::Quaterniond r = motion.rotation(f, j).cast<double>();
      if (!(r.norm() > 1e-12) || !r.coeffs().allFinite())
        throw Error("joint '" + sk.joints[j].name + "' has a degenerate rotation on frame " +
                    std::to_string(f));
      r.normalize();
      if (f > 0 && r.dot(prev) < 0) r.coeffs() = -r.coeffs();
      prev = r;
      for (int c = 0; c < 4; ++c) q.push_back(static_cast<float>(r.coeffs()[c]));  // x y z w
    }
    add_channel(j, "rotation", out.floats(q, TINYGLTF_TYPE_VEC4, 4, false));
  }
  model.animations.push_back(anim);

  if (options.mesh) add_mesh(model, out, sk, s, extent);
  // The GLB BIN chunk and a data URI both want whole 4-byte words.
  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) & ~size_t{3}, 0);
  return model;
}

}  // namespace

std::string write_gltf(const Motion& motion, const GltfExportOptions& options, bool binary) {
  const tinygltf::Model model = build_model(motion, options);
  tinygltf::TinyGLTF writer;
  std::ostringstream stream;
  if (!writer.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/!binary, binary))
    throw Error("tinygltf could not serialise the glTF model");
  return stream.str();
}

void save_gltf(const std::string& path, const Motion& motion, const GltfExportOptions& options) {
  if (!is_gltf_path(path)) throw Error(path + ": a glTF file name must end in .glb or .gltf");
  std::string ext = std::filesystem::path(path).extension().string();
  const bool binary = ext.size() == 4 && (ext[3] == 'b' || ext[3] == 'B');
  std::string bytes;
  try {
    bytes = write_gltf(motion, options, binary);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  write_file_atomic(path, bytes);
}

}  // namespace saae
