#include "core/motion/bone_mesh.h"

#include <cmath>

namespace saae {

std::vector<Eigen::Vector3f> rest_world_positions(const Skeleton& skeleton, float scale) {
  std::vector<Eigen::Vector3f> pos(skeleton.joints.size());
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const Joint& jt = skeleton.joints[j];
    pos[j] = (jt.parent < 0 ? Eigen::Vector3f::Zero() : pos[jt.parent]) + jt.offset * scale;
  }
  return pos;
}

namespace {

// One octahedron from `head` to `tail`, driven by `joint`.
void add_bone(BoneMesh& mesh, const Eigen::Vector3f& head, const Eigen::Vector3f& tail, int joint) {
  const Eigen::Vector3f axis = tail - head;
  const float length = axis.norm();
  const Eigen::Vector3f d = axis / length;
  // Any unit vector perpendicular to the bone: cross with the world axis
  // least aligned with it, which is never parallel.
  int least = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(d[a]) < std::abs(d[least])) least = a;
  const Eigen::Vector3f u = d.cross(Eigen::Vector3f::Unit(least)).normalized();
  const Eigen::Vector3f v = d.cross(u);
  const float w = 0.1f * length;
  const Eigen::Vector3f waist_centre = head + 0.2f * length * d;
  const std::array<Eigen::Vector3f, 4> waist{waist_centre + w * u, waist_centre + w * v,
                                             waist_centre - w * u, waist_centre - w * v};
  const Eigen::Vector3f centre = head + 0.5f * axis;
  auto face = [&](const Eigen::Vector3f& a, Eigen::Vector3f b, Eigen::Vector3f c) {
    Eigen::Vector3f n = (b - a).cross(c - a);
    // Wind every face counter-clockwise seen from outside, whatever the
    // handedness of (u, v, d) came out as.
    if (n.dot((a + b + c) / 3.0f - centre) < 0) {
      std::swap(b, c);
      n = -n;
    }
    n.normalize();
    const std::array<const Eigen::Vector3f*, 3> corners{&a, &b, &c};
    for (const Eigen::Vector3f* p : corners) {
      mesh.indices.push_back(static_cast<std::uint32_t>(mesh.positions.size()));
      mesh.positions.push_back(*p);
      mesh.normals.push_back(n);
      mesh.joints.push_back({static_cast<std::uint16_t>(joint), 0, 0, 0});
      mesh.weights.push_back({1.0f, 0.0f, 0.0f, 0.0f});
    }
  };
  for (int k = 0; k < 4; ++k) {
    face(head, waist[k], waist[(k + 1) % 4]);
    face(tail, waist[(k + 1) % 4], waist[k]);
  }
}

}  // namespace

BoneMesh make_bone_mesh(const Skeleton& skeleton, float scale, float extent) {
  BoneMesh mesh;
  const std::vector<Eigen::Vector3f> rest = rest_world_positions(skeleton, scale);
  const float shortest = 1e-3f * extent * scale, longest_from_root = 0.5f * extent * scale;
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const Joint& jt = skeleton.joints[j];
    if (jt.parent >= 0) {
      const float length = (rest[j] - rest[jt.parent]).norm();
      const bool far_root = skeleton.joints[jt.parent].parent < 0 && length > longest_from_root;
      if (length > shortest && !far_root) add_bone(mesh, rest[jt.parent], rest[j], jt.parent);
    }
    if (jt.has_end_site && jt.end_site.norm() * scale > shortest)
      add_bone(mesh, rest[j], rest[j] + jt.end_site * scale, j);
  }
  return mesh;
}

}  // namespace saae
