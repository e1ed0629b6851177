// core/motion/foot_lock.cpp
//
//   1. two_bone_ik: the solve in double: unbend, bend towards the pole, swing, twist.
//   2. foot_lock: the body settled onto the ground where it floats, the held
//      targets of each contact, their blends, the solve.
#include "core/motion/foot_lock.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/motion/kinematics.h"

namespace saae {

namespace {

using Vec = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

Vec unit_or(const Vec& v, const Vec& fallback) {
  const double n = v.norm();
  return n > 1e-12 ? Vec(v / n) : fallback;
}

Vec any_perpendicular(const Vec& u) {
  const Vec other = std::abs(u.x()) < 0.9 ? Vec::UnitX() : Vec::UnitY();
  return u.cross(other).normalized();
}

// The rotation taking direction a to direction b; identity when either is zero.
Quat from_to(const Vec& a, const Vec& b) {
  if (a.norm() < 1e-12 || b.norm() < 1e-12) return Quat::Identity();
  return Quat::FromTwoVectors(a, b);
}

double safe_acos(double c) {
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace

// 1. Two-bone IK -----------------------------------------------------------------

TwoBoneIk two_bone_ik(const Eigen::Vector3f& hip, const Eigen::Vector3f& knee,
                      const Eigen::Vector3f& ankle, const Eigen::Vector3f& target,
                      const Eigen::Vector3f& pole) {
  const Vec a = hip.cast<double>(), b = knee.cast<double>(), c = ankle.cast<double>();
  const Vec t = target.cast<double>(), p = pole.cast<double>();
  const double l1 = (b - a).norm(), l2 = (c - b).norm();
  const double eps = 1e-9 * std::max(1.0, l1 + l2);
  Quat h = Quat::Identity(), k = Quat::Identity();

  if (l1 <= eps || l2 <= eps) {
    // One bone (or none): point the one there is at the target.
    if (l2 > eps)
      k = from_to(c - b, t - b);
    else if (l1 > eps)
      h = k = from_to(b - a, t - a);
  } else {
    // Holden's "Simple Two Joint IK", bent in the pole's plane. u unbends the
    // knee about its own hinge, turning the shin onto the thigh's line; h0 and
    // k0 bend that straight leg towards the pole until the hip-ankle distance
    // is right (the ankle stays on the thigh's old line); r2 swings the leg
    // onto the target, and r3 twists it about the hip-target line so the knee
    // points at the pole. Where the pole lies on the bent side of the leg's
    // own plane this is the answer of bending in that plane: the knee's
    // rotation changes about its hinge only. Where it does not, as on a
    // generated leg a degree from straight whose knee flickers backward for a
    // frame, the knee still bends towards the pole, and the thigh is not
    // turned half a turn about its own axis to bring a backward bend round
    // (measured, that flip was the foot lock's largest acceleration spike on
    // standing clips).
    const Vec ab = b - a;
    const Vec line = ab / l1;
    const Vec at_dir = unit_or(t - a, unit_or(c - a, line));
    const double d = std::clamp((t - a).norm(), std::abs(l1 - l2), l1 + l2);
    const double hip_angle = safe_acos((l1 * l1 + d * d - l2 * l2) / (2 * l1 * std::max(d, eps)));
    const double knee_angle = safe_acos((l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2));

    // The side the knee goes to, across the thigh's line: the pole's; for a
    // pole along the line, the side the knee bends to now, else any.
    Vec side = p - p.dot(line) * line;
    if (side.norm() <= 1e-9 * std::max(1.0, p.norm())) side = -((c - a) - (c - a).dot(line) * line);
    const Vec axis = unit_or(line.cross(side), any_perpendicular(line));

    const Quat u = from_to(c - b, ab);
    const Quat h0(Eigen::AngleAxisd(hip_angle, axis));
    const Quat k0 = Quat(Eigen::AngleAxisd(hip_angle + knee_angle - EIGEN_PI, axis)) * u;
    const Quat r2 = from_to(line, at_dir);
    // The bend direction after r2 * h0, and the pole's, both across the hip-target line.
    const Vec bent = r2 * (h0 * ab);
    const Vec cur = bent - bent.dot(at_dir) * at_dir;
    const Vec want = p - p.dot(at_dir) * at_dir;
    Quat r3 = Quat::Identity();
    if (cur.norm() > 1e-6 * l1 && want.norm() > 1e-9 * std::max(1.0, p.norm())) {
      const double angle = std::atan2(at_dir.dot(cur.cross(want)), cur.dot(want));
      r3 = Quat(Eigen::AngleAxisd(angle, at_dir));
    }
    h = (r3 * r2 * h0).normalized();
    k = (r3 * r2 * k0).normalized();
  }

  TwoBoneIk out;
  out.hip = h.cast<float>();
  out.knee = k.cast<float>();
  const Vec b_new = a + h * (b - a);
  const Vec c_new = b_new + k * (c - b);
  out.knee_position = b_new.cast<float>();
  out.ankle_position = c_new.cast<float>();
  out.reached = (c_new - t).norm() <= 1e-5 * std::max(l1 + l2, 1e-30) + 1e-30;
  return out;
}

// 2. Foot lock -------------------------------------------------------------------

namespace {

// The end conditions of a transition curve: value and slope, per unit of
// the curve's parameter.
struct Ends {
  Eigen::Vector3f value = Eigen::Vector3f::Zero();
  Eigen::Vector3f slope = Eigen::Vector3f::Zero();
};

// The cubic Hermite curve on t in [0, 1] from `a` to `b`, matching both
// ends' value and slope. (A quintic that also matched the curvature was
// measured to raise the jerk of generated clips: the acceleration of a
// jittery track at a contact's end is mostly noise.)
Eigen::Vector3f hermite(double t, const Ends& a, const Ends& b) {
  const double t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t;
  const double h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  return (h00 * a.value.cast<double>() + h10 * a.slope.cast<double>() +
          h01 * b.value.cast<double>() + h11 * b.slope.cast<double>())
      .cast<float>();
}

// `values` (one per frame) low-passed by a Gaussian of `sigma` frames cut at
// `half` frames either side and normalised over the frames inside the clip:
// nothing is reflected or extended past its ends.
template <class V>
std::vector<V> gaussian_inside(const std::vector<V>& values, int half, double sigma) {
  const int F = static_cast<int>(values.size());
  std::vector<V> out(values.size());
  for (int f = 0; f < F; ++f) {
    V sum = values[f] * 0.0;
    double weight = 0;
    for (int k = -half; k <= half; ++k) {
      if (f + k < 0 || f + k >= F) continue;
      const double w = std::exp(-0.5 * k * k / (sigma * sigma));
      sum += w * values[f + k], weight += w;
    }
    out[f] = sum / weight;
  }
  return out;
}

// Which way the body faces on each frame, horizontal and of unit length:
// square to the line between the first two legs' hips, on the side the
// toes point to over the whole clip (on any one frame a toe may point
// anywhere, over a clip they point ahead). Empty for fewer than two legs or
// hips that stand one above the other.
std::vector<Eigen::Vector3f> body_facing(const std::vector<Leg>& legs, int frames, int joints,
                                         const std::vector<Eigen::Vector3f>& p) {
  if (legs.size() < 2) return {};
  std::vector<Eigen::Vector3f> out(frames);
  double ahead = 0;
  for (int f = 0; f < frames; ++f) {
    const auto at = [&](int j) { return p[size_t(f) * joints + j]; };
    Eigen::Vector3f across = at(legs[0].hip) - at(legs[1].hip);
    across.y() = 0;
    if (across.norm() <= 1e-6f * std::max(1.0f, at(legs[0].hip).norm())) return {};
    out[f] = Eigen::Vector3f::UnitY().cross(across).normalized();
    for (const Leg& leg : legs) {
      Eigen::Vector3f toe = at(leg.toe) - at(leg.ankle);
      toe.y() = 0;
      ahead += toe.dot(out[f]);
    }
  }
  if (ahead < 0)
    for (Eigen::Vector3f& v : out) v = -v;
  return out;
}

// The knee's bend direction on each frame. A generated knee a few degrees
// from straight says little about where it points: its offset across the
// hip-ankle line is short, wanders, and flips behind the leg for a frame as
// the knee passes straight (bent towards such a pole, a held foot's knee
// popped backward). So the pole is that offset as a length, not a
// direction, low-passed over `smooth_seconds`, which lets the frames where
// the knee is clearly bent outweigh those where it is not, plus a lean of
// kToeLean thigh lengths the way the toes point, as knees bend over the
// feet, which decides a leg held straight. A low-passed bend behind the
// leg, which way the body faces (`facing`, one horizontal unit vector a
// frame, or empty), counts as bent as far in front.
constexpr float kToeLean = 0.05f;  // about three degrees of bend
std::vector<Eigen::Vector3f> poles(const Leg& leg, int frames, int joints,
                                   const std::vector<Eigen::Vector3f>& p, float fps,
                                   float smooth_seconds,
                                   const std::vector<Eigen::Vector3f>& facing) {
  std::vector<Eigen::Vector3f> across(frames, Eigen::Vector3f::Zero());
  for (int f = 0; f < frames; ++f) {
    const auto at = [&](int j) { return p[size_t(f) * joints + j]; };
    const Eigen::Vector3f ab = at(leg.knee) - at(leg.hip), ac = at(leg.ankle) - at(leg.hip);
    const float ac2 = ac.squaredNorm();
    if (ac2 > 0) across[f] = ab - ab.dot(ac) / ac2 * ac;
  }
  // A Gaussian cut at three deviations and renormalised at the clip's ends
  // (gaussian_inside), rather than smooth_track's point reflection there: a
  // reflected flicker backward at the first frames would come out three
  // times as large.
  const double sigma = smooth_seconds * fps;  // frames
  if (sigma > 1.0 / 3) {
    std::vector<Eigen::Vector3d> wide(across.size());
    for (size_t f = 0; f < across.size(); ++f) wide[f] = across[f].cast<double>();
    wide = gaussian_inside(wide, static_cast<int>(std::ceil(3 * sigma)), sigma);
    for (size_t f = 0; f < across.size(); ++f) across[f] = wide[f].cast<float>();
  }
  std::vector<Eigen::Vector3f> out(frames);
  for (int f = 0; f < frames; ++f) {
    const auto at = [&](int j) { return p[size_t(f) * joints + j]; };
    Eigen::Vector3f toe = at(leg.toe) - at(leg.ankle);
    toe.y() = 0;
    const float thigh = (at(leg.knee) - at(leg.hip)).norm();
    const Eigen::Vector3f lean = toe.norm() > 0
                                     ? Eigen::Vector3f(toe.normalized() * (kToeLean * thigh))
                                     : Eigen::Vector3f::Zero();
    // A knee bent backward, as a generated stand's often is by a few
    // degrees for seconds at a time, counts as bent as far forward. Taken as
    // it is, such a stretch turned the pole behind the leg, and where the
    // knee came forward again the held leg's bend flipped from one side to
    // the other in a frame (measured on a generated bow: the knee from -7 to
    // +11 degrees, the thigh twisting 20 degrees). The low-passed bend is
    // turned, not each frame's, so a knee's flicker about straight still
    // averages out; and forward is where the hips face, not where the toes
    // point: a Bandai foot's toe joint lies nearly under its ankle, and the
    // real knees of its walks were "behind" their toes on a fifth of the
    // frames, never behind the hips' facing.
    if (!facing.empty()) {
      const float behind = across[f].dot(facing[f]);
      if (behind < 0) across[f] -= 2 * behind * facing[f];
    }
    const Eigen::Vector3f pole = across[f] + lean;
    out[f] = pole.norm() > 0 ? Eigen::Vector3f(pole.normalized()) : Eigen::Vector3f::UnitZ();
  }
  return out;
}

// The sum over frames and tracks of the third difference's length: the
// jerk of `tracks` tracks of points stored frame after frame (up to the
// constant 1 / dt^3, which cancels where two are compared).
double track_jerk(const std::vector<Eigen::Vector3f>& p, int frames, int tracks) {
  double sum = 0;
  for (int f = 3; f < frames; ++f)
    for (int k = 0; k < tracks; ++k) {
      const auto at = [&](int g) { return p[size_t(g) * tracks + k].cast<double>(); };
      sum += (at(f) - 3 * at(f - 1) + 3 * at(f - 2) - at(f - 3)).norm();
    }
  return sum;
}

// A foot's long contacts cut where holding one spot would drag the leg away.
// A generated foot may stand on the ground while the body glides along it
// for seconds; held at one spot for all of that, the leg would be pulled out
// sideways, ever straighter, until it points at a spot a metre behind. So a
// contact longer than `longest` frames (a plant of a walk or a run is
// shorter, and is never cut) ends once its smooth track has left a patch of
// ground `reach` across (the lock holds it at the stillest frame in it), and
// the next begins `gap` frames later: the foot steps after the body, as a
// person's does. A piece left shorter than `shortest` frames at a contact's
// end is dropped, the step running on to the next contact. `steps` gets the
// index, in the result, of each contact that such a cut began. `airborne`
// marks the frames on which another foot is in the air of such a step: a
// cut whose step would overlap them waits until that foot is down, so the
// feet step one after the other, as a person shifting their stance does,
// rather than hopping together (two legs swinging at once doubled the
// clip's acceleration peaks on gliding stands).
std::vector<ContactRun> split_glides(const std::vector<ContactRun>& runs,
                                     const std::vector<Eigen::Vector3f>& smooth, float reach,
                                     int longest, int gap, int shortest,
                                     const std::vector<bool>& airborne,
                                     std::vector<size_t>& steps) {
  std::vector<ContactRun> out;
  const auto flat = [](const Eigen::Vector3f& v) { return std::hypot(v.x(), v.z()); };
  for (const ContactRun& run : runs) {
    if (reach <= 0 || run.length() <= longest) {
      out.push_back(run);
      continue;
    }
    int a = run.first;
    bool cut = false;
    while (a <= run.last) {
      // The piece grows while the diagonal of its frames' bounding box on
      // the ground is under `reach`: no two of them are farther apart, so
      // wherever in it the lock holds the toe, no frame is pulled farther.
      int b = a;
      Eigen::Vector3f lo = smooth[a], hi = smooth[a];
      while (b < run.last) {
        const Eigen::Vector3f next_lo = lo.cwiseMin(smooth[b + 1]), next_hi = hi.cwiseMax(smooth[b + 1]);
        if (flat(next_hi - next_lo) > reach) break;
        lo = next_lo, hi = next_hi, ++b;
      }
      // Wait for another foot's step to land: while this step would
      // overlap that one, the piece runs on to the last airborne frame the
      // step would cover.
      for (bool waited = true; waited && b < run.last;) {
        waited = false;
        for (int f = std::min(b + gap, run.last); f > b && !waited; --f)
          if (airborne[f]) b = f, waited = true;
      }
      if (cut && b - a + 1 < shortest) break;
      if (cut) steps.push_back(out.size());
      out.push_back({a, b});
      if (b == run.last) break;
      a = b + 1 + gap;
      cut = true;
    }
  }
  return out;
}

// The joint that carries the body: of the first leg's pelvis and the joints
// above it, the one nearest the root whose translation changes over the clip
// (Bandai's Hips under a joint_Root that stays at the origin), else the root.
int body_joint(const Motion& m, const Leg& leg) {
  const float tolerance = 1e-4f * leg_length(m.skeleton);
  int found = 0;
  bool any = false;
  for (int j = m.skeleton.joints[leg.hip].parent; j >= 0; j = m.skeleton.joints[j].parent) {
    for (int f = 1; f < m.frames; ++f)
      if ((m.translation(f, j) - m.translation(0, j)).cwiseAbs().maxCoeff() > tolerance) {
        found = j, any = true;
        break;
      }
  }
  return any ? found : 0;
}

// `values` smoothed from below: the least of them within `half` frames
// either side (lowest_within), then a Gaussian of `sigma` frames cut at the
// same window and normalised over the frames inside the clip. It is never
// above `values`: every frame of a frame's kernel took a minimum over a
// window that holds the frame itself. Negated in and out, it smooths from
// above and is never under them.
std::vector<double> smooth_under(const std::vector<float>& values, int half, double sigma) {
  const std::vector<float> least = lowest_within(values, half);
  return gaussian_inside(std::vector<double>(least.begin(), least.end()), half, sigma);
}

// The clip with the joint that carries the body (body_joint) raised by
// up(f) on each frame f (lowered where it is negative), in world space: its
// translation moves in its parent's frame.
template <class Up>
Motion raise_body(const Motion& in, const Leg& leg, Up&& up) {
  Motion out = in;
  const int body = body_joint(in, leg);
  const int parent = in.skeleton.joints[body].parent;
  std::vector<Eigen::Vector3f> pos;
  std::vector<Eigen::Quaternionf> rot;
  for (int f = 0; f < in.frames; ++f) {
    const float by = up(f);
    if (by == 0.0f) continue;
    Eigen::Quaternionf parent_world = Eigen::Quaternionf::Identity();
    if (parent >= 0) {
      forward_kinematics(in, f, pos, &rot);
      parent_world = rot[parent];
    }
    out.translation(f, body) += parent_world.conjugate() * Eigen::Vector3f(0, by, 0);
  }
  return out;
}

// The body lowered where it floats. Per frame, h is the lowest toe's height
// above the ground on the contacts' smooth tracks, and e the least h within
// half a settle window either side (lowest_within): a body that stands, runs
// or jumps touches the ground within every second, so e is about 0, and it is
// above 0 only where the body stays off the ground for longer than a jump.
// e is smoothed by a Gaussian cut at the same half window (a third of it
// one deviation), which keeps it under h on every frame: e on every frame of
// the kernel is a minimum over a window that holds the frame itself. So no
// foot is pushed under the ground. The body comes down by e less what
// remains, k tanh(e / k) for k the settle_leave fraction of the contacts'
// entering height: a float is left within k of the ground, where the lock
// then finds the foot's contacts and plants it, and a foot that hovers much
// less than k is left almost as it was (it comes down by about e^3 / (3 k^2)).
// The clip comes back as it was when nothing
// comes down by more than a thousandth of the leg's length: then nothing is
// returned, and the caller keeps the clip and the `contacts` (find_contacts
// of its legs' toes) it passed in.
std::optional<Motion> settle_on_ground(const Motion& in, const FootContacts& contacts, const Leg& leg,
                                       const FootLockOptions& options, int* lowered_frames) {
  *lowered_frames = 0;
  const int F = in.frames;
  const float fps = in.fps() > 0 ? in.fps() : 30.0f;
  const int half = static_cast<int>(std::lround(0.5f * options.settle_seconds * fps));
  if (half < 1 || F < 2) return std::nullopt;
  std::vector<float> h(F, std::numeric_limits<float>::max());
  for (size_t l = 0; l < contacts.smooth.size(); ++l)
    for (int f = 0; f < F; ++f) h[f] = std::min(h[f], contacts.smooth[l][f].y() - contacts.ground);
  for (float& v : h) v = std::max(0.0f, v);
  const std::vector<double> e = smooth_under(h, half, half / 3.0);

  const float leg_len = leg_length(in.skeleton);
  const double leave = std::max(0.0f, options.settle_leave) * contact_thresholds(options.contacts, in.skeleton).height;
  std::vector<float> down(F, 0.0f);
  float most = 0;
  for (int f = 0; f < F; ++f) {
    const double s = e[f];
    down[f] = static_cast<float>(leave > 0 ? s - leave * std::tanh(s / leave) : s);
    most = std::max(most, down[f]);
  }
  if (most <= 1e-3f * leg_len) return std::nullopt;

  Motion out = in;
  for (int f = 0; f < F; ++f) *lowered_frames += down[f] > 1e-3f * leg_len;
  return raise_body(in, leg, [&](int f) { return -down[f]; });
}

// The clip moved up or down as a whole so that `ground` comes to `floor`:
// the body joint's translation, on every frame, by the difference, in its
// parent's frame.
Motion put_on_floor(const Motion& in, const Leg& leg, float ground, float floor) {
  const float up = floor - ground;
  if (!std::isfinite(up) || up == 0.0f) return in;
  return raise_body(in, leg, [&](int) { return up; });
}

}  // namespace

Motion foot_lock(const Motion& source, const FootLockOptions& options, FootLockStats* stats) {
  FootLockStats st;
  const std::vector<Leg> legs = find_legs(source.skeleton);
  if (legs.empty() || source.frames == 0) {
    if (stats) *stats = st;
    return source;
  }
  std::vector<int> toes;
  for (const Leg& leg : legs) toes.push_back(leg.toe);
  if (options.floor && !options.contacts.ground) {
    // Locked as it is, then stood on the floor: the lock moves a floating
    // body, and the ground it holds the feet on is the locked clip's.
    FootLockOptions as_is = options;
    as_is.floor.reset();
    FootLockStats locked_st;
    const Motion locked = foot_lock(source, as_is, &locked_st);
    if (stats) *stats = locked_st, stats->ground = *options.floor;
    return put_on_floor(locked, legs.front(), locked_st.ground, *options.floor);
  }
  FootContacts contacts = find_contacts(source, toes, options.contacts);
  // The contacts are found again only on a clip the settling has moved.
  const std::optional<Motion> settled =
      settle_on_ground(source, contacts, legs.front(), options, &st.lowered_frames);
  const Motion& in = settled ? *settled : source;
  if (settled) contacts = find_contacts(in, toes, options.contacts);
  Motion out = in;
  const int F = in.frames, J = in.joint_count();

  std::vector<Eigen::Vector3f> P(size_t(F) * J);
  std::vector<Eigen::Quaternionf> R(size_t(F) * J);
  {
    std::vector<Eigen::Vector3f> pos;
    std::vector<Eigen::Quaternionf> rot;
    for (int f = 0; f < F; ++f) {
      forward_kinematics(in, f, pos, &rot);
      std::copy(pos.begin(), pos.end(), P.begin() + size_t(f) * J);
      std::copy(rot.begin(), rot.end(), R.begin() + size_t(f) * J);
    }
  }
  const auto pos = [&](int f, int j) -> const Eigen::Vector3f& { return P[size_t(f) * J + j]; };
  const auto rot = [&](int f, int j) -> const Eigen::Quaternionf& { return R[size_t(f) * J + j]; };

  const float ground = contacts.ground;
  st.ground = ground;
  const float fps = in.fps() > 0 ? in.fps() : 30.0f;
  const int blend = std::max(1, static_cast<int>(std::lround(options.blend_seconds * fps)));
  st.legs = static_cast<int>(legs.size());

  const float leg_len = leg_length(in.skeleton);
  const int step_gap = std::max(1, static_cast<int>(std::lround(options.step_seconds * fps)));
  const int shortest = std::max(1, static_cast<int>(std::lround(options.contacts.min_seconds * fps)));
  const int longest = static_cast<int>(std::lround(options.glide_seconds * fps));
  const float enter_speed = contact_thresholds(options.contacts, in.skeleton).speed;
  const std::vector<Eigen::Vector3f> facing = body_facing(legs, F, J, P);
  // The frames on which a foot is in the air of a step cut out of a glide.
  std::vector<bool> airborne(F, false);
  for (size_t l = 0; l < legs.size(); ++l) {
    const Leg& leg = legs[l];
    const std::vector<Eigen::Vector3f>& smooth = contacts.smooth[l];
    // The toe's velocity on its smooth track (per frame, central differences).
    const auto velocity = [&](int f) -> Eigen::Vector3f {
      const int a = std::max(0, f - 1), b = std::min(F - 1, f + 1);
      return b > a ? Eigen::Vector3f((smooth[b] - smooth[a]) / float(b - a))
                   : Eigen::Vector3f::Zero();
    };
    std::vector<size_t> steps;  // the contacts that begin after a step cut out of a glide
    const std::vector<ContactRun> runs =
        split_glides(contacts.runs[l], smooth, options.hold_reach * leg_len, longest, step_gap,
                     shortest, airborne, steps);
    st.steps += static_cast<int>(steps.size());
    for (size_t r : steps)
      std::fill(airborne.begin() + runs[r - 1].last + 1, airborne.begin() + runs[r].first, true);
    // Where the toe goes: its low-passed track moved by the correction c.
    // The low-pass is gentle (a Gaussian of 0.05 s by default) and takes out
    // the frame-to-frame jitter of generated feet, in the swing as in a
    // plant: measured, it is what keeps the lock from raising the clip's
    // jerk over the raw model's.
    std::vector<Eigen::Vector3f> c(F, Eigen::Vector3f::Zero());
    // The correction's end conditions where it leaves a contact's frame
    // `f` and runs `frames` frames (its slope per frame scaled to the
    // curve's parameter): the toe stands still in the contact, so the
    // correction's slope cancels the smooth track's velocity there, and the
    // toe leaves and meets the ground with no step in its speed.
    // The slope is capped at the contacts' entering speed (by default a leg
    // length per second): a contact's end can be a frame where the foot is
    // still coming down fast, and cancelling all of that speed would swing
    // the foot far off its path.
    const float most = enter_speed / fps;  // per frame
    const auto ends = [&](int f, int step, int frames) {
      Eigen::Vector3f v = velocity(f);
      if (v.norm() > most) v *= most / v.norm();
      Ends e;
      e.value = c[f];
      e.slope = -v * float(step * frames);
      return e;
    };
    for (const ContactRun& run : runs) {
      // The toe stands on the ground where its smooth track is slowest in
      // the contact: the moment the foot is most planted. (A contact's ends
      // hold frames of the foot landing and lifting, whose positions would
      // pull a mean off the spot a still foot stands on.) A generated foot
      // often hovers over the floor as it stands; a planted one touches it.
      int still = run.first;
      float slowest = std::numeric_limits<float>::max();
      for (int f = run.first; f <= run.last; ++f) {
        const Eigen::Vector3f v = velocity(f);
        const float speed = std::hypot(v.x(), v.z());
        if (speed < slowest) slowest = speed, still = f;
      }
      const Eigen::Vector3f spot(smooth[still].x(), ground, smooth[still].z());
      for (int f = run.first; f <= run.last; ++f) c[f] = spot - smooth[f];
      st.contacts += 1;
      st.locked_frames += run.length();
    }
    // Out of a contact the correction follows a cubic Hermite curve whose
    // slope at the contact's end cancels the smooth track's velocity there,
    // so the toe is continuous in position and velocity: from standing still
    // it accelerates into its swing. Across a swing of up to two blends the
    // horizontal correction runs whole from one plant to the next (the slide
    // is made up over the swing, the least acceleration that can do it); a
    // longer swing fades it out over one blend after a contact and in over
    // one before the next, and keeps the smooth track between. The vertical correction (down onto
    // the ground) always fades within a blend, or half the swing if shorter: the swing keeps its
    // own clearance instead of being lowered with the plant.
    const auto fade = [&](int from, int step, int frames, bool horizontal) {
      const Ends a = ends(from, step, frames + 1), zero;
      for (int k = 1; k <= frames; ++k) {
        const int f = from + step * k;
        if (f < 0 || f >= F) break;
        const double t = double(k) / (frames + 1);
        const Eigen::Vector3f v = hermite(t, a, zero);
        if (horizontal)
          c[f] = v;
        else
          c[f].y() = v.y();
      }
    };
    for (size_t r = 0; r < runs.size(); ++r) {
      if (r == 0) fade(runs[r].first, -1, blend, true);
      if (r + 1 == runs.size()) {
        fade(runs[r].last, 1, blend, true);
        continue;
      }
      const int a = runs[r].last, b = runs[r + 1].first, n = b - a;
      if (n - 1 > 2 * blend) {
        fade(a, 1, blend, true);
        fade(b, -1, blend, true);
        continue;
      }
      // The far end is met going backwards, so its slope's sign flips back.
      const Ends from = ends(a, 1, n);
      Ends to = ends(b, -1, n);
      to.slope = -to.slope;
      for (int f = a + 1; f < b; ++f) {
        c[f] = hermite(double(f - a) / n, from, to);
        c[f].y() = 0;
      }
      fade(a, 1, (n - 1) / 2, false);
      fade(b, -1, (n - 1) / 2, false);
    }
    // A step cut out of a glide lifts the foot, as a step does, rather than
    // sweeping it along the ground: a bump of step_lift leg lengths at its
    // middle, smooth at both ends (sin^2), over the swing the curves above
    // have already made.
    for (size_t r : steps) {
      const int a = runs[r - 1].last, b = runs[r].first, n = b - a;
      for (int f = a + 1; f < b; ++f) {
        const double w = std::sin(M_PI * double(f - a) / n);
        c[f].y() += static_cast<float>(options.step_lift * leg_len * w * w);
      }
    }

    const std::vector<Eigen::Vector3f> pole =
        poles(leg, F, J, P, fps, options.pole_smooth_seconds, facing);
    const int pelvis = in.skeleton.joints[leg.hip].parent;
    // The leg solved for the correction `cc`: its local rotations written to
    // `out`, and the world positions of its knee, ankle and toe on each
    // frame (three per frame) returned for the jerk guard below.
    FootLockStats leg_st;
    const auto solve = [&](const std::vector<Eigen::Vector3f>& cc, FootLockStats& s) {
      // The ankle's target on each frame.
      std::vector<Eigen::Vector3f> targets(F);
      for (int f = 0; f < F; ++f) {
        const Eigen::Vector3f& ankle = pos(f, leg.ankle);
        const Eigen::Vector3f& hip = pos(f, leg.hip);
        // The toe's goal, and the ankle's: the foot keeps its own turn (its
        // roll from heel to toe included), so the ankle sits where that turn
        // puts it behind the toe.
        targets[f] = ankle + (smooth[f] + cc[f] - pos(f, leg.toe));

        // Soft reach: a held foot the hip has moved away from would pull the
        // leg straight, and a knee snapping straight is a pop. Past 95% of the
        // leg's length (or the raw pose's own extension, if more) the target
        // comes closer along an exponential that never quite reaches full
        // extension, as Holden's IK softening does; a target no farther than
        // the raw pose's own ankle is never changed by it, so the curve stays
        // continuous where it meets the raw leg's reach.
        const float L = (pos(f, leg.knee) - hip).norm() + (ankle - pos(f, leg.knee)).norm();
        const float start = std::max(0.95f * L, (ankle - hip).norm());
        const Eigen::Vector3f d = targets[f] - hip;
        const float r = d.norm();
        if (r > start && L > 0) {
          const float room = std::max(L - start, 1e-4f * L);
          targets[f] = hip + d * ((start + room * (1.0f - std::exp(-(r - start) / room))) / r);
        }
      }
      // The bend low-passed: each target slides along its line from the hip
      // to the smoothed hip-to-target distance. The distance, not the
      // target, is smoothed, so a held foot stays on its spot but for the
      // hip's own jitter along the leg, which the raw leg carried as well.
      // Averages of reachable distances are reachable, so the soft reach
      // holds.
      if (options.bend_smooth_seconds > 0) {
        std::vector<float> reach(F);
        for (int f = 0; f < F; ++f) reach[f] = (targets[f] - pos(f, leg.hip)).norm();
        reach = smooth_values(reach, fps, options.bend_smooth_seconds);
        for (int f = 0; f < F; ++f) {
          const Eigen::Vector3f d = targets[f] - pos(f, leg.hip);
          const float r = d.norm();
          if (r > 0) targets[f] = pos(f, leg.hip) + d * (reach[f] / r);
        }
      }
      // Above the ground: each frame's target is raised by what its ankle or
      // toe (which sits where the foot's own turn puts it) has under the
      // ground. Raised frame by frame, a foot that swings down past the
      // ground would stop there with a kink in its speed, a pop in the leg's
      // turn (measured, the clamp was most of the lock's angular acceleration
      // peaks on long walks). So the lift is smoothed as the settling's
      // lowering is: the most any frame within 3 sigma needs, then a
      // Gaussian cut at the same window, which is at least what each frame
      // needs, since every frame in its kernel took a maximum over a window
      // that holds it.
      if (options.keep_above_ground) {
        std::vector<float> negated_need(F, 0.0f);
        bool any = false;
        for (int f = 0; f < F; ++f) {
          const float low = std::min(targets[f].y(), targets[f].y() + (pos(f, leg.toe) - pos(f, leg.ankle)).y());
          negated_need[f] = std::min(0.0f, low - ground);
          any = any || negated_need[f] < 0;
          s.lifted_frames += negated_need[f] < 0;
        }
        const double sigma = options.bend_smooth_seconds * fps;  // frames
        const std::vector<double> lift =
            any && sigma > 1.0 / 3 ? smooth_under(negated_need, static_cast<int>(std::ceil(3 * sigma)), sigma)
                                   : std::vector<double>(negated_need.begin(), negated_need.end());
        // Negated: the lift is the larger of the two (max guards the rounding).
        for (int f = 0; f < F; ++f) targets[f].y() += std::max(-negated_need[f], static_cast<float>(-lift[f]));
      }
      std::vector<Eigen::Vector3f> moved(size_t(F) * 3);
      for (int f = 0; f < F; ++f) {
        const Eigen::Vector3f& ankle = pos(f, leg.ankle);
        const Eigen::Vector3f& toe = pos(f, leg.toe);
        const Eigen::Vector3f& target = targets[f];
        const Eigen::Quaternionf& q_target = rot(f, leg.ankle);
        const TwoBoneIk ik = two_bone_ik(pos(f, leg.hip), pos(f, leg.knee), ankle, target, pole[f]);
        s.unreachable += !ik.reached;
        const Eigen::Quaternionf hip_world = (ik.hip * rot(f, leg.hip)).normalized();
        const Eigen::Quaternionf knee_world = (ik.knee * rot(f, leg.knee)).normalized();
        out.rotation(f, leg.hip) = (rot(f, pelvis).conjugate() * hip_world).normalized();
        out.rotation(f, leg.knee) = (hip_world.conjugate() * knee_world).normalized();
        out.rotation(f, leg.ankle) = (knee_world.conjugate() * q_target).normalized();
        // The foot keeps its world turn, so the toe keeps its offset from the ankle.
        moved[size_t(f) * 3 + 0] = ik.knee_position;
        moved[size_t(f) * 3 + 1] = ik.ankle_position;
        moved[size_t(f) * 3 + 2] = ik.ankle_position + (toe - ankle);
      }
      return moved;
    };
    // Jerk guard. Taking a slide out means making it up in the swing, and
    // on a clip whose raw legs are smooth the corrections' turns (each
    // transition matches position and velocity, not acceleration) can add
    // more jerk than the low-passed track takes out. An animator would
    // rather keep a trace of the slide than get a pop, so when the solved
    // leg's jerk (its knee, ankle and toe) is above the raw leg's, the
    // correction is low-passed over a little more time, half a frame of
    // sigma at a time, until it is not; the plants then drift by a fraction
    // of what they slid. Past the last step the most low-passed try is kept.
    std::vector<Eigen::Vector3f> raw(size_t(F) * 3);
    for (int f = 0; f < F; ++f) {
      raw[size_t(f) * 3 + 0] = pos(f, leg.knee);
      raw[size_t(f) * 3 + 1] = pos(f, leg.ankle);
      raw[size_t(f) * 3 + 2] = pos(f, leg.toe);
    }
    const double raw_jerk = track_jerk(raw, F, 3);
    std::vector<Eigen::Vector3f> cc = c;
    for (int tries = 0;; ++tries) {
      FootLockStats s;
      const double jerk = track_jerk(solve(cc, s), F, 3);
      if (jerk <= raw_jerk || tries == options.jerk_guard_steps) {
        st.lifted_frames += s.lifted_frames;
        st.unreachable += s.unreachable;
        st.smoothed_legs += tries > 0;
        break;
      }
      cc = smooth_track(c, fps, 0.5f * float(tries + 1) / fps);
    }
  }
  if (stats) *stats = st;
  return out;
}

}  // namespace saae
