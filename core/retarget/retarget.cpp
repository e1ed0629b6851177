// core/retarget/retarget.cpp: see core/retarget/retarget.h.
//
// Sections:
//   1. The rest alignment: which way each mapped bone points.
//   2. Posing the target frame by frame.
//   3. The feet, planted again on the target.
//   4. retarget.
#include "core/retarget/retarget.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/base/error.h"
#include "core/motion/kinematics.h"

namespace saae {

namespace {

struct RestWorld {
  std::vector<Eigen::Vector3f> pos;
  std::vector<Eigen::Quaternionf> rot;
};

RestWorld rest_world(const Skeleton& sk, const std::vector<Eigen::Quaternionf>& rest) {
  Motion m = make_rest_motion(sk, 1, 1.0f);
  for (int j = 0; j < sk.joint_count(); ++j) m.rotation(0, j) = rest[j];
  RestWorld w;
  forward_kinematics(m, 0, w.pos, &w.rot);
  return w;
}

bool is_ancestor(const Skeleton& sk, int ancestor, int j) {
  for (int k = sk.joints[j].parent; k >= 0; k = sk.joints[k].parent)
    if (k == ancestor) return true;
  return false;
}

// 1. Rest alignment ---------------------------------------------------------------

// Which mapped joint below a pair its bone points at: the nearest pair
// below it on both rigs, preferring the spine's way, then the middle finger.
int priority(const std::string& role) {
  if (role.rfind("spine", 0) == 0 || role == "chest" || role == "neck" || role == "head") return 0;
  if (role.rfind("middle", 0) == 0) return 1;
  if (role.rfind("index", 0) == 0) return 2;
  if (role.rfind("ring", 0) == 0) return 3;
  if (role.rfind("clavicle", 0) == 0 || role.rfind("thigh", 0) == 0) return 9;
  return 5;
}

int child_pair(const JointMap& map, const Skeleton& s, const Skeleton& t, size_t p) {
  int best = -1;
  for (size_t q = 0; q < map.pairs.size(); ++q) {
    if (q == p) continue;
    const JointPair& a = map.pairs[p];
    const JointPair& b = map.pairs[q];
    if (!is_ancestor(s, a.source, b.source) || !is_ancestor(t, a.target, b.target)) continue;
    // Nearest: no other pair between them on the target.
    bool between = false;
    for (const JointPair& c : map.pairs)
      if (c.target != b.target && c.target != a.target && is_ancestor(t, a.target, c.target) &&
          is_ancestor(t, c.target, b.target))
        between = true;
    if (between) continue;
    if (best < 0 || priority(b.role) < priority(map.pairs[best].role)) best = static_cast<int>(q);
  }
  return best;
}

// A joint's own way out where no pair lies below it: its first child along
// the largest subtree, or its End Site.
std::optional<Eigen::Vector3f> own_direction(const Skeleton& sk, const RestWorld& w, int j) {
  int child = -1;
  for (int c = j + 1; c < sk.joint_count(); ++c)
    if (sk.joints[c].parent == j && (w.pos[c] - w.pos[j]).norm() > 1e-6f) {
      child = c;
      break;
    }
  if (child >= 0) return (w.pos[child] - w.pos[j]).normalized();
  if (sk.joints[j].has_end_site && sk.joints[j].end_site.norm() > 1e-6f)
    return (w.rot[j] * sk.joints[j].end_site).normalized();
  return std::nullopt;
}

// The rotation that turns the target's rest direction `dt` onto the
// source's `ds` and, where both are given, the target's secondary axis
// (perpendicular to the primary) onto the source's about it.
Eigen::Quaternionf align(const Eigen::Vector3f& dt, const Eigen::Vector3f& ds,
                         const Eigen::Vector3f* st, const Eigen::Vector3f* ss) {
  Eigen::Quaternionf a = Eigen::Quaternionf::FromTwoVectors(dt, ds);
  if (st && ss) {
    Eigen::Vector3f x = a * *st, y = *ss;
    x -= x.dot(ds) * ds;
    y -= y.dot(ds) * ds;
    if (x.norm() > 1e-6f && y.norm() > 1e-6f)
      a = Eigen::Quaternionf::FromTwoVectors(x.normalized(), y.normalized()) * a;
  }
  return a.normalized();
}

// 3. The feet ----------------------------------------------------------------------

bool direct_leg(const Skeleton& sk, const BodySide& s) {
  return s.thigh >= 0 && s.calf >= 0 && s.foot >= 0 && sk.joints[s.calf].parent == s.thigh &&
         sk.joints[s.foot].parent == s.calf && sk.joints[s.thigh].parent >= 0 &&
         (s.toe < 0 || sk.joints[s.toe].parent == s.foot);
}

// The foot lock reads legs by their names and a Y-up world. A copy of the
// clip whose leg joints carry the names it reads (every other joint a
// neutral one) and whose root is turned so that the rig's up is +Y is
// locked, and its joints' rotations and translations are taken back.
Motion lock_feet(const Motion& in, const Body& body, float floor, FootLockStats* stats) {
  Motion proxy = in;
  Skeleton& sk = proxy.skeleton;
  for (int j = 0; j < sk.joint_count(); ++j) sk.joints[j].name = "j" + std::to_string(j);
  int legs = 0;
  for (int side = 0; side < 2; ++side) {
    const BodySide& s = side == 0 ? body.left : body.right;
    if (!direct_leg(in.skeleton, s)) continue;
    const std::string x = side == 0 ? "Left" : "Right";
    sk.joints[s.thigh].name = x + "UpLeg";
    sk.joints[s.calf].name = x + "Leg";
    sk.joints[s.foot].name = x + "Foot";
    if (s.toe >= 0) {
      // The toe's end is where the contacts are judged: its leaf.
      int end = s.toe;
      for (bool more = true; more;) {
        more = false;
        for (int c = end + 1; c < sk.joint_count(); ++c)
          if (sk.joints[c].parent == end) {
            end = c, more = true;
            break;
          }
      }
      sk.joints[s.toe].name = x + (end == s.toe ? "Toe" : "ToeBase");
      if (end != s.toe) sk.joints[end].name = x + "ToeEnd";
    }
    ++legs;
  }
  if (legs == 0) return in;
  const Eigen::Quaternionf to_y =
      Eigen::Quaternionf::FromTwoVectors(body.up, Eigen::Vector3f::UnitY());
  for (int f = 0; f < proxy.frames; ++f) {
    proxy.rotation(f, 0) = (to_y * proxy.rotation(f, 0)).normalized();
    proxy.translation(f, 0) = to_y * proxy.translation(f, 0);
  }
  FootLockOptions options;
  options.floor = floor;
  Motion locked = foot_lock(proxy, options, stats);
  Motion out = in;
  out.rotations = locked.rotations;
  out.translations = locked.translations;
  const Eigen::Quaternionf back = to_y.conjugate();
  for (int f = 0; f < out.frames; ++f) {
    out.rotation(f, 0) = (back * out.rotation(f, 0)).normalized();
    out.translation(f, 0) = back * out.translation(f, 0);
  }
  return out;
}

// The height the source clip's feet stand at along its up: the lower
// quartile over frames of its lowest foot joint.
float standing_toe_level(const Motion& m, const Body& b) {
  std::vector<int> feet;
  for (const BodySide* s : {&b.left, &b.right})
    for (int j : {s->foot, s->toe})
      if (j >= 0) feet.push_back(j);
  if (feet.empty() || m.frames == 0) return b.floor;
  std::vector<float> low(m.frames);
  std::vector<Eigen::Vector3f> pos;
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(m, f, pos);
    float lo = INFINITY;
    for (int j : feet) lo = std::min(lo, pos[j].dot(b.up));
    low[f] = lo;
  }
  std::nth_element(low.begin(), low.begin() + low.size() / 4, low.end());
  return low[low.size() / 4];
}

// The points of each foot's mesh: the vertices weighted mostly to the foot
// or toe joint, in that joint's frame at bind time, at most `most` of them
// (the lowest first, since they are the ones that reach the floor).
struct SolePoint {
  int joint;
  Eigen::Vector3f local;
};

std::vector<SolePoint> sole_points(const Character& c, const Body& b, int most) {
  std::vector<int> feet;
  for (const BodySide* s : {&b.left, &b.right})
    for (int j : {s->foot, s->toe})
      if (j >= 0) feet.push_back(j);
  std::vector<std::pair<float, SolePoint>> all;
  const Motion rest = rest_motion(c);
  std::vector<Eigen::Matrix4f> skin;
  skinning_matrices(c, rest, 0, skin);
  for (const SkinnedMesh& m : c.meshes) {
    const std::vector<Eigen::Vector3f> world = skin_positions(m, skin);
    for (size_t v = 0; v < m.positions.size(); ++v) {
      int k = 0;
      for (int q = 1; q < 4; ++q)
        if (m.weights[v][q] > m.weights[v][k]) k = q;
      const int j = m.joints[v][k];
      if (m.weights[v][k] < 0.5f || std::find(feet.begin(), feet.end(), j) == feet.end()) continue;
      // In the joint's frame: the bind transform's inverse takes the
      // vertex there.
      const Eigen::Vector4f local = c.inverse_bind[j] * m.positions[v].homogeneous();
      all.push_back({world[v].dot(b.up), {j, local.head<3>()}});
    }
  }
  std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<SolePoint> out;
  for (size_t i = 0; i < all.size() && static_cast<int>(out.size()) < most; ++i)
    out.push_back(all[i].second);
  return out;
}

}  // namespace

int keep_soles_above(Motion& m, const Character& c, const Body& b) {
  const std::vector<SolePoint> soles = sole_points(c, b, 256);
  if (soles.empty() || m.frames == 0) return 0;
  // The floor is where the mesh's own soles stand at rest.
  float floor = INFINITY;
  {
    std::vector<Eigen::Vector3f> p;
    std::vector<Eigen::Quaternionf> r;
    forward_kinematics(rest_motion(c), 0, p, &r);
    for (const SolePoint& s : soles)
      floor = std::min(floor, (p[s.joint] + r[s.joint] * s.local).dot(b.up));
  }
  const int F = m.frames;
  std::vector<float> need(F, 0.0f);
  std::vector<Eigen::Vector3f> p;
  std::vector<Eigen::Quaternionf> r;
  // The world rotation the hips' translation is expressed in, per frame,
  // kept from this pass for the lift below.
  const int hips = b.hips, parent = m.skeleton.joints[hips].parent;
  std::vector<Eigen::Quaternionf> above(F, Eigen::Quaternionf::Identity());
  for (int f = 0; f < F; ++f) {
    forward_kinematics(m, f, p, &r);
    if (parent >= 0) above[f] = r[parent];
    float low = INFINITY;
    for (const SolePoint& s : soles)
      low = std::min(low, (p[s.joint] + r[s.joint] * s.local).dot(b.up));
    need[f] = std::max(0.0f, floor - low);
  }
  // A lift that follows the need without a kink: the running maximum over a
  // tenth of a second either side, low-passed over the same span, which
  // stays at or above the need wherever the need is flat or rising slowly.
  const int h = std::max(1, static_cast<int>(std::lround(0.1f / std::max(m.frame_time, 1e-4f))));
  std::vector<float> lift(F, 0.0f);
  for (int f = 0; f < F; ++f)
    for (int g = std::max(0, f - h); g <= std::min(F - 1, f + h); ++g)
      lift[f] = std::max(lift[f], need[g]);
  std::vector<float> smooth(F, 0.0f);
  for (int f = 0; f < F; ++f) {
    float sum = 0, wsum = 0;
    for (int g = std::max(0, f - h); g <= std::min(F - 1, f + h); ++g) {
      const float w = 1.0f + float(h - std::abs(g - f));
      sum += w * lift[g];
      wsum += w;
    }
    smooth[f] = std::max(need[f], sum / wsum);
  }
  int lifted = 0;
  for (int f = 0; f < F; ++f) {
    if (smooth[f] <= 0) continue;
    ++lifted;
    m.translation(f, hips) += above[f].conjugate() * (smooth[f] * b.up);
  }
  return lifted;
}

RestPose identity_rest(const Skeleton& skeleton) {
  return {std::vector<Eigen::Quaternionf>(skeleton.joint_count(), Eigen::Quaternionf::Identity())};
}

Motion retarget(const Motion& source, const Character& target, const RetargetOptions& options,
                RetargetReport* report) {
  return retarget(source, identity_rest(source.skeleton), target, options, report);
}

Motion retarget(const Motion& source, const RestPose& source_rest, const Character& target,
                const RetargetOptions& options, RetargetReport* report) {
  const Skeleton& ss = source.skeleton;
  const Skeleton& ts = target.skeleton;
  const std::string tname = target.path.empty() ? "the target character" : target.path;
  // A rest pose with every bone along one axis (as Maya-style BVH files
  // such as Bandai Namco's have, their real pose being in the rotations)
  // says nothing of the body: the clip's first frame stands in for it.
  const bool first_frame = source.frames > 0 && degenerate_rest(ss, source_rest.rotations);
  const RestPose reference =
      first_frame ? RestPose{std::vector<Eigen::Quaternionf>(
                        source.rotations.begin(), source.rotations.begin() + ss.joint_count())}
                  : source_rest;
  Body sb = find_body(ss, reference.rotations, "the source skeleton");
  if (first_frame)
    sb.notes.push_back(
        "its rest pose has every bone along one line; its first frame is the reference pose");
  const Body tb = find_body(ts, target.rest_rotations, tname);
  const JointMap map = options.map ? *options.map : match_joints(ss, sb, ts, tb);
  for (const JointPair& p : map.pairs)
    if (p.source < 0 || p.source >= ss.joint_count() || p.target < 0 ||
        p.target >= ts.joint_count())
      throw Error(tname + ": the joint map names a joint the skeletons do not have (pair '" +
                  p.role + "')");
  const int hips_pair_source = sb.hips, hips_target = tb.hips;
  const int Jt = ts.joint_count(), F = source.frames;

  const RestWorld s0 = rest_world(ss, reference.rotations);
  const RestWorld t0 = rest_world(ts, target.rest_rotations);

  // The two worlds, related by the rest frames.
  Eigen::Matrix3f fs, ft;
  fs << sb.forward, sb.left_axis, sb.up;
  ft << tb.forward, tb.left_axis, tb.up;
  const Eigen::Quaternionf C(Eigen::Matrix3f(ft * fs.transpose()));

  // Each mapped target joint's rest, turned to point as the source's does.
  std::vector<Eigen::Quaternionf> aligned_rest(Jt, Eigen::Quaternionf::Identity());
  std::vector<int> driver(Jt, -1);
  for (size_t p = 0; p < map.pairs.size(); ++p) {
    const JointPair& jp = map.pairs[p];
    driver[jp.target] = jp.source;
    std::optional<Eigen::Vector3f> ds, dt;
    const int q = child_pair(map, ss, ts, p);
    if (q >= 0) {
      ds = (s0.pos[map.pairs[q].source] - s0.pos[jp.source]).normalized();
      dt = (t0.pos[map.pairs[q].target] - t0.pos[jp.target]).normalized();
    } else {
      ds = own_direction(ss, s0, jp.source);
      dt = own_direction(ts, t0, jp.target);
    }
    Eigen::Quaternionf a = Eigen::Quaternionf::Identity();
    if (ds && dt && ds->allFinite() && dt->allFinite()) {
      const Eigen::Vector3f dsc = C * *ds;
      // The hips and the chest also line up their left-right axis.
      std::optional<Eigen::Vector3f> side_s, side_t;
      auto across = [&](const RestWorld& w, const BodySide& l, const BodySide& r,
                        bool legs) -> std::optional<Eigen::Vector3f> {
        const int a1 = legs ? l.thigh : (l.clavicle >= 0 ? l.clavicle : l.upper_arm);
        const int b1 = legs ? r.thigh : (r.clavicle >= 0 ? r.clavicle : r.upper_arm);
        if (a1 < 0 || b1 < 0) return std::nullopt;
        return w.pos[a1] - w.pos[b1];
      };
      if (jp.target == tb.hips || (!tb.spine.empty() && jp.target == tb.spine.back())) {
        const bool legs = jp.target == tb.hips;
        side_s = across(s0, sb.left, sb.right, legs);
        side_t = across(t0, tb.left, tb.right, legs);
        if (side_s) side_s = C * *side_s;
      }
      a = align(*dt, dsc, side_t ? &*side_t : nullptr, side_s ? &*side_s : nullptr);
    }
    aligned_rest[jp.target] = (a * t0.rot[jp.target]).normalized();
  }

  // 2. Posing, frame by frame.
  const float k = options.scale_travel ? tb.leg_length / sb.leg_length : 1.0f;
  const float ground_s = standing_toe_level(source, sb);
  auto horizontal = [](const Eigen::Vector3f& p, const Eigen::Vector3f& up) {
    return Eigen::Vector3f(p - p.dot(up) * up);
  };
  // Horizontally the travel is scaled about each world's origin, so that a
  // clip that starts there starts there on the target too, and there and
  // back is the identity; vertically, from each rig's floor.
  const Eigen::Vector3f anchor_s = ground_s * sb.up;
  const Eigen::Vector3f anchor_t = tb.floor * tb.up;
  const bool root_above = hips_target != 0 && ts.joints[hips_target].parent >= 0;

  Motion out = rest_motion(target, F, source.frame_time);
  std::vector<Eigen::Vector3f> sp;
  std::vector<Eigen::Quaternionf> sr;
  std::vector<Eigen::Quaternionf> tw(Jt);
  std::vector<Eigen::Vector3f> tp(Jt);
  for (int f = 0; f < F; ++f) {
    forward_kinematics(source, f, sp, &sr);
    Eigen::Vector3f hips_world = anchor_t + k * (C * (sp[hips_pair_source] - anchor_s));
    Eigen::Vector3f travel = Eigen::Vector3f::Zero();
    if (options.root_motion == RootMotion::InPlace) {
      // The root joint above the hips takes the travel (the hips stay where
      // they are in the world), or it is dropped.
      travel = horizontal(hips_world - t0.pos[hips_target], tb.up);
      if (!root_above) hips_world -= travel;
    }
    for (int j = 0; j < Jt; ++j) {
      const int p = ts.joints[j].parent;
      const int s = driver[j];
      if (s >= 0) {
        const Eigen::Quaternionf delta = C * sr[s] * s0.rot[s].conjugate() * C.conjugate();
        tw[j] = (delta * aligned_rest[j]).normalized();
      } else {
        tw[j] = p < 0 ? target.rest_rotations[j]
                      : Eigen::Quaternionf((tw[p] * target.rest_rotations[j]).normalized());
      }
      out.rotation(f, j) =
          p < 0 ? tw[j] : Eigen::Quaternionf((tw[p].conjugate() * tw[j]).normalized());
      Eigen::Vector3f t = ts.joints[j].offset;
      if (p < 0 && root_above && options.root_motion == RootMotion::InPlace) t += travel;
      if (j == hips_target)
        t = p < 0 ? hips_world : Eigen::Vector3f(tw[p].conjugate() * (hips_world - tp[p]));
      out.translation(f, j) = t;
      tp[j] = p < 0 ? t : Eigen::Vector3f(tp[p] + tw[p] * t);
    }
  }
  // The hips now move: in BVH terms they need position channels.
  Joint& hj = out.skeleton.joints[hips_target];
  if (!out.skeleton.has_position_channels(hips_target))
    hj.channels.insert(hj.channels.begin(),
                       {Channel::Xposition, Channel::Yposition, Channel::Zposition});
  if (root_above && options.root_motion == RootMotion::InPlace &&
      !out.skeleton.has_position_channels(0))
    out.skeleton.joints[0].channels.insert(
        out.skeleton.joints[0].channels.begin(),
        {Channel::Xposition, Channel::Yposition, Channel::Zposition});

  RetargetReport rep;
  if (options.lock_feet && F > 0) {
    out = lock_feet(out, tb, tb.floor, &rep.feet);
    rep.feet_locked = rep.feet.legs > 0;
    if (target.has_mesh()) rep.mesh_lifted_frames = keep_soles_above(out, target, tb);
  }
  if (report) {
    rep.map = map;
    rep.source_body = sb;
    rep.target_body = tb;
    rep.travel_scale = k;
    *report = std::move(rep);
  }
  return out;
}

}  // namespace saae
