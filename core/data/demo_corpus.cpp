// core/data/demo_corpus.cpp: the procedural corpus of core/data/demo_corpus.h.
//
// Sections:
//   1. skeleton and random numbers
//   2. emotion styles and per-take variation
//   3. pose angles -> joint rotations
//   4. one function per activity: time -> pose angles
//   5. placing the root from the feet, assembling a clip
#include "core/data/demo_corpus.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <random>

#include "core/base/atomic_file.h"
#include "core/formats/bvh.h"
#include "core/base/error.h"
#include "core/motion/kinematics.h"

namespace saae {

namespace {

// ---- 1. skeleton and random numbers ---------------------------------------

enum JointId : int {
  kHips, kSpine, kChest, kNeck, kHead,
  kShoulderL, kUpperArmL, kLowerArmL, kHandL,
  kShoulderR, kUpperArmR, kLowerArmR, kHandR,
  kUpperLegL, kLowerLegL, kFootL, kToesL,
  kUpperLegR, kLowerLegR, kFootR, kToesR,
  kJointCount
};

float rad(float degrees) { return degrees * static_cast<float>(M_PI) / 180.0f; }
float pos(float x) { return x > 0.0f ? x : 0.0f; }
float smooth01(float s) {
  s = std::clamp(s, 0.0f, 1.0f);
  return s * s * (3.0f - 2.0f * s);
}
// Sine with sharper turning points for jerky styles: jerk 0 is the plain
// sine, jerk 1 its signed square root (fast through zero, abrupt reversals).
float shaped_sin(float phase, float jerk) {
  const float s = std::sin(phase);
  return std::copysign(std::pow(std::abs(s), 1.0f / (1.0f + jerk)), s);
}
// Ease from 0 to 1 over s in [0, 1]: smoothstep, blended for jerky styles
// towards a snap that covers most of the way in the first third.
float ease(float s, float jerk) {
  s = std::clamp(s, 0.0f, 1.0f);
  const float snap = 1.0f - std::pow(1.0f - s, 4.0f);
  const float w = std::clamp(0.8f * jerk, 0.0f, 1.0f);
  return (1.0f - w) * smooth01(s) + w * snap;
}

// Uniform numbers from the fixed mt19937_64 algorithm (std distributions
// differ between standard libraries; this does not).
struct Rng {
  std::mt19937_64 engine;
  explicit Rng(std::uint64_t seed) : engine(seed) {}
  float uniform(float lo, float hi) {
    const double u = static_cast<double>(engine() >> 11) * 0x1.0p-53;
    return lo + static_cast<float>(u) * (hi - lo);
  }
};

std::uint64_t mix_seed(std::uint64_t seed, int a, int e, int take) {
  // SplitMix64 finaliser over the clip's coordinates: nearby seeds and
  // clips get unrelated streams.
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(a) * 0xBF58476D1CE4E5B9ull +
                    static_cast<std::uint64_t>(e) * 0x94D049BB133111EBull + static_cast<std::uint64_t>(take) + 1;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

Skeleton demo_skeleton(float scale, float leg, float arm) {
  const std::vector<Channel> root_channels{Channel::Xposition, Channel::Yposition, Channel::Zposition,
                                           Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  const std::vector<Channel> rot{Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  const float s = scale, l = scale * leg, a = scale * arm;
  Skeleton sk;
  auto add = [&](const char* name, int parent, Eigen::Vector3f offset) {
    Joint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset;
    j.channels = parent < 0 ? root_channels : rot;
    sk.joints.push_back(j);
  };
  auto end_site = [&](int joint, Eigen::Vector3f offset) {
    sk.joints[joint].has_end_site = true;
    sk.joints[joint].end_site = offset;
  };
  // Rest pose: a T-pose facing +Z, left hand towards +X.
  // The root's OFFSET is its standing height; its channels override it.
  add("Hips", -1, {0, 3 * s + (44 + 43 + 6) * l, 0});
  add("Spine", kHips, Eigen::Vector3f(0, 9, -1) * s);
  add("Chest", kSpine, Eigen::Vector3f(0, 14, 0) * s);
  add("Neck", kChest, Eigen::Vector3f(0, 21, -1) * s);
  add("Head", kNeck, Eigen::Vector3f(0, 9, 1) * s);
  end_site(kHead, Eigen::Vector3f(0, 17, 1) * s);
  for (int side = 0; side < 2; ++side) {
    const float x = side == 0 ? 1.0f : -1.0f;
    const int base = side == 0 ? kShoulderL : kShoulderR;
    add(side == 0 ? "Shoulder_L" : "Shoulder_R", kChest, Eigen::Vector3f(3 * x, 17, 0) * s);
    add(side == 0 ? "UpperArm_L" : "UpperArm_R", base, Eigen::Vector3f(14 * x, 0, 0) * s);
    add(side == 0 ? "LowerArm_L" : "LowerArm_R", base + 1, Eigen::Vector3f(28 * x, 0, 0) * a);
    add(side == 0 ? "Hand_L" : "Hand_R", base + 2, Eigen::Vector3f(25 * x, 0, 0) * a);
    end_site(base + 3, Eigen::Vector3f(17 * x, 0, 0) * a);
  }
  for (int side = 0; side < 2; ++side) {
    const float x = side == 0 ? 1.0f : -1.0f;
    const int base = side == 0 ? kUpperLegL : kUpperLegR;
    add(side == 0 ? "UpperLeg_L" : "UpperLeg_R", kHips, Eigen::Vector3f(9 * x, -3, 0) * s);
    add(side == 0 ? "LowerLeg_L" : "LowerLeg_R", base, Eigen::Vector3f(0, -44, 0) * l);
    add(side == 0 ? "Foot_L" : "Foot_R", base + 1, Eigen::Vector3f(0, -43, 0) * l);
    add(side == 0 ? "Toes_L" : "Toes_R", base + 2, Eigen::Vector3f(0, -6, 13) * l);
    end_site(base + 3, Eigen::Vector3f(0, 0, 6) * l);
  }
  return sk;
}

std::vector<std::string> demo_activities() { return {"walk", "run", "jump", "wave", "bow", "lift"}; }
std::vector<std::string> demo_emotions() { return {"neutral", "happy", "sad", "angry", "proud", "tired"}; }

namespace {

// ---- 2. emotion styles and per-take variation -----------------------------

// How an emotion bends the motion. Angles in degrees; factors are relative
// to neutral (1).
struct Style {
  float tempo;           // speed of every cycle and gesture
  float stride;          // gait amplitude (hip swing, hence stride length)
  float arm_swing;       // arm swing amplitude
  float spine_flex;      // forward flexion of the trunk (+) or extension (-)
  float head_pitch;      // head down (+) or up (-)
  float bounce;          // vertical liveliness: stance knee, push-off, hops
  float jerk;            // 0 smooth .. 1 abrupt, with tremor
  float drag;            // 0 .. 1: low foot clearance, shuffling
  float shoulder_droop;  // clavicles down (+) or raised (-)
  float amplitude;       // size of gestures (jump height, wave, reach)
  float bow_depth;       // degrees
};

Style emotion_style(int emotion) {
  switch (emotion) {
    case 1: return {1.15f, 1.12f, 1.5f, -1.0f, -8.0f, 1.8f, 0.0f, 0.0f, -3.0f, 1.25f, 35.0f};  // happy
    case 2: return {0.8f, 0.8f, 0.45f, 14.0f, 24.0f, 0.5f, 0.0f, 0.3f, 7.0f, 0.6f, 55.0f};    // sad
    case 3: return {1.25f, 1.2f, 1.35f, 6.0f, 5.0f, 1.2f, 1.0f, 0.0f, -1.0f, 1.35f, 22.0f};   // angry
    case 4: return {1.0f, 1.15f, 1.1f, -8.0f, -12.0f, 1.0f, 0.0f, 0.0f, -4.0f, 1.1f, 18.0f};  // proud
    case 5: return {0.74f, 0.8f, 0.35f, 11.0f, 16.0f, 0.45f, 0.15f, 1.0f, 8.0f, 0.55f, 45.0f};  // tired
    default: return {1.0f, 1.0f, 1.0f, 3.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 40.0f};     // neutral
  }
}

// A few slow sinusoids per channel: smooth, deterministic variation.
struct Wobble {
  std::array<float, 3> amp{}, freq{}, phase{};
  float operator()(float t) const {
    float v = 0.0f;
    for (int i = 0; i < 3; ++i) v += amp[i] * std::sin(2.0f * static_cast<float>(M_PI) * freq[i] * t + phase[i]);
    return v;
  }
};

enum WobbleId : int { wPelvis, wSpine, wChest, wNeck, wHead, wArmL, wArmR, wElbowL, wElbowR, wSway, wCount };

struct Take {
  float scale, leg, arm;  // body proportions
  float speed;            // tempo factor on top of the style's
  float phase;            // radians into the cycle / fraction of a gesture timeline
  float heading;          // facing at frame 0, radians
  float x0, z0;           // ground position at frame 0, cm
  float turn;             // heading change, radians per second (walk and run)
  float seconds;
  std::array<Wobble, wCount> wobble;   // slow variation (degrees)
  std::array<Wobble, wCount> tremor;   // fast variation, scaled by the style's jerk
};

Take draw_take(Rng& rng, float seconds) {
  Take t;
  t.scale = rng.uniform(0.92f, 1.08f);
  t.leg = rng.uniform(0.96f, 1.04f);
  t.arm = rng.uniform(0.96f, 1.04f);
  t.speed = rng.uniform(0.93f, 1.07f);
  t.phase = rng.uniform(0.0f, 2.0f * static_cast<float>(M_PI));
  t.heading = rng.uniform(-static_cast<float>(M_PI), static_cast<float>(M_PI));
  t.x0 = rng.uniform(-100.0f, 100.0f);
  t.z0 = rng.uniform(-100.0f, 100.0f);
  t.turn = rng.uniform(-0.15f, 0.15f);
  t.seconds = seconds + rng.uniform(-0.5f, 0.5f);
  for (Wobble& w : t.wobble)
    for (int i = 0; i < 3; ++i) {
      w.amp[i] = rng.uniform(0.3f, 1.0f);
      w.freq[i] = rng.uniform(0.15f, 0.7f);
      w.phase[i] = rng.uniform(0.0f, 6.2832f);
    }
  for (Wobble& w : t.tremor)
    for (int i = 0; i < 3; ++i) {
      w.amp[i] = rng.uniform(0.5f, 1.2f);
      w.freq[i] = rng.uniform(4.0f, 8.0f);
      w.phase[i] = rng.uniform(0.0f, 6.2832f);
    }
  return t;
}

// ---- 3. pose angles -> joint rotations ------------------------------------

// Anatomical angles in degrees. Leg hip_flex is the thigh's forward pitch
// from vertical in the pelvis's yaw frame (the pelvis tilt is compensated),
// so that a bow tilts the pelvis without kicking the legs forward.
struct Leg {
  float hip_flex = 0, hip_abd = 0, knee = 0, ankle = 0 /* dorsiflexion + */, toes = 0 /* extension + */;
};
struct Arm {
  float clavicle = 0;   // elevation +
  float flex = 0;       // shoulder flexion (forward) +
  float abd = 0;        // abduction from hanging (80 = horizontal)
  float elbow = 0;      // flexion +
  float forearm = 0;    // bend of the forearm in the upper arm's frontal plane (waving)
  float wrist = 0;
};
struct PoseAngles {
  float pelvis_tilt = 0, pelvis_yaw = 0, pelvis_roll = 0;
  float spine_flex = 0, spine_yaw = 0, chest_flex = 0, chest_yaw = 0;
  float neck_flex = 0, head_flex = 0, head_yaw = 0, head_roll = 0;
  std::array<Leg, 2> leg;  // left, right
  std::array<Arm, 2> arm;
  float lift = 0;          // cm of the body above the feet's ground contact (flight, hops)
};

Eigen::Quaternionf rx(float d) { return Eigen::Quaternionf(Eigen::AngleAxisf(rad(d), Eigen::Vector3f::UnitX())); }
Eigen::Quaternionf ry(float d) { return Eigen::Quaternionf(Eigen::AngleAxisf(rad(d), Eigen::Vector3f::UnitY())); }
Eigen::Quaternionf rz(float d) { return Eigen::Quaternionf(Eigen::AngleAxisf(rad(d), Eigen::Vector3f::UnitZ())); }

// Local rotations of every joint; the root's without heading.
void pose_rotations(const PoseAngles& p, Eigen::Quaternionf* q) {
  q[kHips] = ry(p.pelvis_yaw) * rx(p.pelvis_tilt) * rz(p.pelvis_roll);
  q[kSpine] = ry(p.spine_yaw) * rx(p.spine_flex);
  q[kChest] = ry(p.chest_yaw) * rx(p.chest_flex);
  q[kNeck] = rx(p.neck_flex);
  q[kHead] = ry(p.head_yaw) * rx(p.head_flex) * rz(p.head_roll);
  for (int side = 0; side < 2; ++side) {
    const float m = side == 0 ? 1.0f : -1.0f;  // mirror: left arm along +X, right along -X
    const Arm& a = p.arm[side];
    const int b = side == 0 ? kShoulderL : kShoulderR;
    q[b] = rz(m * a.clavicle);
    q[b + 1] = rx(-a.flex) * rz(-m * (80.0f - a.abd));
    q[b + 2] = ry(-m * a.elbow) * rz(m * a.forearm);
    q[b + 3] = rx(a.wrist);
    const Leg& l = p.leg[side];
    const int h = side == 0 ? kUpperLegL : kUpperLegR;
    q[h] = rx(-(l.hip_flex + p.pelvis_tilt)) * rz(m * l.hip_abd);
    q[h + 1] = rx(l.knee);
    q[h + 2] = rx(-l.ankle);
    q[h + 3] = rx(-l.toes);
  }
}

// The emotion's posture, added to every activity.
void apply_posture(PoseAngles& p, const Style& st, const Take& take, float t) {
  p.pelvis_tilt += 0.3f * st.spine_flex;
  p.spine_flex += 0.35f * st.spine_flex;
  p.chest_flex += 0.35f * st.spine_flex;
  p.neck_flex += 0.45f * st.head_pitch - 0.15f * st.spine_flex;
  p.head_flex += 0.55f * st.head_pitch;
  for (Arm& a : p.arm) {
    a.clavicle -= st.shoulder_droop;
    // Drooping shoulders hang the arms closer and straighter.
    a.abd += 4.0f - 0.3f * st.shoulder_droop;
  }
  // Slow variation on every take, fast tremor on jerky styles.
  auto var = [&](int id) { return take.wobble[id](t) + 1.5f * st.jerk * take.tremor[id](t); };
  p.pelvis_tilt += 0.5f * var(wPelvis);
  p.spine_flex += var(wSpine);
  p.chest_flex += var(wChest);
  p.neck_flex += var(wNeck);
  p.head_flex += var(wHead);
  p.head_yaw += 2.0f * take.wobble[wHead](0.7f * t + 3.0f);
  p.arm[0].flex += 1.5f * var(wArmL);
  p.arm[1].flex += 1.5f * var(wArmR);
  p.arm[0].elbow += var(wElbowL);
  p.arm[1].elbow += var(wElbowR);
}

// Standing: breathing and a slow weight shift.
PoseAngles standing(const Take& take, float t) {
  PoseAngles p;
  const float breath = std::sin(2.0f * static_cast<float>(M_PI) * 0.25f * t);
  p.chest_flex = -1.0f * breath;
  p.pelvis_roll = 1.5f * take.wobble[wSway](t);
  p.leg[0].hip_abd = 3.0f - 0.5f * p.pelvis_roll;
  p.leg[1].hip_abd = 3.0f + 0.5f * p.pelvis_roll;
  for (Leg& l : p.leg) {
    l.knee = 3.0f;
    l.hip_flex = 1.5f;
    l.ankle = l.knee - l.hip_flex;
  }
  for (Arm& a : p.arm) {
    a.elbow = 12.0f;
    a.flex = 3.0f;
  }
  return p;
}

// ---- 4. activities: time -> pose angles -----------------------------------

// A closed curve through (cycle fraction, value) keys, ascending in [0, 1):
// Catmull-Rom between keys, wrapping from the last key to the first.
struct Key {
  float at, value;
};
template <size_t N>
float periodic_curve(const Key (&keys)[N], float c) {
  c -= std::floor(c);
  const int n = static_cast<int>(N);
  int i = n - 1;
  for (int k = 0; k < n; ++k)
    if (keys[k].at <= c) i = k;
  auto key = [&](int k, float& at) {
    const int w = ((k % n) + n) % n;
    at = keys[w].at + static_cast<float>((k - w) / n);
    return keys[w].value;
  };
  float t0, t1, t2, t3;
  const float p0 = key(i - 1, t0), p1 = key(i, t1), p2 = key(i + 1, t2), p3 = key(i + 2, t3);
  if (c < t1) c += 1.0f;  // c lies after the last key: measured from it
  const float u = (c - t1) / (t2 - t1);
  // Tangents from the neighbours, scaled to the segment's length (uneven keys).
  const float m1 = (p2 - p0) / (t2 - t0) * (t2 - t1);
  const float m2 = (p3 - p1) / (t3 - t1) * (t2 - t1);
  const float u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p1 + (u3 - 2 * u2 + u) * m1 + (-2 * u3 + 3 * u2) * p2 + (u3 - u2) * m2;
}

// Pitch of the foot (toes up +, degrees) over a leg's gait cycle c in
// [0, 1) from heel strike; `push` scales push-off, `drag` lowers the toes.
float foot_pitch(float c, bool run, float push, float drag) {
  const float strike = run ? 5.0f : 15.0f * (1.0f - 0.6f * drag);
  const float swing = 10.0f * (1.0f - drag);
  const float off = -35.0f * push;
  const float t_flat = run ? 0.06f : 0.12f;    // foot flat
  const float t_heel = run ? 0.2f : 0.45f;     // heel starts to rise
  const float t_off = run ? 0.38f : 0.62f;     // toe-off
  const float t_swing = run ? 0.6f : 0.85f;    // toes up again
  if (c < t_flat) return strike * (1.0f - smooth01(c / t_flat));
  if (c < t_heel) return 0.0f;
  if (c < t_off) return off * smooth01((c - t_heel) / (t_off - t_heel));
  if (c < t_swing) return off + (swing - off) * smooth01((c - t_off) / (t_swing - t_off));
  return swing + (strike - swing) * smooth01((c - t_swing) / (1.0f - t_swing));
}

// Gait for walking (run = false) and running. The phase psi of a leg is 0
// at heel strike minus a quarter cycle: hip flexion peaks (heel strike) at
// psi = pi/2; knee and ankle peaks sit where clinical gait curves put them
// (Winter 2009): loading-response knee flexion at 15% of the cycle, push-off
// plantarflexion at 60%, swing knee flexion at 73%.
PoseAngles gait(const Style& st, const Take& take, float t, bool run) {
  const float two_pi = 2.0f * static_cast<float>(M_PI);
  const float freq = (run ? 1.45f : 0.95f) * st.tempo * take.speed;
  const float psi = two_pi * freq * t + take.phase;
  const float A = st.stride;
  const float Ak = A * (1.0f - 0.4f * st.drag);
  PoseAngles p = standing(take, t);
  p.chest_flex = 0.0f;
  for (int side = 0; side < 2; ++side) {
    const float ph = psi + (side == 0 ? 0.0f : static_cast<float>(M_PI));
    Leg& l = p.leg[side];
    l.hip_abd = 2.0f;
    // Fraction of this leg's gait cycle since heel strike, in [0, 1).
    const float c = std::fmod(std::fmod((ph - 0.5f * static_cast<float>(M_PI)) / two_pi, 1.0f) + 1.0f, 1.0f);
    // Angry gaits hurry through parts of the cycle: an uneven time warp.
    const float cw = c + 0.035f * st.jerk * std::sin(4.0f * static_cast<float>(M_PI) * c);
    if (!run) {
      // Thigh pitch from vertical (clinical hip flexion minus the pelvis's
      // usual forward tilt) and knee flexion, keyed at % of the cycle.
      const Key hip[] = {{0.0f, 20}, {0.15f, 15}, {0.3f, 3}, {0.5f, -13}, {0.6f, -8}, {0.75f, 10}, {0.88f, 22}};
      const float lr = 12.0f * st.bounce;  // loading-response flexion
      const Key knee[] = {{0.0f, 4},       {0.15f, 4 + lr},      {0.4f, 5},           {0.52f, 18 * Ak},
                          {0.62f, 38 * Ak}, {0.72f, 4 + 54 * Ak}, {0.87f, 4 + 24 * Ak}};
      l.hip_flex = A * periodic_curve(hip, cw);
      l.knee = periodic_curve(knee, cw);
    } else {
      const Key hip[] = {{0.0f, 28}, {0.2f, 8}, {0.38f, -14}, {0.5f, -8}, {0.7f, 18}, {0.85f, 34}};
      const Key knee[] = {{0.0f, 20},        {0.15f, 20 + 20 * st.bounce}, {0.38f, 15},
                          {0.55f, 70 * Ak}, {0.7f, 15 + 95 * Ak},         {0.88f, 20 + 30 * Ak}};
      l.hip_flex = A * periodic_curve(hip, cw);
      l.knee = periodic_curve(knee, cw);
    }
    // The ankle holds the foot at a pitch that follows the stance: toes up
    // at heel strike, flat while the body passes over it, heel rising to
    // push off, toes back up through swing (less so when shuffling).
    const float pitch = foot_pitch(cw, run, A * std::sqrt(st.bounce), st.drag);
    l.ankle = l.knee - l.hip_flex + pitch;
    l.toes = 0.8f * pos(-pitch);
    // The arm of this side swings with the opposite leg.
    Arm& a = p.arm[side];
    const float swing = -shaped_sin(ph, st.jerk);
    if (!run) {
      a.flex = 4.0f + 18.0f * st.arm_swing * swing;
      a.elbow = 14.0f + 12.0f * st.arm_swing * pos(swing) - 6.0f * st.drag;
    } else {
      a.flex = 10.0f + 32.0f * st.arm_swing * swing;
      a.elbow = 80.0f + 15.0f * st.arm_swing * swing;
      a.abd = 6.0f;
    }
  }
  const float s = std::sin(psi);
  p.pelvis_yaw = -(run ? 7.0f : 5.0f) * A * s;
  p.pelvis_roll = 2.5f * A * std::sin(2.0f * psi + 0.8f);
  p.spine_yaw = 3.0f * A * s;
  p.chest_yaw = 4.0f * A * s * st.arm_swing;
  p.head_yaw = -2.0f * A * s;
  if (run) {
    p.pelvis_tilt += 6.0f;
    p.spine_flex += 4.0f;
    p.lift = (3.0f + 3.0f * st.bounce) * std::pow(pos(-std::cos(2.0f * psi + 0.62f)), 1.5f);
  } else {
    // Happy walking skips a little: the body springs off the ground at
    // each push-off.
    p.lift = 2.5f * pos(st.bounce - 1.0f) * std::pow(pos(std::sin(2.0f * psi - 1.2f)), 2.0f);
  }
  return p;
}

// Leg angles of a squat of depth q in [0, 1] with the feet flat.
void squat(PoseAngles& p, float thigh, float knee) {
  for (Leg& l : p.leg) {
    l.hip_flex = thigh;
    l.knee = knee;
    l.ankle = knee - thigh;
  }
}

// Repeated jumps: stand, crouch, push off, fly, land, recover.
PoseAngles jump(const Style& st, const Take& take, float t, float& forward) {
  const float k = 1.0f / (st.tempo * take.speed);
  const float height = 24.0f * st.amplitude * st.amplitude;                 // cm
  const float flight = 2.0f * std::sqrt(2.0f * height / 981.0f);             // s
  const std::array<float, 6> dur{0.35f * k, 0.5f * k, 0.16f * k, flight, 0.22f * k, 0.5f * k};
  float cycle = 0.0f;
  for (float d : dur) cycle += d;
  const float depth = 0.5f * std::sqrt(st.amplitude);
  const float distance = 12.0f * st.amplitude;  // cm forward per jump
  const float tc = t + take.phase / (2.0f * static_cast<float>(M_PI)) * cycle;
  const int n = static_cast<int>(std::floor(tc / cycle));
  float u = tc - n * cycle;
  forward = distance * static_cast<float>(n);
  PoseAngles p = standing(take, t);
  float c = 0.0f, push = 0.0f, arms = 0.0f, tuck = 0.0f;
  int stage = 0;
  while (stage < 5 && u > dur[stage]) u -= dur[stage++];
  const float s = std::clamp(u / dur[stage], 0.0f, 1.0f);
  switch (stage) {
    case 0: break;                                                            // stand
    case 1: c = depth * ease(s, st.jerk); arms = -ease(s, st.jerk); break;    // crouch, arms back
    case 2: c = depth * (1.0f - ease(s, st.jerk)); push = s; arms = -1.0f + 2.5f * ease(s, st.jerk); break;
    case 3:                                                                   // flight
      push = 1.0f - s;
      tuck = std::sin(static_cast<float>(M_PI) * s);
      arms = 1.5f - 1.2f * s;
      p.lift = height * 4.0f * s * (1.0f - s);
      forward += distance * s;
      break;
    case 4: c = 0.6f * depth * ease(s, st.jerk); arms = 0.3f * (1.0f - s); forward += distance; break;
    default: c = 0.6f * depth * (1.0f - smooth01(s)); forward += distance; break;
  }
  squat(p, 70.0f * c + 25.0f * tuck * st.amplitude, 115.0f * c + 40.0f * tuck * st.amplitude);
  for (Leg& l : p.leg) {
    l.ankle -= 35.0f * push;  // plantarflexion: up on the toes
    l.toes = 25.0f * push * (1.0f - tuck);
  }
  p.pelvis_tilt += 30.0f * c;
  p.spine_flex += 12.0f * c;
  p.neck_flex -= 15.0f * c;
  for (Arm& a : p.arm) {
    a.flex = 50.0f * st.amplitude * arms;
    a.elbow = 20.0f + 10.0f * c;
  }
  return p;
}

// One arm raised and waving.
PoseAngles wave(const Style& st, const Take& take, float t) {
  const float k = 1.0f / (st.tempo * take.speed);
  const float start = 0.25f + 0.15f * take.phase / 6.2832f;
  const float up = ease((t - start) / (0.6f * k), st.jerk);
  const float down = ease((t - (take.seconds - 0.2f - 0.7f * k)) / (0.7f * k), st.jerk);
  const float r = up * (1.0f - down);
  PoseAngles p = standing(take, t);
  Arm& a = p.arm[1];  // right hand
  const float raise = 95.0f + 45.0f * st.amplitude;
  a.abd = raise * r;
  a.flex = 15.0f * r;
  const float wave_phase = 2.0f * static_cast<float>(M_PI) * 2.2f * st.tempo * take.speed * t + take.phase;
  a.forearm = r * (170.0f - raise + 22.0f * st.amplitude * shaped_sin(wave_phase, st.jerk));
  a.elbow = 12.0f * (1.0f - r) + 8.0f * r;
  a.wrist = -10.0f * r;
  // A lively waver bounces on the knees; everyone leans a little away.
  const float hop = pos(st.bounce - 1.0f) * pos(std::sin(wave_phase));
  for (Leg& l : p.leg) {
    l.knee += 10.0f * hop;
    l.hip_flex += 5.0f * hop;
    l.ankle = l.knee - l.hip_flex;
  }
  p.chest_yaw += 5.0f * r;
  p.head_yaw += 6.0f * r;
  p.head_roll += -4.0f * r * st.amplitude;
  return p;
}

// A bow from the hips and spine, held, and back.
PoseAngles bow(const Style& st, const Take& take, float t) {
  const float k = 1.0f / (st.tempo * take.speed);
  const float start = 0.3f + 0.5f * take.phase / 6.2832f;
  const float d_down = 0.9f * k, d_hold = 0.5f * k, d_up = 0.9f * k;
  const float u = t - start;
  float b = 0.0f;
  if (u > 0 && u < d_down) b = ease(u / d_down, st.jerk);
  else if (u >= d_down && u < d_down + d_hold) b = 1.0f;
  else if (u >= d_down + d_hold) b = 1.0f - ease((u - d_down - d_hold) / d_up, 0.5f * st.jerk);
  const float d = st.bow_depth * b;
  PoseAngles p = standing(take, t);
  p.pelvis_tilt += 0.55f * d;
  p.spine_flex += 0.25f * d;
  p.chest_flex += 0.12f * d;
  p.neck_flex += 0.05f * d;
  p.head_flex += 0.1f * d;
  for (Leg& l : p.leg) {
    l.knee += 4.0f * b;
    l.ankle = l.knee - l.hip_flex;
  }
  // The arms stay along the thighs as the trunk tips.
  for (Arm& a : p.arm) {
    a.flex -= 0.6f * d;
    a.abd -= 4.0f * b;
  }
  return p;
}

// Squat, grasp, stand up holding the load at the waist, put it down.
PoseAngles lift(const Style& st, const Take& take, float t) {
  const float k = 1.0f / (st.tempo * take.speed);
  const float start = 0.2f + 0.3f * take.phase / 6.2832f;
  const std::array<float, 5> dur{0.9f * k, 0.3f * k, 0.9f * k, 0.6f * k, 0.9f * k};
  float u = t - start;
  float q = 0.0f;   // squat depth
  float hold = 0.0f;  // 1 while carrying
  if (u > 0) {
    int stage = 0;
    while (stage < 4 && u > dur[stage]) u -= dur[stage++];
    const float s = std::clamp(u / dur[stage], 0.0f, 1.0f);
    switch (stage) {
      case 0: q = ease(s, st.jerk); break;
      case 1: q = 1.0f; hold = s; break;
      case 2: q = 1.0f - ease(s, st.jerk); hold = 1.0f; break;
      case 3: hold = 1.0f; break;
      default: q = std::sin(static_cast<float>(M_PI) * std::min(s, 1.0f)) * 0.7f; hold = 1.0f - s; break;
    }
  }
  PoseAngles p = standing(take, t);
  // Low-energy styles stoop instead of squatting: less knee, more back.
  const float stoop = std::clamp(0.5f * st.drag + (st.spine_flex > 8.0f ? 0.3f : 0.0f), 0.0f, 1.0f);
  const float depth = 0.75f + 0.25f * st.amplitude;
  squat(p, q * depth * (85.0f - 30.0f * stoop), q * depth * (120.0f - 50.0f * stoop));
  p.pelvis_tilt += q * (35.0f + 20.0f * stoop);
  p.spine_flex += q * (12.0f + 15.0f * stoop);
  p.neck_flex -= q * 20.0f;
  for (Arm& a : p.arm) {
    a.flex = q * (45.0f - 10.0f * hold) + hold * 35.0f + 3.0f;
    a.elbow = 10.0f + hold * 65.0f * (1.0f - 0.5f * q);
    a.abd = 4.0f - 4.0f * hold;
  }
  return p;
}

PoseAngles activity_pose(int activity, const Style& st, const Take& take, float t, float& forward) {
  forward = 0.0f;
  switch (activity) {
    case 0: return gait(st, take, t, false);
    case 1: return gait(st, take, t, true);
    case 2: return jump(st, take, t, forward);
    case 3: return wave(st, take, t);
    case 4: return bow(st, take, t);
    default: return lift(st, take, t);
  }
}

// ---- 5. placing the root from the feet, assembling a clip -----------------

struct FootPoints {
  // Per foot: heel, ball (the Toes joint) and toe tip.
  std::array<std::array<Eigen::Vector3f, 3>, 2> point;
  std::array<float, 2> low;  // lowest height of each foot
  std::array<int, 2> lowest; // which of its points is lowest
};

FootPoints foot_points(const Motion& m, int f, const Skeleton& sk) {
  std::vector<Eigen::Vector3f> wp;
  std::vector<Eigen::Quaternionf> wr;
  forward_kinematics(m, f, wp, &wr);
  FootPoints out;
  for (int side = 0; side < 2; ++side) {
    const int foot = side == 0 ? kFootL : kFootR;
    const int toes = foot + 1;
    const float ankle_height = -sk.joints[toes].offset.y();
    auto& p = out.point[side];
    p[0] = wp[foot] + wr[foot] * Eigen::Vector3f(0, -ankle_height, -0.35f * ankle_height);
    p[1] = wp[toes];
    p[2] = wp[toes] + wr[toes] * sk.joints[toes].end_site;
    out.lowest[side] = 0;
    for (int k = 1; k < 3; ++k)
      if (p[k].y() < p[out.lowest[side]].y()) out.lowest[side] = k;
    out.low[side] = p[out.lowest[side]].y();
  }
  return out;
}

Motion make_clip(int activity, int emotion, const Take& take, float fps) {
  const Style st = emotion_style(emotion);
  const Skeleton sk = demo_skeleton(take.scale, take.leg, take.arm);
  const int frames = std::max(2, static_cast<int>(std::lround(take.seconds * fps)));
  Motion m = make_rest_motion(sk, frames, 1.0f / fps);
  std::vector<FootPoints> feet(frames);
  std::vector<float> lift(frames), forward(frames);
  // Pass 1: the body's pose with the root at the origin facing +Z.
  for (int f = 0; f < frames; ++f) {
    const float t = static_cast<float>(f) / fps;
    PoseAngles p = activity_pose(activity, st, take, t, forward[f]);
    apply_posture(p, st, take, t);
    pose_rotations(p, &m.rotation(f, 0));
    m.translation(f, kHips) = Eigen::Vector3f::Zero();
    lift[f] = p.lift;
    feet[f] = foot_points(m, f, sk);
  }
  // Pass 2: the ground path. Walking advances by the backward travel of
  // the stance foot's pivot (its lowest point: the heel after heel strike,
  // the ball after heel-off), so that point stays put; running, whose stance
  // foot changes during flight, moves at that travel's mean speed;
  // on-the-spot activities keep the midpoint of the feet fixed (plus a
  // jump's forward hop).
  const bool locomotion = activity <= 1;
  std::vector<Eigen::Vector2f> step(frames, Eigen::Vector2f::Zero());  // body-frame (x, z) per frame
  for (int f = 1; f < frames && locomotion; ++f) {
    // The stance foot is the lower of the feet that travel backwards: a
    // swing foot moves forwards, even when a shuffling gait keeps it low.
    int stance = -1;
    Eigen::Vector3f d = Eigen::Vector3f::Zero();
    for (int side = 0; side < 2; ++side) {
      const int k = feet[f].lowest[side];
      const Eigen::Vector3f back = feet[f - 1].point[side][k] - feet[f].point[side][k];
      if (back.z() > 0.0f && (stance < 0 || feet[f].low[side] < feet[f].low[stance])) {
        stance = side;
        d = back;
      }
    }
    step[f] = Eigen::Vector2f(d.x(), d.z());
  }
  if (activity == 1) {
    Eigen::Vector2f mean = Eigen::Vector2f::Zero();
    for (int f = 1; f < frames; ++f) mean += step[f];
    mean /= static_cast<float>(frames - 1);
    for (int f = 1; f < frames; ++f) step[f] = Eigen::Vector2f(0.0f, mean.y());
  }
  float heading = take.heading;
  Eigen::Vector2f ground(take.x0, take.z0);  // locomotion: root; otherwise: anchor of the feet
  const float turn = locomotion ? take.turn / fps : 0.0f;
  for (int f = 0; f < frames; ++f) {
    if (f > 0) heading += turn;
    const Eigen::Quaternionf yaw(Eigen::AngleAxisf(heading, Eigen::Vector3f::UnitY()));
    if (f > 0 && locomotion) {
      const Eigen::Vector3f d = yaw * Eigen::Vector3f(step[f].x(), 0.0f, step[f].y());
      ground += Eigen::Vector2f(d.x(), d.z());
    }
    Eigen::Vector3f root(ground.x(), 0.0f, ground.y());
    if (!locomotion) {
      // Midway between the two feet's heel-ball midpoints.
      const Eigen::Vector3f mid = 0.25f * (feet[f].point[0][0] + feet[f].point[0][1] + feet[f].point[1][0] +
                                           feet[f].point[1][1]) -
                                  Eigen::Vector3f(0, 0, forward[f]);
      const Eigen::Vector3f w = yaw * mid;
      root.x() -= w.x();
      root.z() -= w.z();
    }
    root.y() = -std::min(feet[f].low[0], feet[f].low[1]) + lift[f];
    m.translation(f, kHips) = root;
    m.rotation(f, kHips) = (yaw * m.rotation(f, kHips)).normalized();
  }
  return m;
}

}  // namespace

std::vector<LabelledMotion> demo_motions(const DemoCorpusOptions& options) {
  if (options.takes < 1 || !(options.seconds > 0.0f) || !(options.fps > 0.0f))
    throw Error("demo corpus: takes, seconds and fps must be positive");
  const std::vector<std::string> acts = demo_activities();
  const std::vector<std::string> emos = demo_emotions();
  std::vector<LabelledMotion> out;
  out.reserve(acts.size() * emos.size() * options.takes);
  for (int a = 0; a < static_cast<int>(acts.size()); ++a)
    for (int e = 0; e < static_cast<int>(emos.size()); ++e)
      for (int k = 0; k < options.takes; ++k) {
        Rng rng(mix_seed(options.seed, a, e, k));
        const Take take = draw_take(rng, options.seconds);
        LabelledMotion lm;
        lm.name = acts[a] + "_" + emos[e] + "_" + std::to_string(k + 1);
        lm.activity = a;
        lm.emotion = e;
        lm.motion = make_clip(a, e, take, options.fps);
        out.push_back(std::move(lm));
      }
  return out;
}

Dataset make_demo_corpus(const DemoCorpusOptions& options, const DatasetOptions& dataset_options) {
  Dataset d = make_dataset(demo_motions(options), demo_activities(), demo_emotions(), dataset_options);
  d.source = "demo";
  d.layout = "demo";
  return d;
}

int save_demo_corpus(const std::string& dir, const DemoCorpusOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create " + dir + ": " + ec.message());
  const std::vector<LabelledMotion> motions = demo_motions(options);
  const std::vector<std::string> acts = demo_activities();
  const std::vector<std::string> emos = demo_emotions();
  std::string csv = "file,activity,emotion\n";
  for (const LabelledMotion& m : motions) {
    const std::string file = m.name + ".bvh";
    save_bvh((std::filesystem::path(dir) / file).string(), m.motion);
    csv += file + "," + acts[m.activity] + "," + emos[m.emotion] + "\n";
  }
  write_file_atomic((std::filesystem::path(dir) / "labels.csv").string(), csv);
  return static_cast<int>(motions.size());
}

}  // namespace saae
