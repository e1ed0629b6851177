// core/motion/foot_lock.cpp
//
//   1. two_bone_ik: the solve in double, as three rotations about the hip.
//   2. foot_lock: the held targets of each contact, their blends, the solve.
#include "core/motion/foot_lock.h"

#include <algorithm>
#include <cmath>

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

// Perlin's quintic smootherstep: flat up to the second derivative at both
// ends, so a blend adds no step in acceleration (and less jerk) where it
// starts and stops.
double smootherstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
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
    // Three rotations, as in Holden's "Simple Two Joint IK": r0 and r1 bend
    // the hip and the knee about the leg's plane normal until the hip-ankle
    // distance is right (so the knee's own rotation changes about its hinge
    // only), r2 swings the leg onto the target, r3 twists it about the
    // hip-target line so the knee points at the pole.
    const Vec ab = b - a, ac = c - a;
    const Vec ac_dir = unit_or(ac, unit_or(ab, -Vec::UnitY()));
    const Vec at_dir = unit_or(t - a, ac_dir);
    const double d = std::clamp((t - a).norm(), std::abs(l1 - l2), l1 + l2);

    const double ac_ab_0 = safe_acos(ac_dir.dot(ab) / l1);
    const double ba_bc_0 = safe_acos((a - b).dot(c - b) / (l1 * l2));
    const double ac_ab_1 = safe_acos((l1 * l1 + d * d - l2 * l2) / (2 * l1 * std::max(d, eps)));
    const double ba_bc_1 = safe_acos((l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2));

    // The plane normal; for a straight leg, the plane the pole makes with it.
    Vec axis = ac_dir.cross(ab);
    if (axis.norm() < 1e-9 * l1) axis = ac_dir.cross(p);
    axis = unit_or(axis, any_perpendicular(ac_dir));

    const Quat r0(Eigen::AngleAxisd(ac_ab_1 - ac_ab_0, axis));
    const Quat r1(Eigen::AngleAxisd(ba_bc_1 - ba_bc_0, axis));
    const Quat r2 = from_to(ac_dir, at_dir);
    // The bend direction after r2 * r0, and the pole's, both across the hip-target line.
    const Vec bent = r2 * (r0 * ab);
    const Vec cur = bent - bent.dot(at_dir) * at_dir;
    const Vec want = p - p.dot(at_dir) * at_dir;
    Quat r3 = Quat::Identity();
    if (cur.norm() > 1e-6 * l1 && want.norm() > 1e-9 * std::max(1.0, p.norm())) {
      const double angle = std::atan2(at_dir.dot(cur.cross(want)), cur.dot(want));
      r3 = Quat(Eigen::AngleAxisd(angle, at_dir));
    }
    h = (r3 * r2 * r0).normalized();
    k = (r3 * r2 * r1 * r0).normalized();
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

// What one leg should do on one frame: move the ankle by `offset` and turn
// the foot by `turn` (pre-multiplying its world rotation), `weight` of the
// way. In a contact these take the foot to the held pose; in a blend they
// are the offset at the contact's nearest frame, so the foot keeps its own
// swing and only the lock's correction fades (a foot that did not slide is
// left where it was).
struct Hold {
  float weight = 0;
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();
  Eigen::Quaternionf turn = Eigen::Quaternionf::Identity();
};

// The knee's bend direction on each frame: the knee's offset across the
// hip-ankle line. Where the leg is straight there is none, so the nearest
// earlier frame's is used (the first valid one before it), and on a leg
// straight throughout, the direction the toes point, as knees bend forward.
std::vector<Eigen::Vector3f> poles(const Leg& leg, int frames, int joints,
                                   const std::vector<Eigen::Vector3f>& p) {
  std::vector<Eigen::Vector3f> out(frames);
  std::vector<bool> valid(frames, false);
  int first_valid = -1;
  for (int f = 0; f < frames; ++f) {
    const auto at = [&](int j) { return p[size_t(f) * joints + j]; };
    const Eigen::Vector3f ab = at(leg.knee) - at(leg.hip), ac = at(leg.ankle) - at(leg.hip);
    const float ac2 = ac.squaredNorm();
    const Eigen::Vector3f across = ac2 > 0 ? Eigen::Vector3f(ab - ab.dot(ac) / ac2 * ac) : ab;
    if (across.norm() > 1e-3f * ab.norm()) {
      out[f] = across.normalized();
      valid[f] = true;
      if (first_valid < 0) first_valid = f;
    }
  }
  Eigen::Vector3f fallback = Eigen::Vector3f::UnitZ();
  if (first_valid >= 0) {
    fallback = out[first_valid];
  } else if (frames > 0) {
    Eigen::Vector3f toe = p[leg.toe] - p[leg.ankle];
    toe.y() = 0;
    if (toe.norm() > 0) fallback = toe.normalized();
  }
  for (int f = 0; f < frames; ++f) {
    if (valid[f])
      fallback = out[f];
    else
      out[f] = fallback;
  }
  return out;
}

}  // namespace

Motion foot_lock(const Motion& in, const FootLockOptions& options, FootLockStats* stats) {
  FootLockStats st;
  Motion out = in;
  const std::vector<Leg> legs = find_legs(in.skeleton);
  const int F = in.frames, J = in.joint_count();
  if (legs.empty() || F == 0) {
    if (stats) *stats = st;
    return out;
  }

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

  std::vector<int> toes;
  for (const Leg& leg : legs) toes.push_back(leg.toe);
  const FootContacts contacts = find_contacts(in, toes, options.contacts);
  const float ground = contacts.ground;
  const float fps = in.fps() > 0 ? in.fps() : 30.0f;
  const int blend = std::max(0, static_cast<int>(std::lround(options.blend_seconds * fps)));
  st.legs = static_cast<int>(legs.size());

  // Raises a target so that neither the ankle nor the toe (at its offset
  // `toe` in the ankle's frame) is under the ground; returns whether it did.
  const auto lift = [&](Eigen::Vector3f& ankle, const Eigen::Quaternionf& q,
                        const Eigen::Vector3f& toe) {
    if (!options.keep_above_ground) return false;
    const float low = std::min(ankle.y(), (ankle + q * toe).y());
    if (low >= ground) return false;
    ankle.y() += ground - low;
    return true;
  };

  for (size_t l = 0; l < legs.size(); ++l) {
    const Leg& leg = legs[l];
    const std::vector<ContactRun>& runs = contacts.runs[l];
    std::vector<Hold> hold(F);
    for (size_t r = 0; r < runs.size(); ++r) {
      const ContactRun& run = runs[r];
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int f = run.first; f <= run.last; ++f) sum += pos(f, leg.ankle).cast<double>();
      Eigen::Vector3f held = (sum / run.length()).cast<float>();
      const int mid = (run.first + run.last) / 2;
      const Eigen::Quaternionf held_rot = rot(mid, leg.ankle);
      const Eigen::Vector3f toe = held_rot.conjugate() * (pos(mid, leg.toe) - pos(mid, leg.ankle));
      lift(held, held_rot, toe);
      const auto hold_at = [&](int f, int from, double w) {
        hold[f].weight = float(w);
        hold[f].offset = held - pos(from, leg.ankle);
        hold[f].turn = (held_rot * rot(from, leg.ankle).conjugate()).normalized();
      };
      for (int f = run.first; f <= run.last; ++f) hold_at(f, f, 1.0);
      // Blends take at most half of the gap to the neighbouring contact, so
      // two never overlap and each frame follows one held foot.
      const int before = r == 0 ? run.first : (run.first - runs[r - 1].last - 1) / 2;
      const int after =
          r + 1 == runs.size() ? F - 1 - run.last : (runs[r + 1].first - run.last - 1) / 2;
      const int b_in = std::min(blend, before), b_out = std::min(blend, after);
      for (int k = 1; k <= b_in; ++k)
        hold_at(run.first - k, run.first, smootherstep(1.0 - double(k) / (b_in + 1)));
      for (int k = 1; k <= b_out; ++k)
        hold_at(run.last + k, run.last, smootherstep(1.0 - double(k) / (b_out + 1)));
      st.contacts += 1;
      st.locked_frames += run.length();
    }

    const std::vector<Eigen::Vector3f> pole = poles(leg, F, J, P);
    const int pelvis = in.skeleton.joints[leg.hip].parent;
    for (int f = 0; f < F; ++f) {
      const Hold& h = hold[f];
      const Eigen::Vector3f& ankle = pos(f, leg.ankle);
      const Eigen::Quaternionf& q = rot(f, leg.ankle);
      Eigen::Vector3f target = ankle + h.weight * h.offset;
      const Eigen::Quaternionf q_target =
          h.weight > 0 ? (Eigen::Quaternionf::Identity().slerp(h.weight, h.turn) * q).normalized()
                       : q;
      const bool under = std::min(ankle.y(), pos(f, leg.toe).y()) < ground;
      const bool lifted = lift(target, q_target, q.conjugate() * (pos(f, leg.toe) - ankle));
      if (h.weight <= 0 && !lifted) continue;  // nothing to do: the frame stays as it was
      st.lifted_frames += under && options.keep_above_ground;

      // Soft reach: a held foot the hip has moved away from would pull the
      // leg straight, and a knee snapping straight is a pop. Past 95% of the
      // leg's length (or the raw pose's own extension, if more) the target
      // comes closer along an exponential that never quite reaches full
      // extension, as Holden's IK softening does; the raw pose (weight 0)
      // is never changed by it, so the blends stay continuous.
      {
        const Eigen::Vector3f& hip = pos(f, leg.hip);
        const float L = (pos(f, leg.knee) - hip).norm() + (ankle - pos(f, leg.knee)).norm();
        const float start = std::max(0.95f * L, (ankle - hip).norm());
        const Eigen::Vector3f d = target - hip;
        const float r = d.norm();
        if (r > start && L > 0) {
          const float room = std::max(L - start, 1e-4f * L);
          target = hip + d * ((start + room * (1.0f - std::exp(-(r - start) / room))) / r);
        }
      }
      const TwoBoneIk ik = two_bone_ik(pos(f, leg.hip), pos(f, leg.knee), ankle, target, pole[f]);
      st.unreachable += !ik.reached;
      const Eigen::Quaternionf hip_world = (ik.hip * rot(f, leg.hip)).normalized();
      const Eigen::Quaternionf knee_world = (ik.knee * rot(f, leg.knee)).normalized();
      out.rotation(f, leg.hip) = (rot(f, pelvis).conjugate() * hip_world).normalized();
      out.rotation(f, leg.knee) = (hip_world.conjugate() * knee_world).normalized();
      out.rotation(f, leg.ankle) = (knee_world.conjugate() * q_target).normalized();
    }
  }
  if (stats) *stats = st;
  return out;
}

}  // namespace saae
