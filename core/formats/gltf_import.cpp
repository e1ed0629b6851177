// core/formats/gltf_import.cpp: glTF 2.0 -> Motion (see core/formats/gltf.h).
//
// Sections: animation tracks and their sampling; the Motion; loading files.
// Reading accessors, node transforms, the skeleton's nodes and a file's
// bytes are shared with the character loader (core/formats/gltf_reader.h).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/formats/gltf.h"
#include "core/formats/gltf_reader.h"

namespace saae {

namespace {

using namespace gltf_read;

// ---------------------------------------------------------------------------
// Animation tracks

enum class Interp { Linear, Step, Cubic };

struct Track {
  std::vector<float> times;
  std::vector<float> values;  // per key (CUBICSPLINE: in-tangent, value, out-tangent)
  int comps = 0;
  Interp interp = Interp::Linear;
};

Track read_track(const Reader& rd, int animation, int sampler_index, int comps,
                 const std::string& what) {
  const tinygltf::Animation& anim = rd.model.animations[animation];
  if (sampler_index < 0 || sampler_index >= static_cast<int>(anim.samplers.size()))
    rd.fail(what + " uses sampler " + std::to_string(sampler_index) + ", which does not exist");
  const tinygltf::AnimationSampler& s = anim.samplers[sampler_index];
  Track t;
  t.comps = comps;
  if (s.interpolation == "LINEAR" || s.interpolation.empty())
    t.interp = Interp::Linear;
  else if (s.interpolation == "STEP")
    t.interp = Interp::Step;
  else if (s.interpolation == "CUBICSPLINE")
    t.interp = Interp::Cubic;
  else
    rd.fail(what + " has unknown interpolation '" + s.interpolation + "'");
  t.times = rd.floats(s.input, TINYGLTF_TYPE_SCALAR, what + " times");
  const int type = comps == 4 ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3;
  t.values = rd.floats(s.output, type, what + " values");
  const size_t keys = t.times.size();
  if (keys == 0) rd.fail(what + " has no keyframes");
  const size_t per_key = t.interp == Interp::Cubic ? 3 : 1;
  if (t.values.size() != keys * per_key * comps)
    rd.fail(what + " has " + std::to_string(t.values.size() / comps) + " values for " +
            std::to_string(keys) + " key times" +
            (per_key == 3 ? " (CUBICSPLINE needs three per key)" : ""));
  for (size_t k = 1; k < keys; ++k)
    if (!(t.times[k] > t.times[k - 1]))
      rd.fail(what + " key times do not increase at key " + std::to_string(k));
  return t;
}

// The track's value at time `t` (clamped to its keys), into `out[comps]`.
void sample(const Track& tr, double t, double* out) {
  const int C = tr.comps;
  const size_t keys = tr.times.size();
  const size_t stride = tr.interp == Interp::Cubic ? 3 : 1;
  auto value = [&](size_t k, int c) {
    return static_cast<double>(tr.values[(k * stride + (stride == 3 ? 1 : 0)) * C + c]);
  };
  auto rotation = [&](const double* q) {
    if (C == 4) {
      const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      for (int c = 0; c < 4; ++c) out[c] = n > 0 ? q[c] / n : (c == 3 ? 1.0 : 0.0);
    } else {
      for (int c = 0; c < C; ++c) out[c] = q[c];
    }
  };
  double v[4];
  if (keys == 1 || t <= tr.times[0] || t >= tr.times[keys - 1]) {
    const size_t k = (keys == 1 || t <= tr.times[0]) ? 0 : keys - 1;
    for (int c = 0; c < C; ++c) v[c] = value(k, c);
    rotation(v);
    return;
  }
  const size_t k = static_cast<size_t>(
                       std::upper_bound(tr.times.begin(), tr.times.end(), static_cast<float>(t)) -
                       tr.times.begin()) -
                   1;
  const double t0 = tr.times[k], t1 = tr.times[std::min(k + 1, keys - 1)];
  const double u = t1 > t0 ? std::clamp((t - t0) / (t1 - t0), 0.0, 1.0) : 0.0;
  if (tr.interp == Interp::Step || k + 1 >= keys) {
    for (int c = 0; c < C; ++c) v[c] = value(k, c);
  } else if (tr.interp == Interp::Linear) {
    if (C == 4) {
      // The spec's LINEAR for rotations is spherical (the shorter arc).
      const Eigen::Quaterniond a(value(k, 3), value(k, 0), value(k, 1), value(k, 2));
      const Eigen::Quaterniond b(value(k + 1, 3), value(k + 1, 0), value(k + 1, 1),
                                 value(k + 1, 2));
      const Eigen::Quaterniond q = a.normalized().slerp(u, b.normalized());
      v[0] = q.x(), v[1] = q.y(), v[2] = q.z(), v[3] = q.w();
    } else {
      for (int c = 0; c < C; ++c) v[c] = (1 - u) * value(k, c) + u * value(k + 1, c);
    }
  } else {
    // Cubic Hermite spline with tangents scaled by the key interval, as the
    // glTF spec (Appendix C) defines CUBICSPLINE.
    const double d = t1 - t0;
    const double u2 = u * u, u3 = u2 * u;
    for (int c = 0; c < C; ++c) {
      const double p0 = value(k, c), p1 = value(k + 1, c);
      const double m0 = d * tr.values[((k * 3) + 2) * C + c];      // out-tangent of key k
      const double m1 = d * tr.values[((k + 1) * 3 + 0) * C + c];  // in-tangent of key k + 1
      v[c] = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 +
             (u3 - u2) * m1;
    }
  }
  rotation(v);
}

// ---------------------------------------------------------------------------
// The Motion

std::optional<std::vector<Channel>> extras_channels(const tinygltf::Node& n) {
  if (!n.extras.IsObject() || !n.extras.Has("bvh")) return std::nullopt;
  const tinygltf::Value& bvh = n.extras.Get("bvh");
  if (!bvh.IsObject() || !bvh.Has("channels")) return std::nullopt;
  const tinygltf::Value& ch = bvh.Get("channels");
  if (!ch.IsArray()) return std::nullopt;
  std::vector<Channel> out;
  for (size_t i = 0; i < ch.ArrayLen(); ++i) {
    if (!ch.Get(static_cast<int>(i)).IsString()) return std::nullopt;
    const std::string& s = ch.Get(static_cast<int>(i)).Get<std::string>();
    bool known = false;
    for (int c = 0; c < 6; ++c)
      if (s == channel_name(static_cast<Channel>(c))) {
        out.push_back(static_cast<Channel>(c));
        known = true;
      }
    if (!known) return std::nullopt;
  }
  return out;
}

std::optional<Eigen::Vector3d> extras_end_site(const tinygltf::Node& n) {
  if (!n.extras.IsObject() || !n.extras.Has("bvh")) return std::nullopt;
  const tinygltf::Value& bvh = n.extras.Get("bvh");
  if (!bvh.IsObject() || !bvh.Has("end_site")) return std::nullopt;
  const tinygltf::Value& e = bvh.Get("end_site");
  if (!e.IsArray() || e.ArrayLen() != 3) return std::nullopt;
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!e.Get(i).IsNumber()) return std::nullopt;
    v[i] = e.Get(i).GetNumberAsDouble();
  }
  return v;
}

double asset_number(const tinygltf::Model& m, const char* key) {
  if (m.asset.extras.IsObject() && m.asset.extras.Has(key) && m.asset.extras.Get(key).IsNumber())
    return m.asset.extras.Get(key).GetNumberAsDouble();
  return 0.0;
}

Motion build_motion(const Reader& rd, const GltfImportOptions& options) {
  const tinygltf::Model& m = rd.model;
  if (m.skins.empty())
    rd.fail("no skin: SAAE reads skeletal animation, and this file has no skinned skeleton");
  if (m.animations.empty()) rd.fail("no animation: the file has a skeleton but nothing moves it");
  const SkeletonNodes sn = skeleton_nodes(rd);
  const int J = static_cast<int>(sn.order.size());
  std::map<int, int> joint_of;  // node -> joint index
  for (int j = 0; j < J; ++j) joint_of[sn.order[j]] = j;

  // Tracks of the first animation on the skeleton's nodes.
  std::vector<std::optional<Track>> trans(J), rot(J);
  const tinygltf::Animation& anim = m.animations[0];
  const std::set<int> above(sn.ancestors.begin(), sn.ancestors.end());
  for (size_t c = 0; c < anim.channels.size(); ++c) {
    const tinygltf::AnimationChannel& ch = anim.channels[c];
    const std::string what = "animation 0 channel " + std::to_string(c);
    if (ch.target_path == "weights") continue;  // morph targets do not move joints
    if (above.count(ch.target_node))
      rd.fail(what + " animates node " + std::to_string(ch.target_node) +
              " above the skeleton's root, which SAAE cannot bake into the root");
    const auto it = joint_of.find(ch.target_node);
    if (it == joint_of.end()) continue;  // animates something other than the skeleton
    const int j = it->second;
    if (ch.target_path == "translation")
      trans[j] = read_track(rd, 0, ch.sampler, 3, what);
    else if (ch.target_path == "rotation")
      rot[j] = read_track(rd, 0, ch.sampler, 4, what);
    else if (ch.target_path == "scale") {
      const Track s = read_track(rd, 0, ch.sampler, 3, what);
      for (size_t k = 0; k < s.values.size(); k += 3)
        if (!unit_scale(Eigen::Vector3d(s.values[k], s.values[k + 1], s.values[k + 2])))
          rd.fail(what + " scales joint '" + m.nodes[ch.target_node].name +
                  "'; SAAE motions have no scale");
    } else {
      rd.fail(what + " has unknown target path '" + ch.target_path + "'");
    }
  }

  // The sampling grid: from the first key to the last, at the given rate or
  // at the median key interval (snapped to a whole number of frames per
  // second when within 1%, since exporters write float times).
  std::vector<float> all;
  for (int j = 0; j < J; ++j)
    for (const auto* t : {&trans[j], &rot[j]})
      if (*t) all.insert(all.end(), (*t)->times.begin(), (*t)->times.end());
  if (all.empty()) rd.fail("the first animation does not move the skeleton of the first skin");
  std::sort(all.begin(), all.end());
  const double t_first = all.front(), t_last = all.back();
  double dt = 0.0;
  if (options.fps > 0) {
    dt = 1.0 / options.fps;
  } else {
    std::vector<double> gaps;
    for (size_t i = 1; i < all.size(); ++i)
      if (all[i] - all[i - 1] > 1e-6) gaps.push_back(static_cast<double>(all[i]) - all[i - 1]);
    if (gaps.empty()) {
      dt = 1.0 / 30.0;
    } else {
      std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
      const double fps = 1.0 / gaps[gaps.size() / 2];
      const double whole = std::round(fps);
      dt = (whole > 0 && std::abs(fps - whole) <= 0.01 * whole) ? 1.0 / whole : 1.0 / fps;
      // A file SAAE wrote states its exact frame time; prefer it when it
      // agrees with the keys, so BVH -> glTF -> BVH keeps the Frame Time.
      const double stated = asset_number(m, "frame_time");
      if (stated > 0 && std::abs(stated - dt) <= 0.01 * dt) dt = stated;
    }
  }
  // In double before any conversion: a key at time 1e30 would overflow int.
  const double span = std::floor((static_cast<double>(t_last) - t_first) / dt + 0.5) + 1;
  if (!(span * std::max(J, 1) <= static_cast<double>(kMaxMotionSamples)))
    rd.fail("the animation would be " + std::to_string(span) + " frames of " + std::to_string(J) +
            " joints, more than the " + std::to_string(kMaxMotionSamples) +
            " frame-joint samples SAAE reads");
  const int frames = static_cast<int>(span);

  // Static nodes above the root (Blender's "Armature") are baked in: their
  // rotation and translation into the root, a uniform scale into every
  // translation.
  const AboveRoot baked = above_root(rd, sn);

  Motion motion;
  motion.frames = frames;
  motion.frame_time = static_cast<float>(dt);
  motion.rotations.resize(static_cast<size_t>(frames) * J);
  motion.translations.resize(static_cast<size_t>(frames) * J);
  motion.skeleton.joints.resize(J);
  for (int j = 0; j < J; ++j) {
    const int node = sn.order[j];
    const tinygltf::Node& n = m.nodes[node];
    const Trs rest = joint_rest(rd, node, "; SAAE motions have no scale");
    Joint& jt = motion.skeleton.joints[j];
    jt.name = joint_name(m, node);
    jt.parent = sn.parent[j];
    for (int f = 0; f < frames; ++f) {
      const double t = std::min(t_first + f * dt, t_last);
      double v[4];
      Eigen::Vector3d tr = rest.t;
      Eigen::Quaterniond q = rest.r;
      if (trans[j]) {
        sample(*trans[j], t, v);
        tr = Eigen::Vector3d(v[0], v[1], v[2]);
      }
      if (rot[j]) {
        sample(*rot[j], t, v);
        q = Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
      }
      bake_above(baked, jt.parent < 0, tr, q);
      motion.translation(f, j) = tr.cast<float>();
      motion.rotation(f, j) = q.normalized().cast<float>();
    }
    Eigen::Vector3d offset = rest.t;
    Eigen::Quaterniond rest_rotation = rest.r;  // SAAE motions keep no rest rotation
    bake_above(baked, jt.parent < 0, offset, rest_rotation);
    jt.offset = offset.cast<float>();
    if (const auto e = extras_end_site(n)) {
      jt.has_end_site = true;
      jt.end_site = (baked.s * *e).cast<float>();
    }

    // Channels: the BVH layout SAAE stored, or the conventional one. A joint
    // whose translation moves needs position channels; one whose translation
    // is constant and has none takes that constant as its offset.
    const auto stored = extras_channels(n);
    if (stored)
      jt.channels = *stored;
    else if (jt.parent < 0)
      jt.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition,
                     Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
    else
      jt.channels = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
    bool constant = true;
    for (int f = 1; f < frames && constant; ++f)
      constant =
          (motion.translation(f, j) - motion.translation(0, j)).cwiseAbs().maxCoeff() <= 1e-6f;
    if (!motion.skeleton.has_position_channels(j)) {
      if (constant) {
        jt.offset = motion.translation(0, j);
        for (int f = 0; f < frames; ++f) motion.translation(f, j) = jt.offset;
      } else {
        jt.channels.insert(jt.channels.begin(),
                           {Channel::Xposition, Channel::Yposition, Channel::Zposition});
      }
    }
  }
  return motion;
}

}  // namespace

Motion parse_gltf(std::string_view bytes, const std::string& name, const std::string& base_dir,
                  const GltfImportOptions& options) {
  const tinygltf::Model model = load_model(bytes, name, base_dir);
  return build_motion(Reader{model, name}, options);
}

Motion load_gltf(const std::string& path, const GltfImportOptions& options) {
  const std::string bytes = read_file(path);
  std::string dir = std::filesystem::path(path).parent_path().string();
  return parse_gltf(bytes, path, dir.empty() ? "." : dir, options);
}

GltfInfo inspect_gltf(const std::string& path, const GltfImportOptions& options) {
  const std::string bytes = read_file(path);
  std::string dir = std::filesystem::path(path).parent_path().string();
  const tinygltf::Model model = load_model(bytes, path, dir.empty() ? "." : dir);
  GltfInfo info;
  info.motion = build_motion(Reader{model, path}, options);
  info.generator = model.asset.generator;
  if (model.asset.extras.IsObject() && model.asset.extras.Has("source_units") &&
      model.asset.extras.Get("source_units").IsString())
    info.source_units = model.asset.extras.Get("source_units").Get<std::string>();
  info.source_scale = static_cast<float>(asset_number(model, "scale"));
  info.nodes = static_cast<int>(model.nodes.size());
  info.skins = static_cast<int>(model.skins.size());
  info.meshes = static_cast<int>(model.meshes.size());
  info.animations = static_cast<int>(model.animations.size());
  info.channels = static_cast<int>(model.animations[0].channels.size());
  for (const auto& mesh : model.meshes)
    for (const auto& p : mesh.primitives) {
      const auto it = p.attributes.find("POSITION");
      if (it != p.attributes.end() && it->second >= 0 &&
          it->second < static_cast<int>(model.accessors.size()))
        info.vertices += static_cast<int>(model.accessors[it->second].count);
    }
  std::set<std::string> kinds;
  for (const auto& s : model.animations[0].samplers)
    kinds.insert(s.interpolation.empty() ? "LINEAR" : s.interpolation);
  for (const auto& k : kinds) info.interpolation += (info.interpolation.empty() ? "" : "+") + k;
  return info;
}

}  // namespace saae