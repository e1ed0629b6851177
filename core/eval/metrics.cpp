#include "core/eval/metrics.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "core/base/error.h"
#include "core/data/features.h"
#include "core/motion/kinematics.h"

namespace saae {

namespace {

void mean_cov(const Eigen::MatrixXf& x, Eigen::VectorXd& mu, Eigen::MatrixXd& cov) {
  const Eigen::MatrixXd d = x.cast<double>();
  mu = d.colwise().mean().transpose();
  const Eigen::MatrixXd centred = d.rowwise() - mu.transpose();
  cov = (centred.transpose() * centred) / std::max<double>(1.0, double(d.rows() - 1));
}

Eigen::MatrixXd sqrt_psd(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  const Eigen::VectorXd ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
}

double row_distance(const Eigen::MatrixXf& f, Eigen::Index i, Eigen::Index j) {
  return (f.row(i).cast<double>() - f.row(j).cast<double>()).norm();
}

}  // namespace

double frechet_distance(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
  if (a.cols() != b.cols()) throw Error("frechet_distance: feature sets differ in dimension");
  if (a.rows() < 2 || b.rows() < 2) throw Error("frechet_distance: needs at least two samples per set");
  Eigen::VectorXd mu_a, mu_b;
  Eigen::MatrixXd s_a, s_b;
  mean_cov(a, mu_a, s_a);
  mean_cov(b, mu_b, s_b);
  const Eigen::MatrixXd ra = sqrt_psd(s_a);
  const Eigen::MatrixXd inner = ra * s_b * ra;
  const double tr_sqrt = sqrt_psd(0.5 * (inner + inner.transpose())).trace();
  return (mu_a - mu_b).squaredNorm() + s_a.trace() + s_b.trace() - 2.0 * tr_sqrt;
}

double diversity(const Eigen::MatrixXf& features, int pairs, std::uint64_t seed) {
  if (features.rows() < 2) throw Error("diversity: needs at least two samples");
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<Eigen::Index> pick(0, features.rows() - 1);
  double total = 0;
  for (int p = 0; p < pairs; ++p) {
    Eigen::Index i = pick(rng), j = pick(rng);
    while (j == i) j = pick(rng);
    total += row_distance(features, i, j);
  }
  return total / pairs;
}

double multimodality(const Eigen::MatrixXf& features, const std::vector<int>& labels,
                     int pairs_per_label, std::uint64_t seed) {
  if (static_cast<Eigen::Index>(labels.size()) != features.rows())
    throw Error("multimodality: one label per sample is needed");
  std::map<int, std::vector<Eigen::Index>> by_label;
  for (Eigen::Index i = 0; i < features.rows(); ++i) by_label[labels[i]].push_back(i);
  std::mt19937_64 rng(seed);
  double total = 0;
  int used = 0;
  for (const auto& [label, rows] : by_label) {
    if (rows.size() < 2) continue;
    std::uniform_int_distribution<size_t> pick(0, rows.size() - 1);
    double sum = 0;
    for (int p = 0; p < pairs_per_label; ++p) {
      size_t i = pick(rng), j = pick(rng);
      while (j == i) j = pick(rng);
      sum += row_distance(features, rows[i], rows[j]);
    }
    total += sum / pairs_per_label;
    ++used;
  }
  if (used == 0) throw Error("multimodality: no label has two samples");
  return total / used;
}

Plausibility plausibility(const Motion& motion, double contact_height) {
  Plausibility out;
  if (motion.frames < 4) return out;
  const int J = motion.joint_count();
  const std::vector<Eigen::Vector3f> p = world_positions(motion);
  if (contact_height <= 0) {
    Eigen::Vector3f lo, hi;
    Motion rest = make_rest_motion(motion.skeleton, 1, 1.0f);
    motion_bounds(rest, lo, hi);
    const double height = std::max(1e-6f, hi.y() - lo.y());
    contact_height = 2.5 * height / 170.0;
  }
  const std::vector<int> feet = foot_joints(motion.skeleton);
  const double dt = motion.frame_time;
  double ground = 1e300;
  for (int f = 0; f < motion.frames; ++f)
    for (int j : feet) ground = std::min(ground, double(p[size_t(f) * J + j].y()));
  double skate = 0;
  long contacts = 0, foot_frames = 0;
  for (int f = 1; f < motion.frames; ++f) {
    for (int j : feet) {
      const Eigen::Vector3f& a = p[size_t(f - 1) * J + j];
      const Eigen::Vector3f& b = p[size_t(f) * J + j];
      const double h = 0.5 * (a.y() + b.y()) - ground;
      ++foot_frames;
      if (h >= contact_height) continue;
      ++contacts;
      const double v = std::hypot(double(b.x() - a.x()), double(b.z() - a.z())) / dt;
      const double w = std::clamp(2.0 - std::pow(2.0, h / contact_height), 0.0, 1.0);
      skate += v * w;
    }
  }
  out.foot_skating = contacts ? skate / double(contacts) : 0.0;
  out.contact_fraction = foot_frames ? double(contacts) / double(foot_frames) : 0.0;
  if (!feet.empty()) {
    std::vector<float> lowest(motion.frames, std::numeric_limits<float>::max());
    for (int f = 0; f < motion.frames; ++f)
      for (int j : feet) lowest[f] = std::min(lowest[f], float(p[size_t(f) * J + j].y() - ground));
    const int half = dt > 0 ? static_cast<int>(std::lround(0.5 / dt)) : 15;
    int hovering = 0;
    for (float h : lowest_within(lowest, half)) hovering += h >= contact_height;
    out.hover_fraction = double(hovering) / motion.frames;
  }
  double jerk = 0;
  long n = 0;
  for (int f = 3; f < motion.frames; ++f) {
    for (int j = 0; j < J; ++j) {
      const Eigen::Vector3d d3 = (p[size_t(f) * J + j] - 3 * p[size_t(f - 1) * J + j] +
                                  3 * p[size_t(f - 2) * J + j] - p[size_t(f - 3) * J + j])
                                     .cast<double>();
      jerk += d3.norm() / (dt * dt * dt);
      ++n;
    }
  }
  out.jerk = n ? jerk / double(n) : 0.0;
  return out;
}

namespace {

// The angle between two unit quaternions (radians, in [0, pi]).
double angle_between(const Eigen::Quaternionf& a, const Eigen::Quaternionf& b) {
  const double d = std::abs(double(a.normalized().dot(b.normalized())));
  return 2.0 * std::acos(std::min(1.0, d));
}

// The rotation vector (axis * angle) of the step from a to b, in a's frame.
Eigen::Vector3d step_vector(const Eigen::Quaternionf& a, const Eigen::Quaternionf& b) {
  Eigen::Quaterniond q = (a.normalized().conjugate() * b.normalized()).cast<double>();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return q.vec() / s * (2.0 * std::atan2(s, q.w()));
}

}  // namespace

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

MotionStats motion_stats(const Motion& m) {
  MotionStats out;
  const int J = m.joint_count();
  if (m.frames < 3 || J == 0 || !(m.frame_time > 0)) return out;
  int root_children = 0;
  for (int j = 1; j < J; ++j) root_children += m.skeleton.joints[j].parent == 0;
  std::vector<double> speed, accel;
  std::vector<Eigen::Vector3d> prev(static_cast<std::size_t>(J));
  for (int f = 1; f < m.frames; ++f) {
    double s = 0, a = 0;
    for (int j = 0; j < J; ++j) {
      const Eigen::Vector3d v = step_vector(m.rotation(f - 1, j), m.rotation(f, j));
      s += v.norm();
      if (f > 1) a += (v - prev[j]).norm();
      prev[j] = v;
    }
    speed.push_back(s / J);
    if (f > 1) accel.push_back(a / J);
  }
  const double step = quantile(speed, 0.5);
  out.median_angular_speed = step / m.frame_time;
  const double a50 = quantile(accel, 0.5);
  out.accel_p99_over_median = a50 > 0 ? quantile(accel, 0.99) / a50 : 0;
  // The loop's gap ignores where the body faces: a loop may turn, as it may
  // travel (root motion), and its heading is carried by the root or, under
  // a still reference root, by the root's only child (Bandai's Hips).
  auto pose = [&](int f, int j) {
    const Eigen::Quaternionf q = m.rotation(f, j).normalized();
    const int p = m.skeleton.joints[j].parent;
    const bool carries_heading = p < 0 || (p == 0 && root_children == 1);
    if (!carries_heading) return q;
    return Eigen::Quaternionf(Eigen::AngleAxisf(-heading_of(q), Eigen::Vector3f::UnitY())) * q;
  };
  double gap = 0;
  for (int j = 0; j < J; ++j) gap += angle_between(pose(m.frames - 1, j), pose(0, j));
  out.loop_gap_over_step = step > 0 ? gap / J / step : 0;
  return out;
}

}  // namespace saae
