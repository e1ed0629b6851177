#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <ostream>

#include "core/eval/metrics.h"
#include "core/motion/foot_contacts.h"
#include "core/motion/foot_lock.h"
#include "core/motion/kinematics.h"

using namespace saae;

namespace {

const std::vector<Channel> kRootChannels{Channel::Xposition, Channel::Yposition,
                                         Channel::Zposition, Channel::Zrotation,
                                         Channel::Xrotation, Channel::Yrotation};
const std::vector<Channel> kRotChannels{Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};

// A biped 170 units tall at scale 1 (centimetres): hips 85 up, legs of a
// 42 thigh, a 40 shin, an ankle 5 over the toe and a toe 12 ahead of it.
Skeleton biped(float s = 1.0f, bool toes = true) {
  Skeleton k;
  k.joints.push_back({"Hips", -1, Eigen::Vector3f(0, 85, 0) * s, kRootChannels});
  k.joints.push_back({"Spine", 0, Eigen::Vector3f(0, 10, 0) * s, kRotChannels});
  k.joints.push_back({"Neck", 1, Eigen::Vector3f(0, 40, 0) * s, kRotChannels});
  k.joints.push_back({"Head", 2, Eigen::Vector3f(0, 28, 0) * s, kRotChannels});
  for (int side = 0; side < 2; ++side) {
    const float x = side == 0 ? 10.0f : -10.0f;
    const std::string tag = side == 0 ? "_L" : "_R";
    const int base = k.joint_count();
    k.joints.push_back({"UpperLeg" + tag, 0, Eigen::Vector3f(x, -5, 0) * s, kRotChannels});
    k.joints.push_back({"LowerLeg" + tag, base, Eigen::Vector3f(0, -42, 0) * s, kRotChannels});
    k.joints.push_back({"Foot" + tag, base + 1, Eigen::Vector3f(0, -40, 0) * s, kRotChannels});
    if (toes)
      k.joints.push_back({"Toes" + tag, base + 2, Eigen::Vector3f(0, -5, 12) * s, kRotChannels});
  }
  return k;
}

Eigen::Quaternionf rot_x(float radians) {
  return Eigen::Quaternionf(Eigen::AngleAxisf(radians, Eigen::Vector3f::UnitX()));
}

// Poses one leg of `biped` in its sagittal plane so that the ankle reaches
// (y, z) with the knee bent forward and the foot flat (world rotation
// identity). Written out in 2D here so the fixture does not rest on the
// IK under test.
void pose_leg(Motion& m, int f, int hip, float y, float z, float s) {
  const float l1 = 42 * s, l2 = 40 * s;
  std::vector<Eigen::Vector3f> p;
  forward_kinematics(m, f, p);
  const float dy = y - p[hip].y(), dz = z - p[hip].z();
  const float d = std::min(std::hypot(dy, dz), 0.999f * (l1 + l2));
  const float alpha = std::atan2(dz, -dy);  // the hip-ankle line's angle forward of straight down
  const float beta = std::acos(std::clamp((l1 * l1 + d * d - l2 * l2) / (2 * l1 * d), -1.0f, 1.0f));
  const float thigh = alpha + beta;
  const Eigen::Vector2f knee(-l1 * std::cos(thigh), l1 * std::sin(thigh));  // (y, z) from the hip
  const Eigen::Vector2f ankle(-d * std::cos(alpha), d * std::sin(alpha));
  const Eigen::Vector2f shin_v = ankle - knee;
  const float shin = std::atan2(shin_v.y(), -shin_v.x());
  // R_x(-a) turns the down-pointing bone forward by a.
  m.rotation(f, hip) = rot_x(-thigh);
  m.rotation(f, hip + 1) = rot_x(thigh - shin);
  m.rotation(f, hip + 2) = rot_x(shin);
}

// A walk whose stance feet slide forward at `slide` (cm/s at scale 1): the
// hips advance at 100 cm/s, each foot stands for 60% of a 1 s cycle, lifts
// 12 cm in its swing and is posed with pose_leg. `s` scales every length
// (0.01 for metres).
Motion sliding_walk(float s, float fps, float slide, float seconds = 4.0f) {
  Motion m = make_rest_motion(biped(s), static_cast<int>(seconds * fps), 1.0f / fps);
  const float speed = 100 * s, duty = 0.6f;
  const float half =
      0.5f * (speed - slide * s) * duty;  // how far the stance foot passes under the hip
  for (int f = 0; f < m.frames; ++f) {
    const float t = f / fps;
    const float hips_z = speed * t;
    m.translation(f, 0) = Eigen::Vector3f(0, 85 * s, hips_z);
    for (int side = 0; side < 2; ++side) {
      const float phase = std::fmod(t + 0.5f * side, 1.0f);
      float rel, y = 5 * s;
      if (phase < duty) {
        rel = half - 2 * half * phase / duty;
      } else {
        const float u = (phase - duty) / (1 - duty);
        rel = -half + 2 * half * 0.5f * (1 - std::cos(float(M_PI) * u));
        y += 12 * s * std::sin(float(M_PI) * u);
      }
      pose_leg(m, f, 4 + 4 * side, y, hips_z + rel, s);
    }
  }
  return m;
}

// A three-joint leg under a fixed pelvis, for the IK alone.
Skeleton leg_chain() {
  Skeleton k;
  k.joints.push_back({"Pelvis", -1, {0, 100, 0}, kRootChannels});
  k.joints.push_back({"Thigh", 0, {0, -45, 0}, kRotChannels});
  k.joints.push_back({"Shin", 1, {0, -40, 0}, kRotChannels});
  k.joints.push_back({"Ankle", 2, {0, -35, 0}, kRotChannels});
  return k;
}

// Applies a two_bone_ik answer to frame 0 of a leg_chain motion, through
// its documented contract (world deltas pre-multiplying world rotations).
void apply(Motion& m, const TwoBoneIk& ik) {
  std::vector<Eigen::Vector3f> p;
  std::vector<Eigen::Quaternionf> r;
  forward_kinematics(m, 0, p, &r);
  const Eigen::Quaternionf thigh = ik.hip * r[1], shin = ik.knee * r[2];
  m.rotation(0, 1) = r[0].conjugate() * thigh;
  m.rotation(0, 2) = thigh.conjugate() * shin;
}

// The knee's offset across the hip-ankle line, as a direction.
Eigen::Vector3f bend(const std::vector<Eigen::Vector3f>& p) {
  const Eigen::Vector3f ab = p[2] - p[1], ac = (p[3] - p[1]).normalized();
  return (ab - ab.dot(ac) * ac).normalized();
}

bool finite(const TwoBoneIk& ik) {
  return ik.hip.coeffs().allFinite() && ik.knee.coeffs().allFinite() &&
         ik.knee_position.allFinite() && ik.ankle_position.allFinite();
}

// The leg chain on one frame with the thigh and the knee turned about X (radians), and its world
// positions.
Motion bent_leg(float thigh, float knee, std::vector<Eigen::Vector3f>& p) {
  Motion m = make_rest_motion(leg_chain(), 1, 1 / 30.f);
  m.rotation(0, 1) = rot_x(thigh);
  m.rotation(0, 2) = rot_x(knee);
  forward_kinematics(m, 0, p);
  return m;
}

}  // namespace

TEST_CASE("two-bone IK puts the ankle on a reachable target", "[foot_lock]") {
  std::vector<Eigen::Vector3f> p;
  const Motion m = bent_leg(-0.4f, 0.9f, p);
  const Eigen::Vector3f pole = bend(p);
  for (const Eigen::Vector3f& target : {Eigen::Vector3f(10, 40, 15), Eigen::Vector3f(-20, 30, -10),
                                        Eigen::Vector3f(0, 90, 30), Eigen::Vector3f(5, 20, 2)}) {
    Motion out = m;
    const TwoBoneIk ik = two_bone_ik(p[1], p[2], p[3], target, pole);
    REQUIRE(ik.reached);
    apply(out, ik);
    std::vector<Eigen::Vector3f> q;
    forward_kinematics(out, 0, q);
    // 75 is the leg's length: within 1e-4 of it, relative.
    CHECK((q[3] - target).norm() < 1e-4f * 75);
    CHECK((ik.ankle_position - target).norm() < 1e-4f * 75);
    CHECK((q[2] - ik.knee_position).norm() < 1e-4f * 75);
    CHECK((q[1] - p[1]).norm() < 1e-6f);  // the hip does not move
  }
}

TEST_CASE("two-bone IK keeps the knee bending towards the pole", "[foot_lock]") {
  std::vector<Eigen::Vector3f> p;
  const Motion m = bent_leg(-0.3f, 0.6f, p);
  const Eigen::Vector3f before = bend(p);
  REQUIRE(before.z() > 0.5f);  // the knee points forward
  const Eigen::Vector3f target(8, 35, -12);
  for (float sign : {1.0f, -1.0f}) {
    Motion out = m;
    apply(out, two_bone_ik(p[1], p[2], p[3], target, sign * before));
    std::vector<Eigen::Vector3f> q;
    forward_kinematics(out, 0, q);
    CHECK((q[3] - target).norm() < 1e-4f * 75);
    // The knee lies in the plane of the hip, the target and the pole, on the pole's side.
    const Eigen::Vector3f ac = (target - p[1]).normalized();
    Eigen::Vector3f want = sign * before;
    want = (want - want.dot(ac) * ac).normalized();
    CHECK(bend(q).dot(want) > 0.999f);
  }
}

TEST_CASE("two-bone IK straightens the leg towards a target out of reach", "[foot_lock]") {
  std::vector<Eigen::Vector3f> p;
  Motion m = bent_leg(-0.5f, 1.0f, p);
  const Eigen::Vector3f target(40, -300, 80);
  const TwoBoneIk ik = two_bone_ik(p[1], p[2], p[3], target, bend(p));
  REQUIRE(finite(ik));
  CHECK_FALSE(ik.reached);
  apply(m, ik);
  std::vector<Eigen::Vector3f> q;
  forward_kinematics(m, 0, q);
  const Eigen::Vector3f dir = (target - p[1]).normalized();
  CHECK((q[3] - p[1]).norm() == Approx(75).epsilon(1e-5));  // full length
  CHECK((q[3] - p[1]).normalized().dot(dir) > 1 - 1e-6f);   // towards the target
  CHECK((q[2] - p[1]).normalized().dot(dir) > 1 - 1e-6f);   // knee on the line
}

TEST_CASE("two-bone IK gives no NaN on degenerate legs", "[foot_lock]") {
  const Eigen::Vector3f hip(0, 100, 0), knee(0, 55, 0), ankle(0, 15, 0);
  // Straight leg with a pole along it, no pole, a target on the hip.
  CHECK(finite(two_bone_ik(hip, knee, ankle, {0, 30, 5}, {0, -1, 0})));
  CHECK(finite(two_bone_ik(hip, knee, ankle, {0, 30, 5}, {0, 0, 0})));
  CHECK(finite(two_bone_ik(hip, knee, ankle, hip, {0, 0, 1})));
  // A straight leg bent by a target closer than its length bends towards the pole.
  const TwoBoneIk bent = two_bone_ik(hip, knee, ankle, {0, 30, 0}, {0, 0, 1});
  CHECK(bent.reached);
  CHECK(bent.knee_position.z() > 10);
  // Zero-length bones: the remaining bone points at the target.
  const TwoBoneIk no_thigh = two_bone_ik(hip, hip, ankle, {30, 100, 0}, {0, 0, 1});
  REQUIRE(finite(no_thigh));
  CHECK((no_thigh.ankle_position - Eigen::Vector3f(85, 100, 0)).norm() < 1e-3f);
  CHECK(finite(two_bone_ik(hip, knee, knee, {30, 100, 0}, {0, 0, 1})));
  CHECK(finite(two_bone_ik(hip, hip, hip, {30, 100, 0}, {0, 0, 1})));
  // A fully folded leg (ankle on the hip).
  CHECK(finite(two_bone_ik(hip, knee, hip, {0, 30, 0}, {0, 0, 1})));
}

TEST_CASE("two-bone IK bends a knee that is bent backward towards the pole", "[foot_lock]") {
  // A leg a degree past straight, its knee bent backward as a generated
  // knee flickers, and a target 10 cm nearer the hip than the leg is long
  // (75): the knee must bend about 60 degrees, and it goes the pole's way (forward) by swinging the
  // thigh, not by bending backward and turning the leg half a turn about its
  // own axis to face the pole.
  std::vector<Eigen::Vector3f> p;
  const Motion m = bent_leg(0.01f, -0.02f, p);
  REQUIRE(bend(p).z() < -0.9f);  // the knee points backward
  const Eigen::Vector3f target = p[1] + (p[3] - p[1]).normalized() * 65.0f;
  const TwoBoneIk ik = two_bone_ik(p[1], p[2], p[3], target, Eigen::Vector3f::UnitZ());
  REQUIRE(ik.reached);
  Motion out = m;
  apply(out, ik);
  std::vector<Eigen::Vector3f> q;
  forward_kinematics(out, 0, q);
  CHECK((q[3] - target).norm() < 1e-4f * 75);
  CHECK(bend(q).z() > 0.99f);
  // The thigh turns by its swing alone, about 30 degrees.
  const float hip_turn = 2 * std::acos(std::min(1.0f, std::abs(ik.hip.w())));
  CHECK(hip_turn < 0.7f);
}

TEST_CASE("legs are found from the feet up, with or without toes", "[foot_lock]") {
  const Skeleton k = biped();
  const std::vector<Leg> legs = find_legs(k);
  REQUIRE(legs.size() == 2);
  CHECK(legs[0].hip == k.find("UpperLeg_L"));
  CHECK(legs[0].knee == k.find("LowerLeg_L"));
  CHECK(legs[0].ankle == k.find("Foot_L"));
  CHECK(legs[0].toe == k.find("Toes_L"));
  CHECK(legs[1].toe == k.find("Toes_R"));
  // Without toes the foot's end joint is the ankle.
  const Skeleton no_toes = biped(1.0f, false);
  const std::vector<Leg> bare = find_legs(no_toes);
  REQUIRE(bare.size() == 2);
  CHECK(bare[0].ankle == no_toes.find("Foot_L"));
  CHECK(bare[0].toe == bare[0].ankle);
  CHECK(bare[1].knee == no_toes.find("LowerLeg_R"));
  // A chain hanging from the root has no hip that could turn alone.
  Skeleton short_leg;
  short_leg.joints.push_back({"Hips", -1, {0, 50, 0}, kRootChannels});
  short_leg.joints.push_back({"Knee", 0, {0, -25, 0}, kRotChannels});
  short_leg.joints.push_back({"Foot", 1, {0, -25, 0}, kRotChannels});
  CHECK(find_legs(short_leg).empty());
}

TEST_CASE("contacts of a stepping foot follow hysteresis and a minimum length", "[foot_lock]") {
  for (float s : {1.0f, 0.01f}) {  // centimetres and metres
    Motion m = make_rest_motion(biped(s), 120, 1 / 30.f);
    // Toes are at hips - 92 on a straight leg; the ground is at 0. The legs
    // are 82 long, so contacts enter under 3.28 and 82 per second and leave
    // over 4.92 and 123 per second.
    const auto put = [&](int f, float toe_y, float z) {
      m.translation(f, 0) = Eigen::Vector3f(0, (92 + toe_y) * s, z * s);
    };
    float z = 0;
    for (int f = 0; f < 120; ++f) {
      float y = 0;
      if (f >= 15 && f < 22) y = 4.2f;              // hovers between enter and exit
      if (f >= 22 && f < 40) y = f == 30 ? 0 : 15;  // a swing, with a one-frame dip to the ground
      if (f >= 40 && f < 46) y = 4.2f;              // hovers again, but not after a contact
      if (f == 55) y = 8;                           // a one-frame gap inside a plant
      if (f >= 66 && f < 69) y = 12;                // a step up ...
      if (f >= 69 && f < 90) {                      // ... onto a skim along the floor at 300 per
        y = 2;                                      // second, never slow: no stance
        z += 10;
      }
      if (f >= 90 && f < 96) y = 12;  // and up again before the last plant
      put(f, y, z);
    }
    const FootContacts c = find_contacts(m, foot_joints(m.skeleton));
    CHECK(c.ground == Approx(0).margin(1e-4 * s));
    REQUIRE(c.runs.size() == 2);
    for (const std::vector<ContactRun>& runs : c.runs) {
      REQUIRE(runs.size() == 3);
      CHECK(runs[0].first == 0);
      // Hysteresis keeps the hovering foot down until the low-passed track
      // climbs towards the swing, a frame before it starts.
      CHECK(runs[0].last >= 19);
      CHECK(runs[0].last <= 21);
      // The dip at 30 and the hover at 40 are no contacts; the plant starts
      // as the low-passed foot comes under the enter height, the gap at 55
      // is filled, and the plant ends as the step up begins.
      CHECK(runs[1].first >= 45);
      CHECK(runs[1].first <= 47);
      CHECK(runs[1].last >= 64);
      CHECK(runs[1].last <= 66);
      CHECK(runs[2].first >= 95);  // the skim is no contact; the last plant is
      CHECK(runs[2].first <= 97);
      CHECK(runs[2].last == 119);
    }
    CHECK_FALSE(c.in_contact[0][30]);
    CHECK(c.in_contact[0][55]);
    for (int f = 69; f < 90; ++f) CHECK_FALSE(c.in_contact[0][f]);
    // Without hysteresis the hover at 15..21 is lost.
    ContactOptions strict;
    strict.exit_factor = 1.0f;
    CHECK(find_contacts(m, foot_joints(m.skeleton), strict).runs[0][0].last <= 16);
  }
}

TEST_CASE("contacts of a jittering planted foot are one contact", "[foot_lock]") {
  // A foot that stands for 2 s but shakes by up to 3 cm a frame across the
  // floor and 1 cm up and down, as a generated one does: its raw speed
  // reads up to 250 cm/s.
  Motion m = make_rest_motion(biped(), 60, 1 / 30.f);
  std::uint32_t state = 12345;
  const auto jitter = [&] {  // a fixed pseudo-random sequence in [-1, 1]
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1u << 23) - 1.0f;
  };
  for (int f = 0; f < m.frames; ++f)
    m.translation(f, 0) = Eigen::Vector3f(3 * jitter(), 92 + 1 + jitter(), 3 * jitter());
  const std::vector<int> feet = foot_joints(m.skeleton);
  const FootContacts c = find_contacts(m, feet);
  for (const std::vector<ContactRun>& runs : c.runs) {
    REQUIRE(runs.size() == 1);
    CHECK(runs[0].first == 0);
    CHECK(runs[0].last == 59);
  }
}

TEST_CASE("leg length comes from the bones, whatever the rest pose", "[foot_lock]") {
  Skeleton k = biped();
  CHECK(leg_length(k) == Approx(82));
  // The same legs laid along Z in the rest pose, as some rigs store them.
  for (int j = 4; j < k.joint_count(); ++j) {
    const Eigen::Vector3f o = k.joints[j].offset;
    k.joints[j].offset = Eigen::Vector3f(o.x(), o.z(), o.y());
  }
  CHECK(leg_length(k) == Approx(82));
  CHECK(leg_length(biped(0.01f)) == Approx(0.82f));
}

namespace {

// The lowest ankle or toe height of the clip over its legs.
float lowest_foot(const Motion& m) {
  const std::vector<Eigen::Vector3f> p = world_positions(m);
  float low = 1e30f;
  for (int f = 0; f < m.frames; ++f)
    for (const Leg& leg : find_legs(m.skeleton))
      for (int j : {leg.ankle, leg.toe})
        low = std::min(low, p[size_t(f) * m.joint_count() + j].y());
  return low;
}

}  // namespace

TEST_CASE("foot lock stops a sliding walk's feet in any unit and frame rate", "[foot_lock]") {
  struct Case {
    float scale, fps;
  };
  for (const Case c :
       {Case{1.0f, 30.0f}, Case{0.01f, 30.0f}, Case{0.01f, 120.0f}, Case{1.0f, 60.0f}}) {
    INFO("scale " << c.scale << " fps " << c.fps);
    const Motion in = sliding_walk(c.scale, c.fps, 30);
    FootLockStats stats;
    const Motion out = foot_lock(in, {}, &stats);
    const Plausibility before = plausibility(in), after = plausibility(out);
    const Plausibility clean = plausibility(sliding_walk(c.scale, c.fps, 0));
    INFO("foot_skating " << before.foot_skating << " -> " << after.foot_skating << " (no slide "
                         << clean.foot_skating << "), jerk " << before.jerk << " -> " << after.jerk
                         << " (no slide " << clean.jerk << "), contacts " << stats.contacts);
    CHECK(stats.legs == 2);
    CHECK(stats.contacts == 9);  // 4 stances of the left foot, 5 of the right (two cut by the clip)
    CHECK(stats.unreachable == 0);
    // 30 cm/s of slide in stance: what is left is the metric's floor, the
    // frames where a foot lifts off or lands still low but moving, which the
    // same walk without any slide has as well.
    CHECK(before.foot_skating > 25 * c.scale);
    CHECK(after.foot_skating < 0.25 * before.foot_skating);
    CHECK(after.foot_skating < 1.1 * clean.foot_skating);
    // The slide's distance has to be made up in the swing, so the jerk rises
    // over the sliding input's (by about 1.6x here); what it must not do is
    // exceed that of the walk that never slid, as popping into and out of
    // the locks would (2.4x at 30 fps without blends).
    CHECK(after.jerk < 1.15 * clean.jerk);
    CHECK(lowest_foot(out) >= lowest_foot(in) - 1e-4f * c.scale);

    // Nothing above the legs changes: skeleton, translations, and every
    // local rotation but those of the hips, knees and ankles.
    REQUIRE(out.frames == in.frames);
    CHECK(out.translations == in.translations);
    CHECK(out.skeleton.joint_count() == in.skeleton.joint_count());
    const std::vector<Leg> legs = find_legs(in.skeleton);
    for (int j = 0; j < in.joint_count(); ++j) {
      bool leg = false;
      for (const Leg& l : legs) leg = leg || j == l.hip || j == l.knee || j == l.ankle;
      if (leg) continue;
      for (int f = 0; f < in.frames; ++f)
        CHECK(out.rotation(f, j).coeffs() == in.rotation(f, j).coeffs());
    }
    const std::vector<Eigen::Vector3f> p = world_positions(in), q = world_positions(out);
    for (int f = 0; f < in.frames; ++f)
      for (int j = 0; j < 4; ++j)
        CHECK(p[size_t(f) * in.joint_count() + j] == q[size_t(f) * in.joint_count() + j]);

    // Inside a contact the toe holds still: exactly where the leg reaches
    // easily, within 2% of the body's height where the held foot is near
    // the leg's full extension and the soft reach keeps the knee from
    // snapping straight (this walk's stance legs are nearly straight), and
    // at the contact's ends, where the bend's low-pass already feels the
    // swing's bent knee (1.73% measured; 1.5% before that low-pass).
    const FootContacts contacts = find_contacts(in, {legs[0].toe});
    REQUIRE(!contacts.runs[0].empty());
    const ContactRun run = contacts.runs[0][contacts.runs[0].size() / 2];
    const Eigen::Vector3f held = q[size_t(run.first) * in.joint_count() + legs[0].toe];
    for (int f = run.first; f <= run.last; ++f)
      CHECK((q[size_t(f) * in.joint_count() + legs[0].toe] - held).norm() <
            0.02f * rest_height(in.skeleton));
  }
}

TEST_CASE("foot lock keeps every foot above a given ground", "[foot_lock]") {
  const Motion in = sliding_walk(1.0f, 30.0f, 30);
  const float ground = lowest_foot(in) + 2.0f;  // 2 cm above the lowest foot
  FootLockOptions options;
  options.contacts.ground = ground;
  FootLockStats stats;
  const Motion out = foot_lock(in, options, &stats);
  CHECK(lowest_foot(in) < ground - 1.9f);
  CHECK(lowest_foot(out) >= ground - 1e-3f);
  // The planted toes stand on that ground, not under nor over it.
  const Leg leg = find_legs(in.skeleton)[0];
  const FootContacts contacts = find_contacts(in, {leg.toe}, options.contacts);
  const ContactRun run = contacts.runs[0][1];
  const std::vector<Eigen::Vector3f> q = world_positions(out);
  for (int f = run.first; f <= run.last; ++f) {
    // On it where the leg reaches, a little over it where the soft reach
    // keeps a nearly straight stance leg from snapping straight (and the
    // bend's low-pass rounds that off).
    const float y = q[size_t(f) * out.joint_count() + leg.toe].y();
    CHECK(y >= ground - 1e-3f);
    CHECK(y <= ground + 0.02f * rest_height(in.skeleton));
  }
  // The lift is smoothed: a foot that swings down past this ground meets it
  // without the kink in its speed that raising frame by frame gives (which
  // the options without the bend's low-pass, and so without the smoothing, keep).
  FootLockOptions hard = options;
  hard.bend_smooth_seconds = 0;
  const std::vector<Eigen::Vector3f> r = world_positions(foot_lock(in, hard));
  const auto sharpest = [&](const std::vector<Eigen::Vector3f>& w) {
    float most = 0;
    for (int f = 2; f < out.frames; ++f) {
      const auto y = [&](int g) { return w[size_t(g) * out.joint_count() + leg.toe].y(); };
      most = std::max(most, std::abs(y(f) - 2 * y(f - 1) + y(f - 2)));
    }
    return most;
  };
  INFO("largest second difference of the toe's height: smoothed lift " << sharpest(q) << ", frame by frame "
                                                                       << sharpest(r));
  CHECK(sharpest(q) < 0.8f * sharpest(r));
  CHECK(lowest_foot(foot_lock(in, hard)) >= ground - 1e-3f);
}

TEST_CASE("foot lock with a floor stands a sunken or raised clip on it", "[foot_lock]") {
  // Locked where it is, the walk's lowest ankle or toe is on the ground the
  // lock held its feet on. Moved 10 cm down (a generated clip sunk under its
  // data's floor) or 6 up, and locked with the floor at that height, the
  // clip's feet come down on the floor again and none goes under it. The
  // move is the whole change: the clip is the one the lock makes where it
  // was, the body raised or lowered by the same height on every frame.
  // Without the floor the lock keeps the clip's own height.
  const Motion walk = sliding_walk(1.0f, 30.0f, 20);
  FootLockStats here;
  const float floor = lowest_foot(foot_lock(walk, {}, &here));
  CHECK(here.ground == Approx(floor).margin(1e-3));
  for (const float shift : {-10.0f, 6.0f}) {
    CAPTURE(shift);
    Motion moved = walk;
    for (int f = 0; f < moved.frames; ++f) moved.translation(f, 0).y() += shift;
    FootLockOptions options;
    options.floor = floor;
    FootLockStats st;
    const Motion out = foot_lock(moved, options, &st);
    CHECK(lowest_foot(out) == Approx(floor).margin(1e-3));
    CHECK(st.ground == floor);
    CHECK(st.locked_frames == here.locked_frames);
    const Motion as_is = foot_lock(moved);
    CHECK(lowest_foot(as_is) == Approx(floor + shift).margin(1e-3));
    const std::vector<Eigen::Vector3f> p = world_positions(out), q = world_positions(as_is);
    const float up = p[0].y() - q[0].y();
    CHECK(up == Approx(-shift).margin(1e-3));
    for (std::size_t i = 0; i < p.size(); ++i) {
      CHECK(p[i].x() == Approx(q[i].x()).margin(1e-3));
      CHECK(p[i].y() == Approx(q[i].y() + up).margin(1e-3));
      CHECK(p[i].z() == Approx(q[i].z()).margin(1e-3));
    }
  }
}

TEST_CASE("foot lock leaves a clip without legs unchanged", "[foot_lock]") {
  // A knee hanging from the root: no hip could turn without the body.
  Skeleton k;
  k.joints.push_back({"Hips", -1, {0, 50, 0}, kRootChannels});
  k.joints.push_back({"Knee", 0, {0, -25, 0}, kRotChannels});
  k.joints.push_back({"Foot", 1, {0, -25, 0}, kRotChannels});
  Motion m = make_rest_motion(k, 10, 1 / 30.f);
  for (int f = 0; f < m.frames; ++f) {
    m.translation(f, 0).z() = 10.0f * f;
    m.rotation(f, 1) = rot_x(0.05f * f);
  }
  FootLockStats stats;
  const Motion out = foot_lock(m, {}, &stats);
  CHECK(stats.legs == 0);
  CHECK(out.rotations.size() == m.rotations.size());
  for (size_t i = 0; i < m.rotations.size(); ++i)
    CHECK(out.rotations[i].coeffs() == m.rotations[i].coeffs());
}

TEST_CASE("foot lock leaves a walk that does not slide nearly as it was", "[foot_lock]") {
  const Motion in = sliding_walk(1.0f, 30.0f, 0);
  FootLockStats stats;
  const Motion out = foot_lock(in, {}, &stats);
  CHECK(stats.contacts == 9);
  // The planted toes stand still already and stay where they are (checked
  // below). The swings are moved: a contact holds the toe on its last low
  // frames, where this walk's foot already lifts and moves, and the swing
  // out of it carries that difference; measured, by up to 11 cm at the knee.
  // That is a known cost of judging contacts on the smooth track; this bound
  // is what the pass does today, not what it should do.
  const std::vector<Eigen::Vector3f> p = world_positions(in), q = world_positions(out);
  // A contact cut by the clip's end (the foot still landing on the last
  // frames) is held where it is slowest and moves the swing into it more:
  // the frames of the last stride are left out.
  float worst = 0;
  const size_t last_stride = size_t(in.frames - 30) * in.joint_count();
  for (size_t i = 0; i < last_stride; ++i) worst = std::max(worst, (p[i] - q[i]).norm());
  size_t at = 0;
  for (size_t i = 0; i < last_stride; ++i)
    if ((p[i] - q[i]).norm() == worst) at = i;
  INFO("worst at frame " << at / in.joint_count() << " joint " << at % in.joint_count());
  CHECK(worst < 12.0f);
  const Leg leg = find_legs(in.skeleton)[0];
  const FootContacts contacts = find_contacts(in, {leg.toe});
  const ContactRun run = contacts.runs[0][1];
  // The bend's low-pass (bend_smooth_seconds) moves a held toe along the leg
  // by its bias on a hip-to-ankle distance that curves as the hip passes
  // over the foot (up to 0.035 units on this 170-unit body), and the
  // smoothed lift above the ground raises it by a little of what the frames
  // around it need: up to 0.165 units in all (1.65 mm on a person), and 0.41
  // two frames before the foot lifts, where the low-pass already feels the
  // swing's bent knee; under 1e-3 with neither.
  for (int f = run.first + 2; f <= run.last - 2; ++f)
    CHECK((p[size_t(f) * in.joint_count() + leg.toe] - q[size_t(f) * in.joint_count() + leg.toe])
              .norm() < (f < run.last - 2 ? 0.2f : 0.5f));
}

namespace {

// The sliding walk with every joint's world position shaken as a generated
// clip's are: the root by up to `amount` in each direction and each leg's
// hip, knee and ankle turned by up to `amount` / 100 radians, a fixed
// pseudo-random sequence per frame.
// A fixed pseudo-random sequence in [-1, 1) (a linear congruential generator).
struct Jitter {
  std::uint32_t state;
  float operator()() {
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1u << 23) - 1.0f;
  }
};

Motion jittery(Motion m, float amount) {
  Jitter jitter{777};
  for (int f = 0; f < m.frames; ++f) {
    m.translation(f, 0) += amount * Eigen::Vector3f(jitter(), jitter(), jitter());
    for (int j = 4; j < m.joint_count(); ++j)
      m.rotation(f, j) = (rot_x(0.01f * amount * jitter()) * m.rotation(f, j)).normalized();
  }
  return m;
}

}  // namespace

TEST_CASE(
    "foot lock on a jittering sliding walk stops the slide, lowers the jerk and keeps the feet "
    "above the ground",
    "[foot_lock]") {
  const Motion in = jittery(sliding_walk(1.0f, 30.0f, 30), 0.7f);
  FootLockStats stats;
  const Motion out = foot_lock(in, {}, &stats);
  const Plausibility before = plausibility(in), after = plausibility(out);
  INFO("foot_skating " << before.foot_skating << " -> " << after.foot_skating << ", jerk "
                       << before.jerk << " -> " << after.jerk << ", contacts " << stats.contacts);
  // One contact per stance, as on the clean walk: the jitter does not break them up.
  CHECK(stats.contacts == 9);
  CHECK(after.foot_skating < 0.25 * before.foot_skating);
  // The lock makes up the slide in the swing but takes out the feet's
  // jitter: the clip comes out less jerky than it went in.
  CHECK(after.jerk < before.jerk);
  // No ankle or toe under the ground the contacts found (the lowest
  // low-passed foot), and so none under the raw clip's lowest foot either.
  std::vector<int> toes;
  for (const Leg& leg : find_legs(in.skeleton)) toes.push_back(leg.toe);
  const float ground = find_contacts(in, toes).ground;
  CHECK(lowest_foot(out) >= ground - 1e-3f);
  CHECK(lowest_foot(out) >= lowest_foot(in));
}

TEST_CASE("foot lock's jerk guard smooths a correction that makes the legs jerkier than they were",
          "[foot_lock]") {
  // A clean walk sliding at 60 cm/s: its slide can only be made up in its
  // swings, which raises its jerk (7,454 to 8,780 without the guard); the
  // guard low-passes both legs' corrections until the legs are no jerkier
  // than they came in (6,821), and most of the slide stays out (skating 59
  // to 4.8 unguarded, 7.8 guarded). That is without the bend's low-pass,
  // which on its own brings this walk's jerk down to 6,167 with the slide
  // out (skating 2.2; checked at the end), so that the guard has nothing to do.
  const Motion sliding = sliding_walk(1.0f, 30.0f, 60);
  FootLockOptions guarded_options;
  guarded_options.bend_smooth_seconds = 0;
  FootLockOptions unguarded = guarded_options;
  unguarded.jerk_guard_steps = 0;
  FootLockStats guarded_stats, unguarded_stats;
  const Motion guarded = foot_lock(sliding, guarded_options, &guarded_stats);
  const Motion plain = foot_lock(sliding, unguarded, &unguarded_stats);
  const Plausibility in = plausibility(sliding), g = plausibility(guarded), u = plausibility(plain);
  INFO("jerk " << in.jerk << " -> " << u.jerk << " unguarded, " << g.jerk << " guarded; skating "
               << in.foot_skating << " -> " << u.foot_skating << ", " << g.foot_skating);
  CHECK(unguarded_stats.smoothed_legs == 0);
  CHECK(guarded_stats.smoothed_legs == 2);
  CHECK(u.jerk > in.jerk);
  CHECK(g.jerk <= in.jerk);
  CHECK(g.foot_skating < 0.2 * in.foot_skating);
  CHECK(guarded_stats.contacts == unguarded_stats.contacts);

  // Where the lock already lowers the jerk (a jittering walk: the low-passed
  // track takes the feet's jitter out) the guard leaves the correction alone.
  const Motion shaky = jittery(sliding_walk(1.0f, 30.0f, 0), 0.7f);
  FootLockStats shaky_stats;
  const Motion shaky_guarded = foot_lock(shaky, guarded_options, &shaky_stats);
  const Motion shaky_plain = foot_lock(shaky, unguarded);
  INFO("jittering walk: jerk " << plausibility(shaky).jerk << " -> " << plausibility(shaky_plain).jerk);
  CHECK(shaky_stats.smoothed_legs == 0);
  CHECK(shaky_guarded.rotations == shaky_plain.rotations);

  // With the bend's low-pass (the default) the sliding walk's slide comes
  // out and its jerk goes down, the guard untouched: the knee no longer
  // swings to make up what the held ankle does not do.
  FootLockStats default_stats;
  const Plausibility d = plausibility(foot_lock(sliding, {}, &default_stats));
  INFO("default: jerk " << d.jerk << ", skating " << d.foot_skating);
  CHECK(default_stats.smoothed_legs == 0);
  CHECK(d.jerk < 0.9 * in.jerk);
  CHECK(d.foot_skating < 0.1 * in.foot_skating);
}

TEST_CASE("lowest_within is a running minimum cut short at the clip's ends", "[foot_lock]") {
  const std::vector<float> v{5, 3, 4, 9, 8, 7, 1, 6};
  CHECK(lowest_within(v, 0) == v);
  CHECK(lowest_within(v, 1) == std::vector<float>{3, 3, 3, 4, 7, 1, 1, 1});
  CHECK(lowest_within(v, 2) == std::vector<float>{3, 3, 3, 3, 1, 1, 1, 1});
  CHECK(lowest_within({}, 3).empty());
}

TEST_CASE("smooth_values and smooth_track are one Gaussian low-pass that keeps a line straight",
          "[foot_lock]") {
  const float fps = 32, sigma = 2.0f / fps;  // two frames exactly, so the kernel reaches 6
  // A ramp, ends included: past an end the track is its point reflection.
  std::vector<float> ramp(20);
  for (int f = 0; f < 20; ++f) ramp[f] = 3.0f * f - 7.0f;
  const std::vector<float> smoothed_ramp = smooth_values(ramp, fps, sigma);
  for (int f = 0; f < 20; ++f) CHECK(smoothed_ramp[f] == Approx(ramp[f]).margin(1e-4));
  // A spike in the middle spreads evenly to both sides and keeps its sum.
  std::vector<float> spike(41, 0.0f);
  spike[20] = 1.0f;
  const std::vector<float> spread = smooth_values(spike, fps, sigma);
  double total = 0;
  for (float v : spread) total += v;
  CHECK(total == Approx(1.0).margin(1e-6));
  CHECK(spread[20] == Approx(1.0 / (2.0 * std::sqrt(2.0 * M_PI))).epsilon(0.01));
  for (int k = 1; k <= 6; ++k) CHECK(spread[20 - k] == Approx(spread[20 + k]));
  CHECK(spread[20 - 7] == 0.0f);  // the kernel is cut at 3 sigma
  // Under a third of a frame nothing moves.
  CHECK(smooth_values(spike, fps, 0.1f / fps) == spike);
  // Each axis of a track is the same low-pass of its values.
  std::vector<Eigen::Vector3f> track(41);
  for (int f = 0; f < 41; ++f) track[f] = Eigen::Vector3f(spike[f], ramp[f % 20], -2.0f * spike[f]);
  const std::vector<Eigen::Vector3f> smoothed_track = smooth_track(track, fps, sigma);
  std::vector<float> ys(41);
  for (int f = 0; f < 41; ++f) ys[f] = track[f].y();
  const std::vector<float> smoothed_ys = smooth_values(ys, fps, sigma);
  for (int f = 0; f < 41; ++f) {
    CHECK(smoothed_track[f].x() == Approx(spread[f]).margin(1e-7));
    CHECK(smoothed_track[f].y() == Approx(smoothed_ys[f]).margin(1e-5));
    CHECK(smoothed_track[f].z() == Approx(-2.0f * spread[f]));
  }
  // A NaN spoils only the frames within reach of it.
  std::vector<float> spoiled = ramp;
  spoiled[0] = std::nanf("");
  const std::vector<float> after = smooth_values(spoiled, fps, sigma);
  CHECK(std::isnan(after[6]));
  CHECK(after[7] == Approx(ramp[7]).margin(1e-4));
}

namespace {

// The biped standing with straight legs for `seconds`, its hips at 85 plus
// lift(t) (t in seconds) and moving forward at `glide` cm/s: the legs never
// step, whatever the hips do.
template <class Lift>
Motion standing(float seconds, float glide, Lift&& lift) {
  const float fps = 30;
  Motion m = make_rest_motion(biped(), static_cast<int>(seconds * fps), 1.0f / fps);
  for (int f = 0; f < m.frames; ++f)
    m.translation(f, 0) = Eigen::Vector3f(0, 85 + lift(f / fps), glide * f / fps);
  return m;
}

// The lowest toe's height over the clip's lowest toe, per frame.
std::vector<float> toe_heights(const Motion& m) {
  const std::vector<Eigen::Vector3f> p = world_positions(m);
  std::vector<float> h(m.frames, 1e30f);
  float ground = 1e30f;
  for (int f = 0; f < m.frames; ++f)
    for (const Leg& leg : find_legs(m.skeleton)) {
      h[f] = std::min(h[f], p[size_t(f) * m.joint_count() + leg.toe].y());
      ground = std::min(ground, h[f]);
    }
  for (float& v : h) v -= ground;
  return h;
}

float smoothstep(float a, float b, float t) {
  const float u = std::clamp((t - a) / (b - a), 0.0f, 1.0f);
  return u * u * (3 - 2 * u);
}

// How a locked stand's knees bend, over its frames and legs: the most bend
// (the knee's offset across the hip-ankle line over the thigh, a sine), the
// least forward component of that offset's direction where it is over
// `clear` (a knee clearly bent), and the most a thigh turns in a frame.
struct KneeReading {
  float most_bend = 0, least_forward = 1, worst_turn = 0;
};
KneeReading read_knees(const Motion& m, float clear) {
  const std::vector<Leg> legs = find_legs(m.skeleton);
  const std::vector<Eigen::Vector3f> p = world_positions(m);
  std::vector<Eigen::Vector3f> pos;
  std::vector<Eigen::Quaternionf> rot, prev;
  KneeReading r;
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(m, f, pos, &rot);
    for (const Leg& leg : legs) {
      const auto at = [&](int j) { return p[size_t(f) * m.joint_count() + j]; };
      const Eigen::Vector3f ab = at(leg.knee) - at(leg.hip),
                            ac = (at(leg.ankle) - at(leg.hip)).normalized();
      const Eigen::Vector3f across = ab - ab.dot(ac) * ac;
      r.most_bend = std::max(r.most_bend, across.norm() / ab.norm());
      if (across.norm() > clear * ab.norm())
        r.least_forward = std::min(r.least_forward, across.normalized().z());
      if (f > 0) r.worst_turn = std::max(r.worst_turn, rot[leg.hip].angularDistance(prev[leg.hip]));
    }
    prev = rot;
  }
  return r;
}

std::ostream& operator<<(std::ostream& os, const KneeReading& r) {
  return os << "most bend (sine) " << r.most_bend << ", least forward " << r.least_forward
            << ", worst thigh turn in a frame " << r.worst_turn << " rad";
}

// How the knees of `in` bend once locked onto the ground at `ground`.
KneeReading locked_knees(const Motion& in, float ground, float clear) {
  FootLockOptions options;
  options.contacts.ground = ground;
  return read_knees(foot_lock(in, options), clear);
}

}  // namespace

TEST_CASE("foot lock brings a floating body down onto the ground and keeps a jump", "[foot_lock]") {
  // Standing, then floating 20 cm up from 1.7 s to 4.3 s with straight legs
  // (no foot near the ground for 2.6 s), then down, then a jump of 20 cm
  // lasting 0.4 s at 5.4 s.
  const auto lift = [](float t) {
    const float jump = std::abs(t - 5.6f) < 0.2f ? std::pow(std::cos(float(M_PI) * (t - 5.6f) / 0.4f), 2.0f) : 0.0f;
    return 20 * (smoothstep(1.7f, 2.0f, t) - smoothstep(4.0f, 4.3f, t)) + 20 * jump;
  };
  const Motion in = standing(7.0f, 0, lift);
  const Plausibility before = plausibility(in);
  // The float counts where no foot comes near the ground for a whole second
  // around the frame; the jump is shorter and does not.
  INFO("hover " << before.hover_fraction);
  // 2.3 s with both feet off the ground by more than the contact height,
  // less the half second at each end that has a foot down within it.
  CHECK(before.hover_fraction > 1.2 / 7.0);
  CHECK(before.hover_fraction < 1.8 / 7.0);
  FootLockStats stats;
  const Motion out = foot_lock(in, {}, &stats);
  const Plausibility after = plausibility(out);
  CHECK(stats.lowered_frames > 30);
  CHECK(after.hover_fraction == 0);
  const std::vector<float> h_in = toe_heights(in), h_out = toe_heights(out);
  const float contact = 0.04f * leg_length(in.skeleton);
  for (int f = 0; f < in.frames; ++f) {
    INFO("frame " << f);
    // No foot is pushed under the ground, and in the float's middle the
    // feet are near enough the ground for the lock to plant them. (The body
    // comes down over about a second at each end of the float: a frame is
    // known to float only when no foot comes down within half a second of
    // it, and the lowering is smoothed over the same half second.)
    CHECK(h_out[f] >= -1e-3f);
    if (f >= 80 && f <= 100) CHECK(h_out[f] < contact);
    // The standing start and the jump, which touch the ground within every
    // second, are left as they were: the jump keeps its height. (Within
    // 0.01 units: the smoothed lift above the ground raises the feet by up
    // to 0.0065 around the frames whose ankles it must lift.)
    if (f < 40 || f > 150) CHECK(std::abs(h_out[f] - h_in[f]) < 1e-2f);
  }
  CHECK(h_in[168] > 19.0f);  // the jump's top, kept
  // Without the settling (settle_seconds 0) the body stays in the air.
  FootLockOptions off;
  off.settle_seconds = 0;
  FootLockStats off_stats;
  CHECK(plausibility(foot_lock(in, off, &off_stats)).hover_fraction > 1.2 / 7.0);
  CHECK(off_stats.lowered_frames == 0);
}

TEST_CASE("foot lock brings a straight-legged stand that hovers down to the ground", "[foot_lock]") {
  // A body standing on straight legs rises 3 cm, under the contacts'
  // entering height (3.6 cm on this 90 cm leg), for 3 s, and comes back
  // down. The IK cannot stretch a straight leg down to the ground, so only
  // the settling can plant these feet: it leaves a float within a quarter of
  // the entering height (settle_leave), 0.8 cm here, where half of it left
  // them 1.6 cm up (and a demo model's stands, whose feet rise unevenly, 1.5
  // to 4 cm: over the hover metric's contact height).
  const auto lift = [](float t) { return 3 * (smoothstep(1.2f, 1.5f, t) - smoothstep(4.5f, 4.8f, t)); };
  const Motion in = standing(6.0f, 0, lift);
  const float contact = 0.04f * leg_length(in.skeleton);
  const std::vector<float> h_in = toe_heights(in);
  CHECK(h_in[90] > 0.8f * contact);
  CHECK(h_in[90] < contact);
  const std::vector<float> h_out = toe_heights(foot_lock(in));
  FootLockOptions half;
  half.settle_leave = 0.5f;
  const std::vector<float> h_half = toe_heights(foot_lock(in, half));
  INFO("toe height at 3 s: raw " << h_in[90] << ", settled " << h_out[90] << ", leaving half " << h_half[90]);
  for (int f = 75; f <= 105; ++f) {
    CHECK(h_out[f] >= -1e-3f);
    CHECK(h_out[f] < 0.3f * contact);
    CHECK(h_half[f] > 0.4f * contact);
  }
}

TEST_CASE("foot lock steps after a body that glides instead of pulling the legs out", "[foot_lock]") {
  // Both feet stand on the ground while the body glides 1.6 m in 4 s: slow
  // enough to read as contacts all along.
  const Motion in = standing(4.0f, 40, [](float) { return 0.0f; });
  const float leg = leg_length(in.skeleton);
  const Leg left = find_legs(in.skeleton)[0];
  const auto worst_lag = [&](const Motion& out) {
    const std::vector<Eigen::Vector3f> p = world_positions(in), q = world_positions(out);
    float worst = 0;
    for (int f = 0; f < in.frames; ++f) {
      const Eigen::Vector3f d = q[size_t(f) * in.joint_count() + left.toe] - p[size_t(f) * in.joint_count() + left.toe];
      worst = std::max(worst, std::hypot(d.x(), d.z()));
    }
    return worst;
  };
  // Held whole (hold_reach 0), each foot would stay at its first spot until
  // the leg, pulled straight, points far behind the body.
  FootLockOptions whole;
  whole.hold_reach = 0;
  FootLockStats whole_stats;
  const Motion held = foot_lock(in, whole, &whole_stats);
  CHECK(whole_stats.steps == 0);
  CHECK(worst_lag(held) > 0.75f * leg);
  // Let go once it has drifted hold_reach from its spot, it steps after the
  // body: never much more than that from where the raw foot is, and held
  // still between its steps.
  FootLockStats stats;
  const FootLockOptions options;
  const Motion out = foot_lock(in, options, &stats);
  INFO("steps " << stats.steps << ", worst lag " << worst_lag(out) << " of a leg of " << leg);
  CHECK(stats.steps >= 4);
  CHECK(worst_lag(out) < 1.2f * options.hold_reach * leg);
  CHECK(plausibility(out).foot_skating < 0.5 * plausibility(in).foot_skating);
}

TEST_CASE("foot lock's steps after a gliding body take one foot at a time", "[foot_lock]") {
  // Both feet glide alike, so both drift out of reach on the same frame;
  // stepping together, they would hop. The second waits for the first to
  // land: where both toes move at once (one landing as the other lifts), the
  // slower goes under 40% of a step's top speed, where stepping on their own
  // the two feet swing together, as fast as each other.
  const Motion in = standing(4.0f, 40, [](float) { return 0.0f; });
  FootLockStats stats;
  const Motion out = foot_lock(in, {}, &stats);
  const std::vector<Leg> legs = find_legs(in.skeleton);
  REQUIRE(legs.size() == 2);
  const std::vector<Eigen::Vector3f> q = world_positions(out);
  const auto toe_speed = [&](int f, const Leg& leg) {
    const Eigen::Vector3f d =
        q[size_t(f) * out.joint_count() + leg.toe] - q[size_t(f - 1) * out.joint_count() + leg.toe];
    return std::hypot(d.x(), d.z());
  };
  float top = 0, both = 0;  // the fastest toe, and the fastest the slower of the two goes
  for (int f = 1; f < out.frames; ++f) {
    const float l = toe_speed(f, legs[0]), r = toe_speed(f, legs[1]);
    top = std::max({top, l, r});
    both = std::max(both, std::min(l, r));
  }
  INFO("steps " << stats.steps << ", top speed " << top << ", both at once " << both);
  CHECK(stats.steps >= 4);
  CHECK(both < 0.4f * top);
}

TEST_CASE("foot lock bends flickering straight knees forward, without turning the thighs",
          "[foot_lock]") {
  // A stand on straight legs whose knees flicker a degree either side of
  // straight, backward and forward three frames at a time, as a generated
  // stand's do, and whose hips dip 4 cm for a second under a ground held at
  // the toes' rest height: to keep the feet on the ground the lock bends the
  // knees (by up to 35 degrees). The knees must bend forward, where the toes
  // point, on every frame, and the thighs turn smoothly: bent towards each
  // frame's own flicker, knees popped backward, and brought round to a
  // steadier pole by twisting, the thigh turned half a turn in a frame.
  Motion in = standing(3.0f, 0, [](float t) {
    return -4 * (smoothstep(0.8f, 1.2f, t) - smoothstep(1.8f, 2.2f, t));
  });
  const std::vector<Leg> legs = find_legs(in.skeleton);
  for (int f = 0; f < in.frames; ++f)
    for (const Leg& leg : legs) in.rotation(f, leg.knee) = rot_x((f / 3) % 2 ? 0.15f : -0.15f);
  const KneeReading r = locked_knees(in, -7.0f, 0.1f);  // the toes' rest height on `biped`
  INFO(r);
  CHECK(r.most_bend > 0.25f);  // the lock did bend the knees
  CHECK(r.least_forward > 0.9f);
  CHECK(r.worst_turn < 0.1f);
}

TEST_CASE("foot lock bends knees held bent backward forward, without a flip where they come forward",
          "[foot_lock]") {
  // A stand whose knees are bent 7 degrees backward for its first two
  // seconds and come forward to 7 degrees over the next half second, as a
  // generated stand's hyperextended knees do, while the hips dip 4 cm from
  // 1 s to 3.5 s, so that the lock has to bend the knees to keep the feet
  // on the ground. A knee bends the way the toes point on every frame it is
  // clearly bent, and the thighs turn smoothly: taken at its word, the
  // backward stretch bent the held knees backward and, where they came
  // forward, flipped them from one side to the other in a frame.
  Motion in = standing(4.5f, 0, [](float t) {
    return -4 * (smoothstep(0.8f, 1.2f, t) - smoothstep(3.3f, 3.7f, t));
  });
  const std::vector<Leg> legs = find_legs(in.skeleton);
  const auto knee_bend = [](float t) { return 0.12f * (2 * smoothstep(2.0f, 2.5f, t) - 1); };
  for (int f = 0; f < in.frames; ++f)
    for (const Leg& leg : legs) in.rotation(f, leg.knee) = rot_x(knee_bend(f / 30.0f));
  CHECK(read_knees(in, 0.05f).least_forward < -0.9f);  // bent backward at the start
  const KneeReading r = locked_knees(in, -7.0f, 0.05f);  // the toes' rest height on `biped`
  INFO(r);
  CHECK(r.most_bend > 0.2f);  // the lock did bend the knees
  CHECK(r.least_forward > 0.9f);
  CHECK(r.worst_turn < 0.05f);
}

TEST_CASE("foot lock takes forward from the hips, not from a toe under the ankle", "[foot_lock]") {
  // A stand on knees bent 7 degrees forward whose hips dip 4 cm from 1 s to
  // 2.5 s, and whose right foot points down, its toe under the ankle and a
  // little behind it, as a Bandai foot's toe joint lies. Forward, where a
  // knee bent backward is turned to, is where the hips face: taken from
  // that toe, the right knee would count as bent backward and be turned
  // behind the leg.
  Motion in = standing(3.5f, 0, [](float t) {
    return -4 * (smoothstep(0.8f, 1.2f, t) - smoothstep(2.3f, 2.7f, t));
  });
  const std::vector<Leg> legs = find_legs(in.skeleton);
  REQUIRE(legs.size() == 2);
  const int right = in.skeleton.joints[legs[0].hip].name == "UpperLeg_R" ? 0 : 1;
  for (int f = 0; f < in.frames; ++f) {
    for (const Leg& leg : legs) in.rotation(f, leg.knee) = rot_x(0.12f);
    in.rotation(f, legs[right].ankle) =
        rot_x(-0.12f + 1.4f);  // the toe 12.7 under the ankle, 2.8 behind
  }
  // The ground at the pointed toe's rest height, so that the dip pushes it
  // under and the lock bends the right knee.
  const KneeReading r = locked_knees(in, world_positions(in)[legs[right].toe].y(), 0.05f);
  INFO(r);
  CHECK(r.most_bend > 0.2f);
  CHECK(r.least_forward > 0.9f);
}

TEST_CASE("foot lock's bend low-pass keeps a jittering knee from swinging the thigh", "[foot_lock]") {
  // A walk whose knees flicker as a generated clip's do: each knee's bend
  // turned by up to 0.05 radians, a fixed pseudo-random sequence per frame.
  // In the raw clip the flicker moves the ankle and leaves the knee where it
  // is; the lock holds the ankle (and takes the toe's jitter out of its
  // track), so without the bend's low-pass the flicker has to come out at
  // the knee, which the IK swings about the hip to make up each one.
  Motion in = sliding_walk(1.0f, 30.0f, 0);
  const std::vector<Leg> legs = find_legs(in.skeleton);
  Jitter jitter{4242};
  for (int f = 0; f < in.frames; ++f)
    for (const Leg& leg : legs)
      in.rotation(f, leg.knee) = (rot_x(0.05f * jitter()) * in.rotation(f, leg.knee)).normalized();
  const auto knee_jerk = [&](const Motion& m) {
    const std::vector<Eigen::Vector3f> p = world_positions(m);
    const int J = m.joint_count();
    double sum = 0;
    for (const Leg& leg : legs)
      for (int f = 3; f < m.frames; ++f) {
        const auto at = [&](int g) { return p[size_t(g) * J + leg.knee].cast<double>(); };
        sum += (at(f) - 3 * at(f - 1) + 3 * at(f - 2) - at(f - 3)).norm();
      }
    return sum;
  };
  FootLockOptions unsmoothed;
  unsmoothed.bend_smooth_seconds = 0;
  unsmoothed.jerk_guard_steps = 0;
  FootLockOptions smoothed = unsmoothed;
  smoothed.bend_smooth_seconds = FootLockOptions{}.bend_smooth_seconds;
  const double raw = knee_jerk(in), without = knee_jerk(foot_lock(in, unsmoothed)),
               with = knee_jerk(foot_lock(in, smoothed));
  INFO("knee jerk raw " << raw << ", locked without the bend's low-pass " << without << ", with it " << with);
  CHECK(without > 1.5 * raw);
  CHECK(with < 0.6 * without);
  CHECK(with < raw);
}
