#include <catch2/catch.hpp>

#include <cmath>
#include <map>

#include "core/data/demo_corpus.h"
#include "core/motion/kinematics.h"

using namespace saae;

namespace {

// Measures of one clip that the emotions are meant to change.
struct Measures {
  float speed = 0;       // cm/s of the hips over the ground
  float head_pitch = 0;  // degrees, + looking down (head's forward axis below horizontal)
  float trunk_lean = 0;  // cm the neck is ahead of the hips, in the facing direction
  float arm_swing = 0;   // cm range of the left hand's forward position relative to the hips
  float jerk = 0;        // mean |third difference| of joint positions, cm/frame^3
};

Measures measure(const Motion& m) {
  Measures out;
  std::vector<Eigen::Vector3f> p, prev1, prev2, prev3;
  std::vector<Eigen::Quaternionf> r;
  const int head = m.skeleton.find("Head"), neck = m.skeleton.find("Neck"), hand = m.skeleton.find("Hand_L");
  float lo = 1e9f, hi = -1e9f;
  double jerk = 0;
  long jerk_n = 0;
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(m, f, p, &r);
    Eigen::Vector3f fwd = r[0] * Eigen::Vector3f::UnitZ();
    fwd.y() = 0;
    fwd.normalize();
    const Eigen::Vector3f look = r[head] * Eigen::Vector3f::UnitZ();
    out.head_pitch += std::asin(std::clamp(-look.y(), -1.0f, 1.0f)) * 180.0f / static_cast<float>(M_PI);
    out.trunk_lean += (p[neck] - p[0]).dot(fwd);
    const float h = (p[hand] - p[0]).dot(fwd);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
    if (f >= 3)
      for (size_t j = 0; j < p.size(); ++j, ++jerk_n)
        jerk += (p[j] - 3 * prev1[j] + 3 * prev2[j] - prev3[j]).norm();
    prev3 = prev2;
    prev2 = prev1;
    prev1 = p;
  }
  std::vector<Eigen::Vector3f> first, last;
  forward_kinematics(m, 0, first);
  forward_kinematics(m, m.frames - 1, last);
  const Eigen::Vector3f d = last[0] - first[0];
  out.speed = std::hypot(d.x(), d.z()) / m.duration();
  out.head_pitch /= m.frames;
  out.trunk_lean /= m.frames;
  out.arm_swing = hi - lo;
  out.jerk = static_cast<float>(jerk / std::max(1L, jerk_n));
  return out;
}

// Measures averaged over the takes of each (activity, emotion).
std::map<std::pair<std::string, std::string>, Measures> measure_corpus(const std::vector<LabelledMotion>& motions) {
  const auto acts = demo_activities();
  const auto emos = demo_emotions();
  std::map<std::pair<std::string, std::string>, Measures> sum;
  std::map<std::pair<std::string, std::string>, int> n;
  for (const LabelledMotion& lm : motions) {
    const auto key = std::make_pair(acts[lm.activity], emos[lm.emotion]);
    const Measures m = measure(lm.motion);
    Measures& s = sum[key];
    s.speed += m.speed;
    s.head_pitch += m.head_pitch;
    s.trunk_lean += m.trunk_lean;
    s.arm_swing += m.arm_swing;
    s.jerk += m.jerk;
    ++n[key];
  }
  for (auto& [key, s] : sum) {
    const float k = 1.0f / n[key];
    s.speed *= k;
    s.head_pitch *= k;
    s.trunk_lean *= k;
    s.arm_swing *= k;
    s.jerk *= k;
  }
  return sum;
}

}  // namespace

TEST_CASE("demo corpus: 6 activities x 6 emotions x 3 takes of 3-5 s at 30 fps", "[demo]") {
  const Dataset d = make_demo_corpus();
  CHECK(d.source == "demo");
  CHECK(d.activities == std::vector<std::string>{"walk", "run", "jump", "wave", "bow", "lift"});
  CHECK(d.emotions == std::vector<std::string>{"neutral", "happy", "sad", "angry", "proud", "tired"});
  REQUIRE(d.clips.size() == 108);
  for (const auto& row : label_table(d))
    for (int count : row) CHECK(count == 3);
  CHECK(d.joints() == 21);
  CHECK(d.dim() == 130);
  CHECK(d.rig.layout.trajectory_joint == 0);
  for (const Clip& c : d.clips) {
    CHECK(c.frame_time == Approx(1.0 / 30));
    CHECK(c.frames >= 90);
    CHECK(c.frames <= 150);
    CHECK(c.features.allFinite());
  }
}

TEST_CASE("demo corpus is deterministic in its seed", "[demo]") {
  const Dataset a = make_demo_corpus({.seed = 5});
  const Dataset b = make_demo_corpus({.seed = 5});
  const Dataset c = make_demo_corpus({.seed = 6});
  REQUIRE(a.clips.size() == b.clips.size());
  bool same = true, differs = false;
  for (size_t i = 0; i < a.clips.size(); ++i) {
    same = same && a.clips[i].frames == b.clips[i].frames && a.clips[i].features == b.clips[i].features;
    differs = differs || a.clips[i].frames != c.clips[i].frames ||
              (a.clips[i].features - c.clips[i].features).cwiseAbs().maxCoeff() > 1e-3f;
  }
  CHECK(same);
  CHECK(differs);
  // Takes of one combination differ from each other too.
  CHECK(a.clips[0].features.row(0) != a.clips[1].features.row(0));
}

TEST_CASE("demo corpus: emotions change tempo and posture and arm swing and jerk as described", "[demo]") {
  const auto m = measure_corpus(demo_motions());
  auto at = [&](const char* a, const char* e) { return m.at({a, e}); };
  // Walking speed: sad and tired are slow, happy, angry and proud fast.
  CHECK(at("walk", "sad").speed < 0.85f * at("walk", "neutral").speed);
  CHECK(at("walk", "tired").speed < 0.85f * at("walk", "neutral").speed);
  CHECK(at("walk", "happy").speed > 1.1f * at("walk", "neutral").speed);
  CHECK(at("walk", "angry").speed > 1.1f * at("walk", "neutral").speed);
  CHECK(at("walk", "sad").speed < at("walk", "happy").speed);
  CHECK(at("run", "tired").speed < at("run", "neutral").speed);
  // Head pitch: sad and tired look down, proud and happy up.
  for (const char* a : {"walk", "run", "wave"}) {
    INFO(a);
    CHECK(at(a, "sad").head_pitch > at(a, "neutral").head_pitch + 10);
    CHECK(at(a, "tired").head_pitch > at(a, "neutral").head_pitch + 5);
    CHECK(at(a, "proud").head_pitch < at(a, "neutral").head_pitch - 5);
    CHECK(at(a, "happy").head_pitch < at(a, "neutral").head_pitch);
    // The trunk: flexed when sad, upright or extended when proud.
    CHECK(at(a, "sad").trunk_lean > at(a, "proud").trunk_lean + 3);
  }
  // Arm swing while walking: big when happy, small when sad or tired.
  CHECK(at("walk", "happy").arm_swing > 1.2f * at("walk", "neutral").arm_swing);
  CHECK(at("walk", "sad").arm_swing < 0.7f * at("walk", "neutral").arm_swing);
  CHECK(at("walk", "tired").arm_swing < 0.7f * at("walk", "neutral").arm_swing);
  // Angry is jerkier than neutral in every activity.
  for (const char* a : {"walk", "run", "jump", "wave", "bow", "lift"}) {
    INFO(a);
    CHECK(at(a, "angry").jerk > at(a, "neutral").jerk);
  }
}

TEST_CASE("demo corpus: feet stay on the ground and walkers travel while the rest stay on the spot", "[demo]") {
  for (const LabelledMotion& lm : demo_motions({.takes = 1})) {
    INFO(lm.name);
    const Motion& m = lm.motion;
    const int toes[2] = {m.skeleton.find("Toes_L"), m.skeleton.find("Toes_R")};
    std::vector<Eigen::Vector3f> p, prev;
    std::vector<Eigen::Quaternionf> r;
    float lowest = 1e9f;
    double slide = 0, travel = 0;
    for (int f = 0; f < m.frames; ++f) {
      forward_kinematics(m, f, p, &r);
      const float low = std::min(p[toes[0]].y(), p[toes[1]].y());
      lowest = std::min(lowest, low);
      if (f > 0) {
        // The lower foot's ball should hardly slide while the hips move on.
        const int k = p[toes[0]].y() <= p[toes[1]].y() ? toes[0] : toes[1];
        const Eigen::Vector3f d = p[k] - prev[k];
        if (p[k].y() < 1.0f) slide += std::hypot(d.x(), d.z());
        travel += std::hypot(p[0].x() - prev[0].x(), p[0].z() - prev[0].z());
      }
      prev = p;
    }
    CHECK(lowest > -0.5f);  // never through the floor
    std::vector<Eigen::Vector3f> a, b;
    forward_kinematics(m, 0, a);
    forward_kinematics(m, m.frames - 1, b);
    const float net = std::hypot(b[0].x() - a[0].x(), b[0].z() - a[0].z());
    if (lm.activity == 0) {
      CHECK(net > 100.0f);
      // Tired walkers drag their feet by design; everyone else plants them.
      if (lm.emotion != 5) CHECK(slide < 0.15 * travel);
    } else if (lm.activity == 1) {
      CHECK(net > 300.0f);
    } else {
      CHECK(net < 60.0f);
    }
  }
}
