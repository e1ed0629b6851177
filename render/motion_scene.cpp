#include "render/motion_scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/base/error.h"
#include "core/motion/kinematics.h"

namespace saae {

namespace {

glm::vec3 to_glm(const Eigen::Vector3f& v) {
  return {v.x(), v.y(), v.z()};
}

// World positions of the joints and of the End Sites (one per joint that has
// one, in joint order) of one frame, shifted by `offset`.
struct Pose {
  int first = 0;  // 1 when joint 0 is a reference root, which is not drawn
  std::vector<glm::vec3> joints;
  std::vector<std::pair<int, glm::vec3>> end_sites;  // (joint, End Site position)
};

Pose pose_at(const Motion& m, int frame, const glm::vec3& offset) {
  std::vector<Eigen::Vector3f> pos;
  std::vector<Eigen::Quaternionf> rot;
  forward_kinematics(m, std::clamp(frame, 0, m.frames - 1), pos, &rot);
  Pose p;
  p.first = body_root(m);
  p.joints.reserve(pos.size());
  for (const auto& q : pos) p.joints.push_back(to_glm(q) + offset);
  for (int j = 0; j < m.joint_count(); ++j)
    if (m.skeleton.joints[j].has_end_site)
      p.end_sites.emplace_back(j, to_glm(end_site_position(m, j, pos, rot)) + offset);
  return p;
}

void extend(glm::vec3& lo, glm::vec3& hi, const Pose& p) {
  for (size_t j = p.first; j < p.joints.size(); ++j)
    lo = glm::min(lo, p.joints[j]), hi = glm::max(hi, p.joints[j]);
  for (const auto& e : p.end_sites) lo = glm::min(lo, e.second), hi = glm::max(hi, e.second);
}

glm::vec3 actor_offset(const Actor& a) {
  return {a.x_offset, 0.0f, 0.0f};
}

// How far an actor's skin reaches beyond its joints, below (<= 0) and above
// (>= 0) on each axis: measured once on the character's bind pose, skinned
// on the CPU, and added to every frame's joint bounds.
struct SkinMargin {
  glm::vec3 below{0.0f}, above{0.0f};
};

SkinMargin skin_margin(const Actor& a) {
  SkinMargin out;
  if (!drawn_as_mesh(a)) return out;
  const Character& c = *a.character;
  const Motion rest = rest_motion(c, 1);
  std::vector<Eigen::Matrix4f> skinning;
  skinning_matrices(c, rest, 0, skinning);
  constexpr float kBig = std::numeric_limits<float>::max();
  glm::vec3 vlo(kBig), vhi(-kBig), jlo(kBig), jhi(-kBig);
  for (const SkinnedMesh& m : c.meshes)
    for (const Eigen::Vector3f& v : skin_positions(m, skinning))
      vlo = glm::min(vlo, to_glm(v)), vhi = glm::max(vhi, to_glm(v));
  extend(jlo, jhi, pose_at(rest, 0, glm::vec3(0.0f)));
  if (!(vlo.x <= vhi.x) || !(jlo.x <= jhi.x)) return out;
  out.below = glm::min(vlo - jlo, glm::vec3(0.0f));
  out.above = glm::max(vhi - jhi, glm::vec3(0.0f));
  return out;
}

}  // namespace

bool drawn_as_mesh(const Actor& a) {
  return a.character && a.character_mesh >= 0 && a.motion && a.character->has_mesh() &&
         a.motion->joint_count() == a.character->joint_count();
}

std::vector<glm::mat4> skinning_at(const Character& character, const Motion& motion, int frame,
                                   const glm::vec3& offset) {
  std::vector<Eigen::Matrix4f> m;
  skinning_matrices(character, motion, std::clamp(frame, 0, motion.frames - 1), m);
  std::vector<glm::mat4> out(m.size());
  for (size_t j = 0; j < m.size(); ++j) {
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row) out[j][col][row] = m[j](row, col);
    out[j][3] += glm::vec4(offset, 0.0f);
  }
  return out;
}

glm::vec3 actor_color(int i) {
  // Linear RGB; saturated enough to tell apart under the grey-blue ambient.
  static constexpr std::array<std::array<float, 3>, 6> palette{{{0.90f, 0.38f, 0.10f},
                                                                {0.12f, 0.38f, 0.85f},
                                                                {0.20f, 0.62f, 0.22f},
                                                                {0.55f, 0.22f, 0.75f},
                                                                {0.85f, 0.72f, 0.10f},
                                                                {0.80f, 0.18f, 0.30f}}};
  const auto& c = palette[static_cast<size_t>(((i % 6) + 6) % 6)];
  return {c[0], c[1], c[2]};
}

const char* actor_color_name(int i) {
  static constexpr std::array<const char*, 6> names{"orange", "blue",   "green",
                                                    "violet", "yellow", "red"};
  return names[static_cast<size_t>(((i % 6) + 6) % 6)];
}

float nice_grid_spacing(float size) {
  const float target = std::max(size, 1e-12f) / 4.0f;
  const float decade = std::pow(10.0f, std::floor(std::log10(target)));
  float best = decade;
  for (float m : {1.0f, 2.0f, 5.0f, 10.0f})
    if (std::abs(std::log(m * decade / target)) < std::abs(std::log(best / target)))
      best = m * decade;
  return best;
}

Stage make_stage(std::span<const Actor> actors) {
  if (actors.empty()) throw Error("render: nothing to draw (no clip)");
  Stage s;
  constexpr float kBig = std::numeric_limits<float>::max();
  s.lo = glm::vec3(kBig);
  s.hi = glm::vec3(-kBig);
  s.size = 0.0f;
  for (const Actor& a : actors) {
    if (!a.motion || a.motion->frames <= 0 || a.motion->joint_count() == 0)
      throw Error("render: a clip has no frames or no joints");
    s.frames = std::max(s.frames, a.motion->frames);
  }
  std::vector<SkinMargin> margins;
  for (const Actor& a : actors) {
    margins.push_back(skin_margin(a));
    s.skin_below.push_back(margins.back().below);
    s.skin_above.push_back(margins.back().above);
  }
  // The capsules' feet stand on the ground by their radius, a mesh's by its soles.
  float lowest_capsule = kBig, lowest_mesh = kBig;
  for (int f = 0; f < s.frames; ++f) {
    glm::vec3 flo(kBig), fhi(-kBig);
    for (size_t i = 0; i < actors.size(); ++i) {
      const Actor& a = actors[i];
      glm::vec3 alo(kBig), ahi(-kBig);
      extend(alo, ahi, pose_at(*a.motion, f, actor_offset(a)));
      alo += margins[i].below, ahi += margins[i].above;
      float& lowest = drawn_as_mesh(a) ? lowest_mesh : lowest_capsule;
      lowest = std::min(lowest, alo.y);
      s.size = std::max(s.size, glm::length(ahi - alo));
      flo = glm::min(flo, alo), fhi = glm::max(fhi, ahi);
    }
    s.pose_extent = glm::max(s.pose_extent, fhi - flo);
    s.lo = glm::min(s.lo, flo), s.hi = glm::max(s.hi, fhi);
  }
  // A skeleton collapsed to a point still gets a visible, finite size.
  if (!(s.size > 0.0f)) s.size = 1.0f;
  s.bone_radius = 0.022f * s.size;
  s.grid_spacing = nice_grid_spacing(s.size);
  s.ground_y = std::min(lowest_mesh, lowest_capsule - Scene{}.joint_radius_scale * s.bone_radius);
  return s;
}

int body_root(const Motion& m) {
  const Skeleton& s = m.skeleton;
  int children = 0, child = -1;
  for (int j = 1; j < s.joint_count(); ++j)
    if (s.joints[j].parent == 0) ++children, child = j;
  if (children != 1) return 0;
  return s.has_position_channels(child) || s.joints[0].offset.isZero() ? child : 0;
}

std::vector<int> foot_joints(const Motion& m) {
  const int J = m.joint_count();
  std::vector<bool> has_child(J, false);
  for (const Joint& j : m.skeleton.joints)
    if (j.parent >= 0) has_child[j.parent] = true;
  std::vector<std::pair<float, int>> leaves;  // (mean height, joint)
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
  std::vector<float> mean(J, 0.0f);
  const int step = std::max(1, m.frames / 32);
  int n = 0;
  for (int f = 0; f < m.frames; f += step, ++n) {
    const Pose p = pose_at(m, f, glm::vec3(0.0f));
    extend(lo, hi, p);
    for (int j = 0; j < J; ++j) mean[j] += p.joints[j].y;
  }
  for (int j = body_root(m) + 1; j < J; ++j)
    if (!has_child[j]) leaves.emplace_back(mean[j] / float(std::max(n, 1)), j);
  std::sort(leaves.begin(), leaves.end());
  std::vector<int> feet;
  const float size = glm::length(hi - lo);
  for (const auto& [h, j] : leaves)
    if (feet.size() < 4 && h - leaves.front().first < 0.1f * size) feet.push_back(j);
  std::sort(feet.begin(), feet.end());
  return feet;
}

Scene make_scene(std::span<const Actor> actors, const Stage& stage, int frame, bool trails) {
  Scene scene;
  scene.bone_radius = stage.bone_radius;
  scene.grid_spacing = stage.grid_spacing;
  scene.ground_y = stage.ground_y;
  const float min_bone = 1e-4f * stage.size;
  for (const Actor& a : actors) {
    const Motion& m = *a.motion;
    const Pose p = pose_at(m, frame, actor_offset(a));
    Figure fig;
    fig.color = a.color;
    const bool mesh = drawn_as_mesh(a);
    fig.joints.assign(p.joints.begin() + p.first, p.joints.end());
    for (int j = p.first + 1; j < m.joint_count(); ++j) {
      const int parent = m.skeleton.joints[j].parent;
      if (parent >= p.first && glm::length(p.joints[j] - p.joints[parent]) > min_bone)
        fig.bones.push_back({p.joints[parent], p.joints[j]});
    }
    for (const auto& [j, e] : p.end_sites)
      if (glm::length(e - p.joints[j]) > min_bone) fig.bones.push_back({p.joints[j], e});
    if (mesh) {
      SkinnedFigure skinned;
      skinned.character = a.character_mesh;
      skinned.skinning = skinning_at(*a.character, m, frame, actor_offset(a));
      skinned.tint = a.mesh_tint;
      skinned.skeleton = std::move(fig);
      skinned.overlay = a.skeleton_overlay;
      scene.skinned.push_back(std::move(skinned));
    } else {
      scene.figures.push_back(std::move(fig));
    }

    if (trails) {
      std::vector<int> tracked = foot_joints(m);
      tracked.insert(tracked.begin(), body_root(m));
      std::vector<Trail> paths(tracked.size());
      for (size_t i = 0; i < tracked.size(); ++i)
        paths[i].color = i == 0 ? a.color * 0.45f : glm::mix(a.color, glm::vec3(0.05f), 0.3f);
      for (int f = 0; f < m.frames; ++f) {
        const Pose q = pose_at(m, f, actor_offset(a));
        for (size_t i = 0; i < tracked.size(); ++i) paths[i].points.push_back(q.joints[tracked[i]]);
      }
      for (auto& t : paths) scene.trails.push_back(std::move(t));
    }
  }
  return scene;
}

glm::vec3 contact_color() {
  return {0.95f, 0.82f, 0.04f};
}

Scene make_scene(std::span<const Actor> actors, const Stage& stage, int frame, const Marks& marks) {
  Scene scene = make_scene(actors, stage, frame, false);
  const float r = stage.bone_radius;
  for (const Actor& a : actors) {
    const Motion& m = *a.motion;
    const int f = std::clamp(frame, 0, m.frames - 1);
    const glm::vec3 offset = actor_offset(a);
    if (marks.trail_frames > 1 && f > 0) {
      // The same joints as the whole-clip trails: the body's root, then the feet.
      std::vector<int> tracked = foot_joints(m);
      tracked.insert(tracked.begin(), body_root(m));
      std::vector<Trail> paths(tracked.size());
      for (size_t i = 0; i < tracked.size(); ++i)
        paths[i].color = i == 0 ? a.color * 0.45f : glm::mix(a.color, glm::vec3(0.05f), 0.3f);
      for (int g = std::max(0, f - marks.trail_frames + 1); g <= f; ++g) {
        const Pose q = pose_at(m, g, offset);
        for (size_t i = 0; i < tracked.size(); ++i) paths[i].points.push_back(q.joints[tracked[i]]);
      }
      for (auto& t : paths) scene.trails.push_back(std::move(t));
    }
    if (marks.contacts && a.contacts) {
      // A flat cross on the floor under the foot, wider than the foot so it
      // shows around it, drawn as bones of a figure of its own.
      const FootContacts& c = *a.contacts;
      const Pose p = pose_at(m, f, offset);
      Figure marker;
      marker.color = contact_color();
      const float y = stage.ground_y + 0.5f * r, arm = 2.5f * r;
      for (size_t i = 0; i < c.feet.size() && i < c.in_contact.size(); ++i) {
        const int j = c.feet[i];
        if (j < 0 || j >= static_cast<int>(p.joints.size())) continue;
        if (f >= static_cast<int>(c.in_contact[i].size()) || !c.in_contact[i][f]) continue;
        const glm::vec3 q(p.joints[j].x, y, p.joints[j].z);
        marker.bones.push_back({q - glm::vec3(arm, 0, 0), q + glm::vec3(arm, 0, 0)});
        marker.bones.push_back({q - glm::vec3(0, 0, arm), q + glm::vec3(0, 0, arm)});
      }
      if (!marker.bones.empty()) scene.figures.push_back(std::move(marker));
    }
  }
  return scene;
}

void frame_camera(Camera& cam, std::span<const Actor> actors, const Stage& stage, int frame,
                  float aspect) {
  constexpr float kBig = std::numeric_limits<float>::max();
  glm::vec3 lo(kBig), hi(-kBig);
  for (size_t i = 0; i < actors.size(); ++i) {
    const Actor& a = actors[i];
    glm::vec3 alo(kBig), ahi(-kBig);
    extend(alo, ahi, pose_at(*a.motion, frame, actor_offset(a)));
    if (drawn_as_mesh(a)) {
      // The stage's margins where it was made for these actors.
      const SkinMargin margin = stage.skin_below.size() == actors.size()
                                    ? SkinMargin{stage.skin_below[i], stage.skin_above[i]}
                                    : skin_margin(a);
      alo += margin.below, ahi += margin.above;
    }
    lo = glm::min(lo, alo), hi = glm::max(hi, ahi);
  }
  const glm::vec3 c = 0.5f * (lo + hi);
  // The box of the largest pose around this frame's centre, padded by the
  // capsules' thickness and reaching down to the ground the feet stand on.
  const glm::vec3 half = 0.5f * stage.pose_extent + glm::vec3(2.0f * stage.bone_radius);
  glm::vec3 blo = c - half, bhi = c + half;
  blo.y = std::min(blo.y, stage.ground_y);
  frame_bounds(cam, blo, bhi, aspect);
}

std::vector<int> spread_frames(int frames, int count) {
  std::vector<int> out;
  if (frames <= 0 || count <= 0) return out;
  if (count == 1) return {0};
  for (int i = 0; i < count; ++i)
    out.push_back(static_cast<int>(std::lround(double(i) * (frames - 1) / (count - 1))));
  return out;
}

}  // namespace saae
