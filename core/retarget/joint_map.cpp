// core/retarget/joint_map.cpp: see core/retarget/joint_map.h.
//
// Sections:
//   1. Names: tokens, sides, roles.
//   2. The body: hips, legs, spine, arms, sides, the rest frame.
//   3. Matching two bodies.
//   4. The JSON file.
#include "core/retarget/joint_map.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/motion/kinematics.h"

namespace saae {

namespace {

// 1. Names ----------------------------------------------------------------------

// A joint name cut into lower-case words: at punctuation, at a lower-case
// letter followed by a capital ("LeftUpLeg"), before the last capital of a
// run followed by a lower-case letter ("LThigh"), and between letters and
// digits ("Spine1"). A namespace ("mixamorig:") or path ("Armature|") is
// dropped first.
std::vector<std::string> name_tokens(const std::string& full) {
  std::string name = full;
  const size_t cut = name.find_last_of(":|");
  if (cut != std::string::npos && cut + 1 < name.size()) name = name.substr(cut + 1);
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(cur);
    cur.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    if (!cur.empty()) {
      const unsigned char p = static_cast<unsigned char>(name[i - 1]);
      const bool next_lower =
          i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
      if ((std::islower(p) && std::isupper(c)) ||
          (std::isupper(p) && std::isupper(c) && next_lower) ||
          (std::isdigit(p) != 0) != (std::isdigit(c) != 0))
        flush();
    }
    cur += static_cast<char>(std::tolower(c));
  }
  flush();
  return out;
}

bool contains(const std::vector<std::string>& words, std::initializer_list<const char*> any) {
  for (const auto& w : words)
    for (const char* a : any)
      if (w == a) return true;
  return false;
}

bool is_finger_role(const std::string& r) {
  for (const char* f : {"thumb", "index", "middle", "ring", "pinky"})
    if (r.rfind(f, 0) == 0) return true;
  return false;
}

}  // namespace

NameRole role_of_name(const std::string& name) {
  NameRole out;
  std::vector<std::string> words;
  std::string number;
  for (const std::string& t : name_tokens(name)) {
    if (t == "l" || t == "left") {
      out.side = 1;
    } else if (t == "r" || t == "right") {
      out.side = -1;
    } else if (std::isdigit(static_cast<unsigned char>(t[0]))) {
      if (number.empty()) number = std::to_string(std::stoi(t.substr(0, 6)));
    } else if (!contains({t},
                         {"mixamorig", "bip", "def", "org", "mch", "jnt", "joint", "bone",
                          "skeleton", "j", "b", "bn", "sk", "ctrl", "rig", "valve", "biped"})) {
      words.push_back(t);
    }
  }
  std::string compact;
  for (const auto& w : words) compact += w;
  auto is = [&](std::initializer_list<const char*> any) {
    for (const char* a : any)
      if (compact == a) return true;
    return false;
  };
  if (compact.find("twist") != std::string::npos || contains(words, {"roll"})) {
    out.role = "twist";
  } else if (contains(words, {"end", "top", "nub", "tip", "site", "null"})) {
    out.role = "end";
  } else if (contains(words, {"thumb", "index", "middle", "ring", "pinky", "pinkie", "little"})) {
    std::string f;
    for (const auto& w : words)
      if (contains({w}, {"thumb", "index", "middle", "ring", "pinky", "pinkie", "little"})) f = w;
    if (f == "pinkie" || f == "little") f = "pinky";
    out.role = f + number;
  } else if (contains(words, {"toe", "toes", "toebase", "ball"}) || is({"toebase"})) {
    out.role = "toe";
  } else if (contains(words, {"foot", "ankle"})) {
    out.role = "foot";
  } else if (is({"upleg", "upperleg", "thigh", "femur"}) || contains(words, {"thigh"})) {
    out.role = "thigh";
  } else if (is({"leg", "lowerleg", "loleg", "calf", "shin", "knee", "tibia"}) ||
             contains(words, {"calf", "shin", "knee"})) {
    out.role = "calf";
  } else if (contains(words, {"clavicle", "collar", "collarbone", "clav"}) || is({"shoulder"})) {
    out.role = "clavicle";
  } else if (is({"upperarm", "uparm", "arm", "shldr", "humerus"}) || contains(words, {"shldr"})) {
    out.role = "upperarm";
  } else if (is({"forearm", "lowerarm", "loarm", "elbow", "radius"})) {
    out.role = "forearm";
  } else if (contains(words, {"wrist"})) {
    out.role = "wrist";
  } else if (contains(words, {"hand", "palm"})) {
    out.role = "hand";
  } else if (is({"hips", "hip", "pelvis"})) {
    out.role = out.side != 0 ? "hipjoint" : "hips";
  } else if (contains(words, {"spine", "abdomen", "chest", "torso", "back", "lowerback",
                              "upperback", "abdomen2", "upperchest", "waist"})) {
    out.role = "spine";
  } else if (contains(words, {"neck"})) {
    out.role = "neck";
  } else if (contains(words, {"head"})) {
    out.role = "head";
  } else if (contains(words, {"root"})) {
    out.role = "root";
  }
  return out;
}

namespace {

// 2. The body ---------------------------------------------------------------------

struct Tree {
  const Skeleton& sk;
  std::vector<std::vector<int>> children;
  std::vector<int> size;  // joints in each subtree
  std::vector<Eigen::Vector3f> pos;

  Tree(const Skeleton& s, const std::vector<Eigen::Quaternionf>& rest) : sk(s) {
    const int J = s.joint_count();
    children.resize(J);
    size.assign(J, 1);
    for (int j = 0; j < J; ++j)
      if (s.joints[j].parent >= 0) children[s.joints[j].parent].push_back(j);
    for (int j = J - 1; j >= 0; --j)
      if (s.joints[j].parent >= 0) size[s.joints[j].parent] += size[j];
    Motion m = make_rest_motion(s, 1, 1.0f);
    for (int j = 0; j < J; ++j) m.rotation(0, j) = rest[j];
    forward_kinematics(m, 0, pos);
  }
  // From j down, always into the largest subtree, to a leaf.
  std::vector<int> main_path(int j) const {
    std::vector<int> p{j};
    while (!children[j].empty()) {
      j = *std::max_element(children[j].begin(), children[j].end(),
                            [&](int a, int b) { return size[a] < size[b]; });
      p.push_back(j);
    }
    return p;
  }
  bool under(int j, int ancestor) const {
    for (int k = j; k >= 0; k = sk.joints[k].parent)
      if (k == ancestor) return true;
    return false;
  }
};

// The joint the legs branch from: two child subtrees of one size (the
// legs) and one larger (the spine). A name that says hips or pelvis wins
// where it fits this shape; else the first such joint from the root.
int find_hips(const Tree& t, int& leg_a, int& leg_b, int& spine_root) {
  const int J = t.sk.joint_count();
  auto fits = [&](int j) {
    const auto& ch = t.children[j];
    for (size_t a = 0; a < ch.size(); ++a)
      for (size_t b = a + 1; b < ch.size(); ++b) {
        if (t.size[ch[a]] != t.size[ch[b]] || t.size[ch[a]] < 2) continue;
        for (int c : ch)
          if (c != ch[a] && c != ch[b] && t.size[c] > t.size[ch[a]]) {
            leg_a = ch[a], leg_b = ch[b], spine_root = c;
            return true;
          }
      }
    return false;
  };
  for (int j = 0; j < J; ++j)
    if (role_of_name(t.sk.joints[j].name).role == "hips" && fits(j)) return j;
  for (int j = 0; j < J; ++j)
    if (fits(j)) return j;
  return -1;
}

// The joints of `path` whose name gives `role` (or, for "hand", "wrist",
// which wins over "hand": KayKit's wrist.l carries the hand and hand.l is
// its tip).
std::vector<int> named(const Skeleton& sk, const std::vector<int>& path, const std::string& role) {
  std::vector<int> out;
  for (int j : path) {
    const std::string r = role_of_name(sk.joints[j].name).role;
    if (r == role) out.push_back(j);
  }
  if (role == "hand") {
    const std::vector<int> wrist = named(sk, path, "wrist");
    if (!wrist.empty()) return wrist;
  }
  return out;
}

int index_in(const std::vector<int>& path, int j) {
  const auto it = std::find(path.begin(), path.end(), j);
  return it == path.end() ? -1 : static_cast<int>(it - path.begin());
}

// The roles of `roles` along `path` by name, where each is found once and
// in order; false where the names do not say it.
bool by_names(const Skeleton& sk, const std::vector<int>& path,
              const std::vector<std::string>& roles, const std::vector<bool>& required,
              std::vector<int>& out) {
  out.assign(roles.size(), -1);
  int last = -1;
  for (size_t r = 0; r < roles.size(); ++r) {
    const std::vector<int> c = named(sk, path, roles[r]);
    if (c.size() > 1) return false;
    if (c.empty()) {
      if (required[r]) return false;
      continue;
    }
    const int at = index_in(path, c[0]);
    if (at <= last) return false;
    last = at;
    out[r] = c[0];
  }
  return true;
}

void find_leg(const Tree& t, int leg_root, const Eigen::Vector3f& up, BodySide& side,
              std::vector<std::string>& notes) {
  const std::vector<int> path = t.main_path(leg_root);
  std::vector<int> r;
  if (by_names(t.sk, path, {"thigh", "calf", "foot", "toe"}, {true, true, true, false}, r)) {
    side.thigh = r[0], side.calf = r[1], side.foot = r[2], side.toe = r[3];
    if (side.toe < 0) {
      const int at = index_in(path, side.foot);
      if (at + 1 < static_cast<int>(path.size()) &&
          role_of_name(t.sk.joints[path[at + 1]].name).role != "end")
        side.toe = path[at + 1];
    }
    return;
  }
  // Geometry: heights above the lowest joint of the leg, as fractions of the
  // leg's top.
  float ground = INFINITY;
  for (int j : path) ground = std::min(ground, t.pos[j].dot(up));
  const float top = t.pos[path[0]].dot(up) - ground;
  auto h = [&](int j) { return (t.pos[j].dot(up) - ground) / std::max(top, 1e-6f); };
  int ankle = -1;
  for (size_t i = 2; i < path.size() && ankle < 0; ++i)
    if (h(path[i]) <= 0.2f) ankle = static_cast<int>(i);
  if (ankle < 0) ankle = static_cast<int>(path.size()) - 1;
  int knee = -1;
  float best = INFINITY;
  for (int i = 1; i < ankle; ++i) {
    const float d = std::abs(h(path[i]) - 0.5f);
    if (h(path[i]) > 0.25f && h(path[i]) < 0.8f && d < best) best = d, knee = i;
  }
  if (knee < 0) knee = ankle - 1;
  if (knee < 1) return;  // not a leg of three joints
  side.thigh = path[knee - 1];
  side.calf = path[knee];
  side.foot = path[ankle];
  side.toe = ankle + 1 < static_cast<int>(path.size()) ? path[ankle + 1] : -1;
  notes.push_back("leg '" + t.sk.joints[leg_root].name +
                  "': names did not say which joint is which, placed by height");
}

void find_arm(const Tree& t, int arm_root, BodySide& side, std::vector<std::string>& notes) {
  const std::vector<int> path = t.main_path(arm_root);
  std::vector<int> r;
  if (by_names(t.sk, path, {"clavicle", "upperarm", "forearm", "hand"}, {false, true, true, true},
               r)) {
    side.clavicle = r[0], side.upper_arm = r[1], side.forearm = r[2], side.hand = r[3];
    return;
  }
  // The hand is where the fingers branch (or the chain's end).
  int k = 0;
  while (k + 1 < static_cast<int>(path.size()) && t.children[path[k]].size() < 2) ++k;
  if (t.children[path[k]].empty() && k >= 3 &&
      role_of_name(t.sk.joints[path[k]].name).role == "end")
    --k;
  if (k < 2) return;
  side.hand = path[k];
  side.forearm = path[k - 1];
  side.upper_arm = path[k - 2];
  side.clavicle = k >= 3 ? path[k - 3] : -1;
  notes.push_back("arm '" + t.sk.joints[arm_root].name + "': placed by the chain's shape");
}

// The side a limb's names give: the sum of its joints' side markers.
int named_side(const Skeleton& sk, const BodySide& s) {
  int sum = 0;
  for (int j : {s.clavicle, s.upper_arm, s.forearm, s.hand, s.thigh, s.calf, s.foot, s.toe})
    if (j >= 0) sum += role_of_name(sk.joints[j].name).side;
  return sum > 0 ? 1 : sum < 0 ? -1 : 0;
}

void merge_arm(BodySide& into, const BodySide& arm) {
  into.clavicle = arm.clavicle, into.upper_arm = arm.upper_arm, into.forearm = arm.forearm,
  into.hand = arm.hand;
}

}  // namespace

Body find_body(const Skeleton& sk, const std::vector<Eigen::Quaternionf>& rest,
               const std::string& what) {
  if (static_cast<int>(rest.size()) != sk.joint_count())
    throw Error(what + ": the rest pose has " + std::to_string(rest.size()) + " rotations for " +
                std::to_string(sk.joint_count()) + " joints");
  const Tree t(sk, rest);
  Body b;
  int leg_a = -1, leg_b = -1, spine_root = -1;
  b.hips = find_hips(t, leg_a, leg_b, spine_root);
  if (b.hips < 0)
    throw Error(what +
                ": no hips found: no joint has two legs (two branches of one size) and a larger "
                "branch (the spine)");

  // Up: from the legs' ends to the hips, which holds in a T- and an A-pose.
  auto far_end = [&](int root) {
    int best = root;
    for (int j = 0; j < sk.joint_count(); ++j)
      if (t.under(j, root) &&
          (t.pos[j] - t.pos[b.hips]).norm() > (t.pos[best] - t.pos[b.hips]).norm())
        best = j;
    return best;
  };
  const Eigen::Vector3f feet = 0.5f * (t.pos[far_end(leg_a)] + t.pos[far_end(leg_b)]);
  b.up = (t.pos[b.hips] - feet).normalized();
  if (!b.up.allFinite())
    throw Error(what + ": the legs end at the hips; cannot tell which way is up");

  BodySide la, lb;
  find_leg(t, leg_a, b.up, la, b.notes);
  find_leg(t, leg_b, b.up, lb, b.notes);
  // Refined: the hips stand over the ankles, while the legs' far ends (the
  // toes) lie forward of them.
  if (la.foot >= 0 && lb.foot >= 0) {
    const Eigen::Vector3f up =
        (t.pos[b.hips] - 0.5f * (t.pos[la.foot] + t.pos[lb.foot])).normalized();
    if (up.allFinite() && up.dot(b.up) > 0.5f) b.up = up;
  }
  // Files are Y up or Z up (or, rarely, X): within 30 degrees of an axis,
  // the axis is taken, since a pose (a first frame mid-stride, a slight
  // lean) tilts the estimate and a tilted up would make a long walk climb.
  for (int a = 0; a < 3; ++a)
    if (std::abs(b.up[a]) > std::cos(30.0f * float(M_PI) / 180.0f)) {
      const float sign = b.up[a] > 0 ? 1.0f : -1.0f;
      b.up = Eigen::Vector3f::Zero();
      b.up[a] = sign;
      break;
    }

  // The spine: from the hips to the joint highest above them.
  int top = spine_root;
  for (int j = 0; j < sk.joint_count(); ++j)
    if (t.under(j, spine_root) &&
        (t.pos[j] - t.pos[b.hips]).dot(b.up) > (t.pos[top] - t.pos[b.hips]).dot(b.up))
      top = j;
  std::vector<int> chain;
  for (int k = top; k != b.hips && k >= 0; k = sk.joints[k].parent) chain.insert(chain.begin(), k);
  const std::set<int> on_chain(chain.begin(), chain.end());
  // The arms: the two largest branches off the chain.
  std::vector<std::pair<int, int>> branches;  // (root, attach index on chain)
  for (size_t i = 0; i + 1 < chain.size(); ++i)
    for (int c : t.children[chain[i]])
      if (!on_chain.count(c) && t.size[c] >= 2) branches.push_back({c, static_cast<int>(i)});
  std::stable_sort(branches.begin(), branches.end(),
                   [&](auto x, auto y) { return t.size[x.first] > t.size[y.first]; });
  int chest = static_cast<int>(chain.size()) - 1;
  BodySide aa, ab;
  if (branches.size() >= 2) {
    find_arm(t, branches[0].first, aa, b.notes);
    find_arm(t, branches[1].first, ab, b.notes);
    chest = std::max(branches[0].second, branches[1].second);
  } else {
    b.notes.push_back("no arms found");
    chest = std::max(0, static_cast<int>(chain.size()) - 3);
  }
  b.spine.assign(chain.begin(), chain.begin() + chest + 1);
  std::vector<int> above(chain.begin() + chest + 1, chain.end());
  if (!above.empty() && t.children[above.back()].empty() &&
      (role_of_name(sk.joints[above.back()].name).role == "end" || above.size() >= 3))
    above.pop_back();
  for (int j : above)
    if (role_of_name(sk.joints[j].name).role == "head") {
      b.head = j;
      break;
    }
  if (b.head < 0 && !above.empty()) b.head = above.back();
  if (!above.empty() && above.front() != b.head) b.neck = above.front();

  // Sides: from the names, else from the rest pose (left = up x forward,
  // forward the way the toes point).
  Eigen::Vector3f fwd = Eigen::Vector3f::Zero();
  for (const BodySide* s : {&la, &lb})
    if (s->toe >= 0 && s->foot >= 0) fwd += t.pos[s->toe] - t.pos[s->foot];
  fwd -= fwd.dot(b.up) * b.up;
  const bool has_fwd = fwd.norm() > 1e-6f;
  const Eigen::Vector3f geo_left =
      has_fwd ? Eigen::Vector3f(b.up.cross(fwd.normalized())) : Eigen::Vector3f::Zero();
  auto side_of = [&](const BodySide& s, int root) {
    const int n = named_side(sk, s);
    if (n != 0) return n;
    if (!has_fwd) return 0;
    return (t.pos[root] - t.pos[b.hips]).dot(geo_left) >= 0 ? 1 : -1;
  };
  int sa = side_of(la, leg_a), sb = side_of(lb, leg_b);
  if (sa == sb || sa == 0) {
    // Names or geometry could not tell the legs apart: the first is left,
    // as a BVH lists it, and the user's map file can say otherwise.
    b.notes.push_back("the legs' sides are not named; the first is taken as the left");
    sa = 1, sb = -1;
  }
  b.left = sa > 0 ? la : lb;
  b.right = sa > 0 ? lb : la;
  if (branches.size() >= 2) {
    int xa = side_of(aa, branches[0].first), xb = side_of(ab, branches[1].first);
    if (xa == xb || xa == 0) {
      // The arm on the left leg's side is the left arm.
      const Eigen::Vector3f l = t.pos[b.left.thigh >= 0 ? b.left.thigh : b.hips] -
                                t.pos[b.right.thigh >= 0 ? b.right.thigh : b.hips];
      xa = (t.pos[branches[0].first] - t.pos[branches[1].first]).dot(l) >= 0 ? 1 : -1;
      xb = -xa;
    }
    merge_arm(xa > 0 ? b.left : b.right, aa);
    merge_arm(xa > 0 ? b.right : b.left, ab);
  }

  // The rest frame.
  Eigen::Vector3f l = Eigen::Vector3f::Zero();
  if (b.left.thigh >= 0 && b.right.thigh >= 0) l = t.pos[b.left.thigh] - t.pos[b.right.thigh];
  l -= l.dot(b.up) * b.up;
  if (l.norm() < 1e-6f) l = geo_left;
  if (l.norm() < 1e-6f) l = b.up.unitOrthogonal();
  b.left_axis = l.normalized();
  b.forward = b.left_axis.cross(b.up).normalized();

  // The leg's length: thigh to knee to ankle, plus the ankle's height over
  // the floor, so that it measures how high the hips stand.
  b.floor = INFINITY;
  for (const BodySide* s : {&b.left, &b.right})
    for (int j : {s->foot, s->toe})
      if (j >= 0) b.floor = std::min(b.floor, t.pos[j].dot(b.up));
  if (!std::isfinite(b.floor)) b.floor = feet.dot(b.up);
  float legs = 0;
  int n = 0;
  for (const BodySide* s : {&b.left, &b.right})
    if (s->thigh >= 0 && s->calf >= 0 && s->foot >= 0) {
      legs += (t.pos[s->calf] - t.pos[s->thigh]).norm() + (t.pos[s->foot] - t.pos[s->calf]).norm() +
              (t.pos[s->foot].dot(b.up) - b.floor);
      ++n;
    }
  b.leg_length = n > 0 ? legs / float(n) : (t.pos[b.hips].dot(b.up) - b.floor);
  if (!(b.leg_length > 0)) throw Error(what + ": the legs have no length");
  return b;
}

// 3. Matching -----------------------------------------------------------------------

int JointMap::target_of(int source) const {
  for (const auto& p : pairs)
    if (p.source == source) return p.target;
  return -1;
}
int JointMap::source_of(int target) const {
  for (const auto& p : pairs)
    if (p.target == target) return p.source;
  return -1;
}

namespace {

// Finger roles ("thumb1") of the joints under a hand, first of each kept.
std::map<std::string, int> fingers(const Skeleton& sk, int hand) {
  std::map<std::string, int> out;
  if (hand < 0) return out;
  for (int j = hand + 1; j < sk.joint_count(); ++j) {
    bool below = false;
    for (int k = sk.joints[j].parent; k >= 0; k = sk.joints[k].parent)
      if (k == hand) below = true;
    if (!below) continue;
    const std::string r = role_of_name(sk.joints[j].name).role;
    if (is_finger_role(r) && !out.count(r)) out[r] = j;
  }
  return out;
}

}  // namespace

JointMap match_joints(const Skeleton& source, const Body& s, const Skeleton& target,
                      const Body& t) {
  JointMap m;
  std::set<int> used_s, used_t;
  auto add = [&](const std::string& role, int a, int b) {
    if (a < 0 || b < 0 || used_s.count(a) || used_t.count(b)) return;
    used_s.insert(a), used_t.insert(b);
    m.pairs.push_back({role, a, b});
  };
  add("hips", s.hips, t.hips);
  const int n = static_cast<int>(s.spine.size()), k = static_cast<int>(t.spine.size());
  if (n > 0 && k > 0) {
    if (n >= 2 && k >= 2) add("spine_1", s.spine.front(), t.spine.front());
    for (int i = 1; i + 1 < k; ++i) {
      const int si = static_cast<int>(std::lround(double(i) * (n - 1) / double(k - 1)));
      if (si > 0 && si < n - 1) add("spine_" + std::to_string(i + 1), s.spine[si], t.spine[i]);
    }
    add("chest", s.spine.back(), t.spine.back());
  }
  add("neck", s.neck, t.neck);
  add("head", s.head, t.head);
  for (int side = 0; side < 2; ++side) {
    const BodySide& a = side == 0 ? s.left : s.right;
    const BodySide& b = side == 0 ? t.left : t.right;
    const std::string x = side == 0 ? ".l" : ".r";
    add("clavicle" + x, a.clavicle, b.clavicle);
    add("upperarm" + x, a.upper_arm, b.upper_arm);
    add("forearm" + x, a.forearm, b.forearm);
    add("hand" + x, a.hand, b.hand);
    add("thigh" + x, a.thigh, b.thigh);
    add("calf" + x, a.calf, b.calf);
    add("foot" + x, a.foot, b.foot);
    add("toe" + x, a.toe, b.toe);
    const auto fa = fingers(source, a.hand), fb = fingers(target, b.hand);
    for (const auto& [role, j] : fa)
      if (const auto it = fb.find(role); it != fb.end()) add(role + x, j, it->second);
  }
  return m;
}

// 4. The file -------------------------------------------------------------------------

std::string joint_map_json(const JointMap& map, const Skeleton& source, const Skeleton& target) {
  nlohmann::ordered_json j;
  j["format"] = "saae-joint-map";
  j["version"] = 1;
  j["pairs"] = nlohmann::ordered_json::array();
  for (const auto& p : map.pairs) {
    nlohmann::ordered_json e;
    e["role"] = p.role;
    e["source"] = source.joints[p.source].name;
    e["target"] = target.joints[p.target].name;
    j["pairs"].push_back(e);
  }
  return j.dump(2) + "\n";
}

JointMap parse_joint_map(std::string_view text, const std::string& file, const Skeleton& source,
                         const Skeleton& target) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(file + ": not a joint map: " + e.what());
  }
  if (!j.is_object() || j.value("format", "") != "saae-joint-map" || !j.contains("pairs") ||
      !j["pairs"].is_array())
    throw Error(file +
                ": not a joint map: expected {\"format\": \"saae-joint-map\", \"pairs\": [...]}");
  JointMap m;
  std::set<int> driven;
  for (size_t i = 0; i < j["pairs"].size(); ++i) {
    const auto& e = j["pairs"][i];
    const std::string where = file + ": pair " + std::to_string(i + 1);
    if (!e.is_object() || !e.contains("source") || !e.contains("target") ||
        !e["source"].is_string() || !e["target"].is_string())
      throw Error(where + " needs a \"source\" and a \"target\" joint name");
    const std::string sn = e["source"], tn = e["target"];
    JointPair p;
    p.role = e.contains("role") && e["role"].is_string() ? e["role"].get<std::string>() : tn;
    p.source = source.find(sn);
    p.target = target.find(tn);
    if (p.source < 0) throw Error(where + ": the source skeleton has no joint '" + sn + "'");
    if (p.target < 0) throw Error(where + ": the target skeleton has no joint '" + tn + "'");
    if (!driven.insert(p.target).second)
      throw Error(where + ": target joint '" + tn + "' is already driven by another pair");
    m.pairs.push_back(p);
  }
  return m;
}

JointMap load_joint_map(const std::string& path, const Skeleton& source, const Skeleton& target) {
  return parse_joint_map(read_file(path), path, source, target);
}

void save_joint_map(const std::string& path, const JointMap& map, const Skeleton& source,
                    const Skeleton& target) {
  write_file_atomic(path, joint_map_json(map, source, target));
}

}  // namespace saae
