#include "core/motion/kinematics.h"

#include <cmath>
#include <limits>

namespace saae {

void forward_kinematics(const Motion& motion, int frame, std::vector<Eigen::Vector3f>& world_pos,
                        std::vector<Eigen::Quaternionf>* world_rot) {
  const int J = motion.joint_count();
  world_pos.resize(J);
  std::vector<Eigen::Quaternionf> local_storage;
  std::vector<Eigen::Quaternionf>& rot = world_rot ? *world_rot : local_storage;
  rot.resize(J);
  for (int j = 0; j < J; ++j) {
    const int p = motion.skeleton.joints[j].parent;
    const Eigen::Quaternionf& r = motion.rotation(frame, j);
    const Eigen::Vector3f& t = motion.translation(frame, j);
    if (p < 0) {
      rot[j] = r;
      world_pos[j] = t;
    } else {
      rot[j] = (rot[p] * r).normalized();
      world_pos[j] = world_pos[p] + rot[p] * t;
    }
  }
}

std::vector<Eigen::Vector3f> world_positions(const Motion& motion) {
  const int J = motion.joint_count();
  std::vector<Eigen::Vector3f> out(static_cast<size_t>(motion.frames) * J);
  std::vector<Eigen::Vector3f> pos;
  std::vector<Eigen::Quaternionf> rot;
  for (int f = 0; f < motion.frames; ++f) {
    forward_kinematics(motion, f, pos, &rot);
    std::copy(pos.begin(), pos.end(), out.begin() + static_cast<size_t>(f) * J);
  }
  return out;
}

Eigen::Vector3f end_site_position(const Motion& motion, int joint,
                                  const std::vector<Eigen::Vector3f>& world_pos,
                                  const std::vector<Eigen::Quaternionf>& world_rot) {
  const Joint& jt = motion.skeleton.joints[joint];
  if (!jt.has_end_site) return world_pos[joint];
  return world_pos[joint] + world_rot[joint] * jt.end_site;
}

namespace {
Eigen::Vector3d axis_vector(int a) { return Eigen::Vector3d::Unit(a); }
}  // namespace

Eigen::Quaternionf euler_to_quat(const std::array<float, 3>& degrees, const std::array<int, 3>& order) {
  // Built in double so that a parse -> quaternion -> Euler round trip loses
  // no more than float rounding of the final result.
  const double k = M_PI / 180.0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int i = 0; i < 3; ++i)
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(degrees[i] * k, axis_vector(order[i])));
  return q.normalized().cast<float>();
}

std::array<float, 3> quat_to_euler(const Eigen::Quaternionf& q, const std::array<int, 3>& order) {
  // Eigen's eulerAngles(a0, a1, a2) returns angles with R = R_a0 R_a1 R_a2,
  // which is the intrinsic BVH convention for channels listed a0 a1 a2.
  const Eigen::Matrix3d m = q.cast<double>().normalized().toRotationMatrix();
  Eigen::Vector3d e = m.eulerAngles(order[0], order[1], order[2]);
  // eulerAngles puts the first angle in [0, pi]; prefer the equivalent
  // solution whose first angle lies in (-pi/2, pi/2] when it exists, since
  // exporters and artists expect small angles for small rotations.
  const bool tait_bryan = order[0] != order[2];
  if (tait_bryan && std::abs(e[0]) > M_PI / 2) {
    // For Tait-Bryan angles (a, b, c) ~ (a - pi, pi - b, c - pi) (mod 2 pi).
    Eigen::Vector3d alt(e[0] - M_PI, M_PI - e[1], e[2] - M_PI);
    for (int i = 0; i < 3; ++i) {
      while (alt[i] > M_PI) alt[i] -= 2 * M_PI;
      while (alt[i] <= -M_PI) alt[i] += 2 * M_PI;
    }
    e = alt;
  }
  const double k = 180.0 / M_PI;
  return {static_cast<float>(e[0] * k), static_cast<float>(e[1] * k), static_cast<float>(e[2] * k)};
}

void motion_bounds(const Motion& motion, Eigen::Vector3f& lo, Eigen::Vector3f& hi) {
  lo.setConstant(std::numeric_limits<float>::max());
  hi.setConstant(std::numeric_limits<float>::lowest());
  std::vector<Eigen::Vector3f> pos;
  for (int f = 0; f < motion.frames; ++f) {
    forward_kinematics(motion, f, pos);
    for (const auto& p : pos) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (motion.frames == 0) lo = hi = Eigen::Vector3f::Zero();
}

}  // namespace saae
