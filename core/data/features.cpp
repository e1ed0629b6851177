#include "core/data/features.h"

#include <cmath>
#include <string>

#include "core/base/error.h"

namespace saae {

namespace {

// The trajectory arithmetic runs in double: a clip's heading and position
// are integrated over hundreds of frames, and float rounding of each step
// would otherwise accumulate into the round-trip error.
using Quatd = Eigen::Quaterniond;
using Vec3d = Eigen::Vector3d;

double wrap_angle(double a) {
  double w = std::remainder(a, 2.0 * M_PI);  // [-pi, pi]
  if (w <= -M_PI) w += 2.0 * M_PI;
  return w;
}

Quatd yaw_rotation(double theta) { return Quatd(Eigen::AngleAxisd(theta, Vec3d::UnitY())); }

double heading_of_d(const Quatd& q) {
  const Eigen::Matrix3d m = q.toRotationMatrix();
  const Vec3d z = m.col(2);
  if (z.x() * z.x() + z.z() * z.z() >= 0.01) return std::atan2(z.x(), z.z());
  const Vec3d x = m.col(0);
  return std::atan2(-x.z(), x.x());
}

// Joints from the root down to `joint`, root first.
std::vector<int> chain_to(const Skeleton& skeleton, int joint) {
  std::vector<int> chain;
  for (int j = joint; j >= 0; j = skeleton.joints[j].parent) chain.insert(chain.begin(), j);
  return chain;
}

void check_trajectory_joint(const Skeleton& skeleton, int trajectory_joint) {
  if (trajectory_joint < 0 || trajectory_joint >= skeleton.joint_count())
    throw Error("trajectory joint " + std::to_string(trajectory_joint) + " is not a joint of a " +
                std::to_string(skeleton.joint_count()) + "-joint skeleton");
}

}  // namespace

FeatureLayout make_feature_layout(int joints, int trajectory_joint) {
  FeatureLayout l;
  l.joints = joints;
  l.trajectory_joint = trajectory_joint;
  l.rotation_offset = 0;
  l.velocity_offset = 6 * joints;
  l.height_offset = l.velocity_offset + 2;
  l.yaw_velocity_offset = l.height_offset + 1;
  l.dim = l.yaw_velocity_offset + 1;
  return l;
}

std::vector<bool> varying_translations(const Motion& motion, float tolerance) {
  const int J = motion.joint_count();
  std::vector<bool> varies(J, false);
  for (int f = 1; f < motion.frames; ++f)
    for (int j = 0; j < J; ++j)
      if (!varies[j] &&
          (motion.translation(f, j) - motion.translation(0, j)).cwiseAbs().maxCoeff() > tolerance)
        varies[j] = true;
  return varies;
}

int find_trajectory_joint(const Motion& motion, float tolerance) {
  const std::vector<bool> varies = varying_translations(motion, tolerance);
  for (int j = 0; j < static_cast<int>(varies.size()); ++j)
    if (varies[j]) return j;
  return 0;
}

float heading_of(const Eigen::Quaternionf& world_rotation) {
  return static_cast<float>(wrap_angle(heading_of_d(world_rotation.cast<double>().normalized())));
}

std::array<float, 6> rotation_to_6d(const Eigen::Quaternionf& q) {
  const Eigen::Matrix3f m = q.normalized().toRotationMatrix();
  return {m(0, 0), m(1, 0), m(2, 0), m(0, 1), m(1, 1), m(2, 1)};
}

Eigen::Quaternionf rotation_from_6d(const float* six) {
  const Vec3d a(six[0], six[1], six[2]);
  const Vec3d b(six[3], six[4], six[5]);
  Eigen::Matrix3d m;
  const double na = a.norm();
  // A zero first column has no direction: fall back to identity axes, the
  // least surprising answer for a degenerate network output.
  const Vec3d c0 = na > 1e-12 ? Vec3d(a / na) : Vec3d::UnitX();
  Vec3d c1 = b - c0.dot(b) * c0;
  const double n1 = c1.norm();
  if (n1 > 1e-12) {
    c1 /= n1;
  } else {
    // b parallel to a: any unit vector orthogonal to c0 makes a rotation.
    const Vec3d helper = std::abs(c0.y()) < 0.9 ? Vec3d::UnitY() : Vec3d::UnitZ();
    c1 = (helper - c0.dot(helper) * c0).normalized();
  }
  m.col(0) = c0;
  m.col(1) = c1;
  m.col(2) = c0.cross(c1);
  return Quatd(m).normalized().cast<float>();
}

FeatureRig make_feature_rig(const Motion& motion, int trajectory_joint) {
  check_trajectory_joint(motion.skeleton, trajectory_joint);
  FeatureRig rig;
  rig.skeleton = motion.skeleton;
  rig.layout = make_feature_layout(motion.joint_count(), trajectory_joint);
  rig.frame_time = motion.frame_time;
  rig.translations.resize(motion.joint_count());
  for (int j = 0; j < motion.joint_count(); ++j)
    rig.translations[j] = motion.frames > 0 ? motion.translation(0, j) : motion.skeleton.joints[j].offset;
  return rig;
}

namespace {

// World rotation and position of the trajectory joint on frame f.
void trajectory_world(const Motion& motion, const std::vector<int>& chain, int f, Quatd& rot,
                      Vec3d& pos) {
  rot = Quatd::Identity();
  pos = Vec3d::Zero();
  for (int j : chain) {
    pos += rot * motion.translation(f, j).cast<double>();
    rot = rot * motion.rotation(f, j).cast<double>().normalized();
  }
}

}  // namespace

TrajectoryStart trajectory_start(const Motion& motion, int trajectory_joint) {
  check_trajectory_joint(motion.skeleton, trajectory_joint);
  TrajectoryStart s;
  if (motion.frames == 0) return s;
  Quatd rot;
  Vec3d pos;
  trajectory_world(motion, chain_to(motion.skeleton, trajectory_joint), 0, rot, pos);
  s.x = static_cast<float>(pos.x());
  s.z = static_cast<float>(pos.z());
  s.heading = static_cast<float>(wrap_angle(heading_of_d(rot)));
  return s;
}

FeatureMatrix motion_to_features(const Motion& motion, int trajectory_joint) {
  check_trajectory_joint(motion.skeleton, trajectory_joint);
  const int J = motion.joint_count();
  const int F = motion.frames;
  const FeatureLayout L = make_feature_layout(J, trajectory_joint);
  const std::vector<int> chain = chain_to(motion.skeleton, trajectory_joint);
  FeatureMatrix X(F, L.dim);
  std::vector<Vec3d> pos(F);
  std::vector<double> heading(F);
  for (int f = 0; f < F; ++f) {
    Quatd world;
    trajectory_world(motion, chain, f, world, pos[f]);
    heading[f] = heading_of_d(world);
    float* row = X.row(f).data();
    for (int j = 0; j < J; ++j) {
      const Eigen::Quaternionf q =
          j == trajectory_joint ? (yaw_rotation(-heading[f]) * world).cast<float>() : motion.rotation(f, j);
      const std::array<float, 6> six = rotation_to_6d(q);
      std::copy(six.begin(), six.end(), row + L.rotation(j));
    }
  }
  for (int f = 0; f < F; ++f) {
    // Frame 0 has no predecessor: it repeats frame 1's velocities.
    const int g = F == 1 ? 0 : (f == 0 ? 1 : f);
    const int prev = F == 1 ? 0 : g - 1;
    const Vec3d step = yaw_rotation(-heading[g]) * (pos[g] - pos[prev]);
    float* row = X.row(f).data();
    row[L.velocity_offset] = static_cast<float>(step.x());
    row[L.velocity_offset + 1] = static_cast<float>(step.z());
    row[L.height_offset] = static_cast<float>(pos[f].y());
    row[L.yaw_velocity_offset] = static_cast<float>(wrap_angle(heading[g] - heading[prev]));
  }
  return X;
}

Motion features_to_motion(const float* features, int frames, const FeatureRig& rig,
                          const TrajectoryStart& start) {
  const FeatureLayout& L = rig.layout;
  const int J = rig.skeleton.joint_count();
  if (L.joints != J || L.dim != 6 * J + 4 || static_cast<int>(rig.translations.size()) != J)
    throw Error("feature rig does not match its skeleton: " + std::to_string(J) + " joints, layout of " +
                std::to_string(L.joints) + " joints and dimension " + std::to_string(L.dim));
  check_trajectory_joint(rig.skeleton, L.trajectory_joint);
  if (frames < 0) throw Error("negative frame count " + std::to_string(frames));
  const int tj = L.trajectory_joint;
  const std::vector<int> chain = chain_to(rig.skeleton, tj);

  Motion m;
  m.skeleton = rig.skeleton;
  m.frame_time = rig.frame_time;
  m.frames = frames;
  m.rotations.resize(static_cast<size_t>(frames) * J);
  m.translations.resize(static_cast<size_t>(frames) * J);

  double theta = start.heading;
  double x = start.x;
  double z = start.z;
  for (int f = 0; f < frames; ++f) {
    const float* row = features + static_cast<size_t>(f) * L.dim;
    if (f > 0) {
      theta += row[L.yaw_velocity_offset];
      const Vec3d step = yaw_rotation(theta) * Vec3d(row[L.velocity_offset], 0.0, row[L.velocity_offset + 1]);
      x += step.x();
      z += step.z();
    }
    for (int j = 0; j < J; ++j) {
      m.rotation(f, j) = rotation_from_6d(row + L.rotation(j));
      m.translation(f, j) = rig.translations[j];
    }
    // Recompose the trajectory joint's parent in world space from the
    // ancestors' (feature) rotations and (constant) translations, then
    // express the trajectory joint's world pose relative to it.
    Quatd parent_rot = Quatd::Identity();
    Vec3d parent_pos = Vec3d::Zero();
    for (size_t k = 0; k + 1 < chain.size(); ++k) {
      const int j = chain[k];
      parent_pos += parent_rot * rig.translations[j].cast<double>();
      parent_rot = parent_rot * m.rotation(f, j).cast<double>();
    }
    const Quatd world = yaw_rotation(theta) * m.rotation(f, tj).cast<double>();
    const Vec3d pos(x, row[L.height_offset], z);
    const Quatd inv = parent_rot.conjugate();
    m.rotation(f, tj) = (inv * world).normalized().cast<float>();
    if (tj == 0 || rig.skeleton.has_position_channels(tj)) {
      m.translation(f, tj) = (inv * (pos - parent_pos)).cast<float>();
    } else {
      // A skeleton whose trajectory joint has no position channels (a model's
      // skeleton is stored in the conventional layout: positions on the root
      // only) moves its root instead, so that the trajectory joint lands at
      // the same place with its translation at rest. A moving translation on
      // a joint that cannot carry one would be drawn as a bone stretching
      // from its still parent.
      const Vec3d rest_tj = parent_pos - rig.translations[0].cast<double>() +
                            parent_rot * rig.translations[tj].cast<double>();
      m.translation(f, 0) = (pos - rest_tj).cast<float>();
    }
  }
  return m;
}

Motion features_to_motion(const FeatureMatrix& features, const FeatureRig& rig,
                          const TrajectoryStart& start) {
  if (features.rows() > 0 && features.cols() != rig.layout.dim)
    throw Error("features have " + std::to_string(features.cols()) + " columns, the rig expects " +
                std::to_string(rig.layout.dim));
  return features_to_motion(features.data(), static_cast<int>(features.rows()), rig, start);
}

}  // namespace saae
