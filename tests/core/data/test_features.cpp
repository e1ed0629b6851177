#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/formats/bvh.h"
#include "core/data/demo_corpus.h"
#include "core/base/error.h"
#include "core/data/features.h"
#include "core/motion/kinematics.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {

Eigen::Quaternionf yaw(float radians) {
  return Eigen::Quaternionf(Eigen::AngleAxisf(radians, Eigen::Vector3f::UnitY()));
}

// A Bandai-like chain: a stationary joint_Root, a moving Hips, a Spine.
Skeleton rooted_chain() {
  const std::vector<Channel> six{Channel::Xposition, Channel::Yposition, Channel::Zposition,
                                 Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  Skeleton s;
  s.joints.push_back({"joint_Root", -1, {0, 0, 0}, six});
  s.joints.push_back({"Hips", 0, {0, 90, 0}, six});
  s.joints.push_back({"Spine", 1, {0, 10, 0}, six});
  return s;
}

// Largest distance between corresponding joints over all frames.
float max_joint_error(const Motion& a, const Motion& b) {
  const auto pa = world_positions(a), pb = world_positions(b);
  REQUIRE(pa.size() == pb.size());
  float e = 0;
  for (size_t i = 0; i < pa.size(); ++i) e = std::max(e, (pa[i] - pb[i]).norm());
  return e;
}

float skeleton_height(const Motion& m) {
  Eigen::Vector3f lo, hi;
  motion_bounds(m, lo, hi);
  return hi.y() - lo.y();
}

}  // namespace

TEST_CASE("6-D rotations round-trip and Gram-Schmidt repairs a skewed pair", "[features]") {
  std::mt19937 g(7);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaternionf q = Eigen::Quaternionf(u(g), u(g), u(g), u(g)).normalized();
    const std::array<float, 6> six = rotation_to_6d(q);
    CHECK(std::abs(std::abs(rotation_from_6d(six.data()).dot(q)) - 1.0f) < 1e-5f);
  }
  // The first column is kept in direction; the second loses its component
  // along the first; the third completes a right-handed frame.
  const float skew[6] = {2, 0, 0, 1, 3, 0};
  const Eigen::Matrix3f m = rotation_from_6d(skew).toRotationMatrix();
  CHECK((m.col(0) - Eigen::Vector3f::UnitX()).norm() < 1e-6f);
  CHECK((m.col(1) - Eigen::Vector3f::UnitY()).norm() < 1e-6f);
  CHECK((m.col(2) - Eigen::Vector3f::UnitZ()).norm() < 1e-6f);
}

TEST_CASE("feature layout: D = 6 J + 4 with the trajectory block last", "[features]") {
  const FeatureLayout l = make_feature_layout(22, 1);
  CHECK(l.dim == 136);
  CHECK(l.rotation(21) == 126);
  CHECK(l.velocity_offset == 132);
  CHECK(l.height_offset == 134);
  CHECK(l.yaw_velocity_offset == 135);
  CHECK(l.trajectory_joint == 1);
}

TEST_CASE("the trajectory joint is the first joint whose translation moves", "[features]") {
  Motion m = make_rest_motion(rooted_chain(), 5, 1 / 30.f);
  CHECK(find_trajectory_joint(m) == 0);  // nothing moves
  for (int f = 0; f < 5; ++f) m.translation(f, 1) = Eigen::Vector3f(0, 90, 2.0f * f);
  CHECK(find_trajectory_joint(m) == 1);
  for (int f = 0; f < 5; ++f) m.translation(f, 0) = Eigen::Vector3f(0.5f * f, 0, 0);
  CHECK(find_trajectory_joint(m) == 0);
}

TEST_CASE("heading: yaw of the local Z axis, from the X axis when Z is vertical", "[features]") {
  CHECK(heading_of(yaw(0.7f)) == Approx(0.7f).margin(1e-6));
  CHECK(heading_of(yaw(-2.5f)) == Approx(-2.5f).margin(1e-6));
  // A forward lean does not change the heading.
  const Eigen::Quaternionf lean(Eigen::AngleAxisf(0.4f, Eigen::Vector3f::UnitX()));
  CHECK(heading_of(yaw(1.2f) * lean) == Approx(1.2f).margin(1e-5));
  // Local Z pointing straight down (pitch 90 degrees): the X axis decides.
  const Eigen::Quaternionf pitch(Eigen::AngleAxisf(static_cast<float>(M_PI) / 2, Eigen::Vector3f::UnitX()));
  CHECK(heading_of(yaw(0.9f) * pitch) == Approx(0.9f).margin(1e-5));
}

TEST_CASE("trajectory features: velocity in the heading frame, height, yaw rate", "[features]") {
  // Hips facing +X (heading pi/2), walking along +X at 2 units per frame
  // while turning left 0.05 rad per frame, at height 90.
  Motion m = make_rest_motion(rooted_chain(), 4, 1 / 30.f);
  Eigen::Vector3f p(10, 90, -5);
  float h = static_cast<float>(M_PI) / 2;
  for (int f = 0; f < 4; ++f) {
    if (f > 0) {
      h += 0.05f;
      p += yaw(h) * Eigen::Vector3f(0, 0, 2);
    }
    m.translation(f, 1) = p;
    m.rotation(f, 1) = yaw(h);
  }
  const FeatureMatrix X = motion_to_features(m, 1);
  const FeatureLayout L = make_feature_layout(3, 1);
  REQUIRE(X.cols() == L.dim);
  for (int f = 0; f < 4; ++f) {
    CHECK(X(f, L.velocity_offset) == Approx(0).margin(1e-5));      // no sideways drift
    CHECK(X(f, L.velocity_offset + 1) == Approx(2).margin(1e-5));  // forward, per frame
    CHECK(X(f, L.height_offset) == Approx(90).margin(1e-5));
    CHECK(X(f, L.yaw_velocity_offset) == Approx(0.05).margin(1e-6));
    // The hips' rotation relative to the heading frame is the identity.
    const std::array<float, 6> id{1, 0, 0, 0, 1, 0};
    for (int k = 0; k < 6; ++k) CHECK(X(f, L.rotation(1) + k) == Approx(id[k]).margin(1e-6));
  }
  const TrajectoryStart s = trajectory_start(m, 1);
  CHECK(s.x == Approx(10));
  CHECK(s.z == Approx(-5));
  CHECK(s.heading == Approx(M_PI / 2));
}

TEST_CASE("yaw velocity wraps across +-pi", "[features]") {
  Motion m = make_rest_motion(rooted_chain(), 2, 1 / 30.f);
  m.rotation(0, 1) = yaw(3.1f);
  m.rotation(1, 1) = yaw(-3.1f);  // +0.083 rad through pi, not -6.2
  const FeatureMatrix X = motion_to_features(m, 1);
  CHECK(X(1, make_feature_layout(3, 1).yaw_velocity_offset) == Approx(2 * M_PI - 6.2).margin(1e-5));
}

TEST_CASE("features do not depend on where the actor stands or faces", "[features]") {
  const Dataset d = make_demo_corpus({.seed = 3, .takes = 1}, {.keep_motions = true});
  const Clip& clip = d.clips[0];  // walk, neutral
  Motion moved = *clip.motion;
  const Eigen::Quaternionf turn = yaw(1.3f);
  for (int f = 0; f < moved.frames; ++f) {
    moved.rotation(f, 0) = turn * moved.rotation(f, 0);
    moved.translation(f, 0) = turn * moved.translation(f, 0) + Eigen::Vector3f(250, 0, -40);
  }
  const FeatureMatrix a = motion_to_features(*clip.motion, 0);
  const FeatureMatrix b = motion_to_features(moved, 0);
  CHECK((a - b).cwiseAbs().maxCoeff() < 1e-4f);
  CHECK(trajectory_start(moved, 0).heading != Approx(clip.start.heading).margin(0.1));
}

TEST_CASE("features -> motion round trip on every demo clip within 1e-4 of body height", "[features]") {
  const Dataset d = make_demo_corpus({}, {.keep_motions = true});
  float worst = 0;
  for (int c = 0; c < static_cast<int>(d.clips.size()); ++c) {
    const Clip& clip = d.clips[c];
    const Motion back = features_to_motion(clip.features, clip_rig(d, c), clip.start);
    REQUIRE(back.frames == clip.frames);
    worst = std::max(worst, max_joint_error(*clip.motion, back) / skeleton_height(*clip.motion));
  }
  INFO("worst relative error " << worst);
  CHECK(worst < 1e-4f);
  // Without a start the same motion comes back at the origin, facing +Z.
  const Clip& clip = d.clips[0];
  const Motion at_origin = features_to_motion(clip.features, clip_rig(d, 0));
  std::vector<Eigen::Vector3f> pos;
  forward_kinematics(at_origin, 0, pos);
  CHECK(std::hypot(pos[0].x(), pos[0].z()) < 1e-4f);
  CHECK(max_joint_error(*clip.motion, at_origin) > 1.0f);
}

TEST_CASE("features -> motion round trip on real Bandai Namco clips", "[features][bandai]") {
  if (!test::have_bandai()) SAAE_SKIP("../shared/data/bandai-namco is absent");
  for (const char* name : {"dataset-1_walk_sad_001.bvh", "dataset-1_run_happy_001.bvh",
                           "dataset-1_dance-short_musical_001.bvh"}) {
    const std::string path = (test::bandai_dir(1) / "data" / name).string();
    if (!std::filesystem::exists(path)) continue;
    const Motion m = load_bvh(path).motion;
    const int tj = find_trajectory_joint(m);
    CHECK(m.skeleton.joints[tj].name == "Hips");
    const FeatureMatrix X = motion_to_features(m, tj);
    CHECK(X.cols() == 136);
    const Motion back = features_to_motion(X, make_feature_rig(m, tj), trajectory_start(m, tj));
    const float err = max_joint_error(m, back);
    INFO(name << ": largest joint error " << err << " cm");
    CHECK(err / skeleton_height(m) < 1e-4f);
  }
}

TEST_CASE("a trajectory joint without position channels moves its root instead", "[features]") {
  // Hips moves and turns under a still joint_Root, as in Bandai's files.
  Motion m = make_rest_motion(rooted_chain(), 20, 1 / 30.f);
  for (int f = 0; f < m.frames; ++f) {
    m.translation(f, 1) = Eigen::Vector3f(3.0f * f, 90.0f + std::sin(0.5f * f), -2.0f * f);
    m.rotation(f, 1) = yaw(0.05f * f);
  }
  const FeatureMatrix X = motion_to_features(m, 1);
  const FeatureRig rig = make_feature_rig(m, 1);
  const Motion same = features_to_motion(X, rig, trajectory_start(m, 1));
  CHECK(max_joint_error(m, same) < 1e-3f);
  // The same rig with the conventional layout (positions on the root only),
  // as a model file stores its skeleton: same world poses, a still Hips
  // translation and a moving root.
  FeatureRig conventional = rig;
  conventional.skeleton.joints[1].channels = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  conventional.skeleton.joints[2].channels = conventional.skeleton.joints[1].channels;
  const Motion moved = features_to_motion(X, conventional, trajectory_start(m, 1));
  // Every joint below the root is where it was; the root itself now
  // follows under the Hips instead of staying at the origin.
  for (int f = 0; f < moved.frames; ++f) {
    std::vector<Eigen::Vector3f> a, b;
    forward_kinematics(m, f, a);
    forward_kinematics(moved, f, b);
    for (int j = 1; j < 3; ++j) CHECK((a[j] - b[j]).norm() < 1e-3f);
    CHECK((b[1] - b[0] - rig.translations[1]).norm() < 1e-3f);  // Hips at its rest offset from the unrotated root
  }
  for (int f = 0; f < moved.frames; ++f) CHECK((moved.translation(f, 1) - rig.translations[1]).norm() < 1e-5f);
  CHECK((moved.translation(19, 0) - moved.translation(0, 0)).norm() > 50.0f);
}

TEST_CASE("features_to_motion refuses a rig of another size", "[features]") {
  Motion m = make_rest_motion(rooted_chain(), 3, 1 / 30.f);
  const FeatureMatrix X = motion_to_features(m, 0);
  FeatureRig rig = make_feature_rig(m, 0);
  rig.skeleton.joints.pop_back();
  CHECK_THROWS_AS(features_to_motion(X, rig), Error);
  CHECK_THROWS_AS(motion_to_features(m, 7), Error);
}
