// core/formats/bvh.cpp: the BVH reader (recursive descent over a whole-file buffer)
// and writer.
//
// Sections: 1. Cursor (line/column tracking and messages)
//           2. Hierarchy (recursive descent, caps checked before allocating)
//           3. Motion (line-based frame reading, numbers parsed in place by
//              fast_float straight from the file's buffer)
//           4. Writer
#include "core/formats/bvh.h"

#include <fast_float/fast_float.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/motion/kinematics.h"

namespace saae {

namespace {

// Limits checked before anything is allocated, so that a hostile or corrupt
// file cannot make the reader reserve gigabytes.
constexpr int kMaxJoints = 1024;
constexpr int kMaxChannelsPerJoint = 6;
constexpr std::int64_t kMaxFrames = 100'000'000;

// ---------------------------------------------------------------------------
// 1. Cursor
// ---------------------------------------------------------------------------

// A position in the text with its 1-based line and column. Line breaks are
// LF, CRLF or a lone CR, so files with mixed endings count lines as an editor
// would.
struct Cursor {
  const char* p;
  const char* end;
  const char* line_start;
  int line = 1;
  const std::string* name;

  int col() const { return static_cast<int>(p - line_start) + 1; }
  bool at_end() const { return p >= end; }

  [[noreturn]] void fail_at(int l, int c, const std::string& msg) const {
    throw Error(*name + ":" + std::to_string(l) + ":" + std::to_string(c) + ": " + msg);
  }
  [[noreturn]] void fail(const std::string& msg) const { fail_at(line, col(), msg); }
  std::string where(int l, int c) const {
    return *name + ":" + std::to_string(l) + ":" + std::to_string(c);
  }

  // Consumes one line break at p (LF, CRLF or CR) and starts a new line.
  void newline() {
    if (*p == '\r' && p + 1 < end && p[1] == '\n') ++p;
    ++p;
    ++line;
    line_start = p;
  }
  static bool is_break(char c) { return c == '\n' || c == '\r'; }
  static bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }

  void skip_space_and_breaks() {
    while (p < end) {
      if (is_blank(*p)) ++p;
      else if (is_break(*p)) newline();
      else break;
    }
  }
  void skip_blanks() {
    while (p < end && is_blank(*p)) ++p;
  }
  bool at_line_end() const { return p >= end || is_break(*p); }

  // The next whitespace-delimited token (empty at the end of the text).
  std::string_view token(int& l, int& c) {
    skip_space_and_breaks();
    l = line;
    c = col();
    const char* b = p;
    while (p < end && !is_blank(*p) && !is_break(*p)) ++p;
    return {b, static_cast<size_t>(p - b)};
  }
  std::string_view token() {
    int l, c;
    return token(l, c);
  }
  // The rest of the current line with surrounding blanks removed (joint
  // names may hold characters such as '.', ':', '#' and even spaces).
  std::string_view rest_of_line() {
    skip_blanks();
    const char* b = p;
    while (p < end && !is_break(*p)) ++p;
    const char* e = p;
    while (e > b && is_blank(e[-1])) --e;
    return {b, static_cast<size_t>(e - b)};
  }
};

std::string quoted(std::string_view s) {
  if (s.empty()) return "end of file";
  if (s.size() > 40) s = s.substr(0, 40);
  return "'" + std::string(s) + "'";
}

// Parses a whole token as a finite float; false if it is not one. fast_float
// rounds exactly as std::from_chars does (to nearest) and is several times
// faster than libstdc++'s, which the frame loop is bound by.
bool parse_float(std::string_view tok, float& out) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b < e && *b == '+') ++b;
  if (b >= e) return false;
  auto r = fast_float::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(out);
}

bool parse_int64(std::string_view tok, std::int64_t& out) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b < e && *b == '+') ++b;
  if (b >= e) return false;
  auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

bool parse_channel(std::string_view s, Channel& c) {
  static constexpr std::array<std::string_view, 6> names{"Xposition", "Yposition", "Zposition",
                                                         "Xrotation", "Yrotation", "Zrotation"};
  for (size_t i = 0; i < names.size(); ++i) {
    if (s == names[i]) {
      c = static_cast<Channel>(i);
      return true;
    }
  }
  return false;
}

// ---------------------------------------------------------------------------
// 2. Hierarchy
// ---------------------------------------------------------------------------

void expect(Cursor& cur, std::string_view want) {
  int l, c;
  std::string_view t = cur.token(l, c);
  if (t != want) cur.fail_at(l, c, "expected '" + std::string(want) + "' but found " + quoted(t));
}

Eigen::Vector3f read_vec3(Cursor& cur, const char* what) {
  Eigen::Vector3f v;
  for (int i = 0; i < 3; ++i) {
    int l, c;
    std::string_view t = cur.token(l, c);
    float x;
    if (!parse_float(t, x))
      cur.fail_at(l, c, std::string("expected a number in ") + what + " but found " + quoted(t));
    v[i] = x;
  }
  return v;
}

// JOINT/ROOT body after the name: '{' OFFSET, CHANNELS, children, '}'.
// Recursion depth is bounded by kMaxJoints since each level adds a joint.
void read_joint(Cursor& cur, Skeleton& sk, std::string_view name, int parent, int name_line,
                int name_col) {
  if (name.empty()) cur.fail_at(name_line, name_col, "joint has no name");
  if (sk.joint_count() >= kMaxJoints)
    cur.fail_at(name_line, name_col, "more than " + std::to_string(kMaxJoints) + " joints");
  const int self = sk.joint_count();
  sk.joints.push_back(Joint{});
  sk.joints[self].name = std::string(name);
  sk.joints[self].parent = parent;
  expect(cur, "{");
  bool have_offset = false, have_channels = false;
  for (;;) {
    int l, c;
    std::string_view t = cur.token(l, c);
    if (t == "}") break;
    if (t == "OFFSET") {
      if (have_offset) cur.fail_at(l, c, "second OFFSET in joint '" + std::string(name) + "'");
      sk.joints[self].offset = read_vec3(cur, "OFFSET");
      have_offset = true;
    } else if (t == "CHANNELS") {
      if (have_channels) cur.fail_at(l, c, "second CHANNELS in joint '" + std::string(name) + "'");
      have_channels = true;
      int nl, nc;
      std::string_view nt = cur.token(nl, nc);
      std::int64_t n;
      if (!parse_int64(nt, n)) cur.fail_at(nl, nc, "expected a channel count but found " + quoted(nt));
      if (n < 0 || n > kMaxChannelsPerJoint)
        cur.fail_at(nl, nc, "CHANNELS count " + std::to_string(n) + " is not between 0 and " +
                                std::to_string(kMaxChannelsPerJoint));
      // The channel names must sit on the CHANNELS line, so a count that is
      // larger than the names listed is caught here and not by swallowing
      // the next keyword.
      std::array<bool, 6> seen{};
      for (int i = 0; i < n; ++i) {
        cur.skip_blanks();
        if (cur.at_line_end())
          cur.fail("CHANNELS declares " + std::to_string(n) + " channels but lists " +
                   std::to_string(i));
        int cl, cc;
        std::string_view ct = cur.token(cl, cc);
        Channel ch;
        if (!parse_channel(ct, ch)) cur.fail_at(cl, cc, "unknown channel " + quoted(ct));
        if (seen[static_cast<int>(ch)]) cur.fail_at(cl, cc, "channel " + quoted(ct) + " listed twice");
        seen[static_cast<int>(ch)] = true;
        sk.joints[self].channels.push_back(ch);
      }
      cur.skip_blanks();
      if (!cur.at_line_end()) {
        std::string_view extra = cur.rest_of_line();
        Channel ch;
        if (parse_channel(extra.substr(0, extra.find_first_of(" \t")), ch))
          cur.fail("CHANNELS declares " + std::to_string(n) + " channels but lists more");
        cur.fail("unexpected " + quoted(extra) + " after CHANNELS");
      }
    } else if (t == "JOINT") {
      cur.skip_blanks();
      const int jl = cur.line, jc = cur.col();
      std::string_view child = cur.rest_of_line();
      read_joint(cur, sk, child, self, jl, jc);
    } else if (t == "End") {
      cur.rest_of_line();  // "Site", ignored
      expect(cur, "{");
      int ol, oc;
      std::string_view ot = cur.token(ol, oc);
      if (ot != "OFFSET") cur.fail_at(ol, oc, "expected 'OFFSET' in End Site but found " + quoted(ot));
      sk.joints[self].end_site = read_vec3(cur, "End Site OFFSET");
      sk.joints[self].has_end_site = true;
      expect(cur, "}");
    } else if (t.empty()) {
      cur.fail_at(l, c, "unexpected end of file inside joint '" + std::string(name) +
                            "': unbalanced braces");
    } else if (t == "MOTION") {
      cur.fail_at(l, c, "MOTION inside joint '" + std::string(name) + "': unbalanced braces");
    } else {
      cur.fail_at(l, c, "unexpected " + quoted(t) + " in joint '" + std::string(name) + "'");
    }
  }
  if (!have_offset) cur.fail_at(name_line, name_col, "joint '" + std::string(name) + "' has no OFFSET");
}

// How one joint's channels map into a frame line, precomputed once so the
// per-frame loop does no lookups.
struct JointPlan {
  int first = 0;                  // index of the joint's first channel in a frame
  std::array<int, 3> pos{-1, -1, -1};  // channel index of X/Y/Z position, -1 if absent
  std::array<int, 3> rot_axis{};  // rotation axes in the order they compose
  std::array<int, 3> rot_idx{-1, -1, -1};  // channel index per composed rotation, -1: angle 0
};

std::vector<JointPlan> make_plans(const Skeleton& sk) {
  std::vector<JointPlan> plans(sk.joints.size());
  int first = 0;
  for (size_t j = 0; j < sk.joints.size(); ++j) {
    JointPlan& pl = plans[j];
    pl.first = first;
    const auto& ch = sk.joints[j].channels;
    int nrot = 0;
    std::array<bool, 3> used{};
    for (size_t i = 0; i < ch.size(); ++i) {
      const int idx = first + static_cast<int>(i);
      if (is_position(ch[i])) {
        pl.pos[channel_axis(ch[i])] = idx;
      } else {
        pl.rot_axis[nrot] = channel_axis(ch[i]);
        pl.rot_idx[nrot] = idx;
        used[channel_axis(ch[i])] = true;
        ++nrot;
      }
    }
    // Joints with fewer than three rotation channels compose the listed
    // ones first; the missing axes carry a zero angle.
    for (int a = 0; a < 3 && nrot < 3; ++a)
      if (!used[a]) pl.rot_axis[nrot++] = a;
    first += static_cast<int>(ch.size());
  }
  return plans;
}

// Euler angles in degrees, intrinsic in the given axis order, as a unit
// quaternion. Same convention as euler_to_quat, computed with one sincos
// per axis because this runs for every joint of every frame.
Eigen::Quaternionf euler_fast(const float* deg, const std::array<int, 3>& order) {
  constexpr float k = static_cast<float>(M_PI / 360.0);  // degrees to half-angle radians
  Eigen::Quaternionf q = Eigen::Quaternionf::Identity();
  for (int i = 0; i < 3; ++i) {
    const float h = deg[i] * k;
    const float s = std::sin(h), c = std::cos(h);
    Eigen::Quaternionf r(c, 0, 0, 0);
    r.coeffs()[order[i]] = s;  // coeffs() is x, y, z, w
    q = q * r;
  }
  return q.normalized();
}

// The common form of a BVH number, [-]digits[.digits][e[+-]digits] with at
// most 15 significant digits and a power of ten within 10^-22..10^22,
// converted to the correctly rounded float, the one fast_float would give:
// the digits and the power are exact doubles, so one division or product
// gives the correctly rounded double (Clinger's fast path), and rounding
// that to float is correct too unless it lies exactly halfway between two
// floats (then a float midpoint would be nearer x than the double is, which
// only a tie allows). Returns the end of the number, or null for anything
// else (ties, floats out of the normal range, longer numbers), which the
// caller hands to fast_float.
const char* parse_plain_float(const char* p, const char* end, float& out) {
  static constexpr double kPow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                        1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                        1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const bool neg = p < end && *p == '-';
  if (neg) ++p;
  std::uint64_t w = 0;
  int digits = 0, decimals = 0;
  const char* q = p;
  for (; q < end && static_cast<unsigned>(*q - '0') < 10; ++q, ++digits)
    w = w * 10 + static_cast<unsigned>(*q - '0');
  const bool int_digits = digits > 0;
  if (q < end && *q == '.') {
    ++q;
    for (; q < end && static_cast<unsigned>(*q - '0') < 10; ++q, ++digits, ++decimals)
      w = w * 10 + static_cast<unsigned>(*q - '0');
    if (!int_digits && decimals == 0) return nullptr;
  } else if (!int_digits) {
    return nullptr;
  }
  if (digits > 15) return nullptr;  // w may not be exact, or may have wrapped
  int e10 = -decimals;
  if (q < end && (*q == 'e' || *q == 'E')) {
    ++q;
    const bool eneg = q < end && *q == '-';
    if (q < end && (*q == '-' || *q == '+')) ++q;
    int e = 0, edigits = 0;
    for (; q < end && static_cast<unsigned>(*q - '0') < 10 && edigits < 4; ++q, ++edigits)
      e = e * 10 + (*q - '0');
    if (edigits == 0 || (q < end && static_cast<unsigned>(*q - '0') < 10)) return nullptr;
    e10 += eneg ? -e : e;
  }
  if (e10 < -22 || e10 > 22) return nullptr;
  const double d =
      e10 < 0 ? static_cast<double>(w) / kPow10[-e10] : static_cast<double>(w) * kPow10[e10];
  if (d != 0 && !(d >= static_cast<double>(std::numeric_limits<float>::min()) &&
                  d <= static_cast<double>(std::numeric_limits<float>::max())))
    return nullptr;
  std::uint64_t bits;
  std::memcpy(&bits, &d, sizeof bits);
  if ((bits & ((1ull << 29) - 1)) == (1ull << 28)) return nullptr;  // halfway between two floats
  const float v = static_cast<float>(d);
  out = neg ? -v : v;
  return q;
}

// ---------------------------------------------------------------------------
// 3. Motion
// ---------------------------------------------------------------------------

// Skips blank lines; true if a line with content follows.
bool next_content_line(Cursor& cur) {
  for (;;) {
    cur.skip_blanks();
    if (cur.at_end()) return false;
    if (Cursor::is_break(*cur.p)) {
      cur.newline();
      continue;
    }
    return true;
  }
}

// True if nothing but whitespace follows the current line.
bool is_last_content_line(const Cursor& cur) {
  const char* q = cur.p;
  while (q < cur.end && !Cursor::is_break(*q)) ++q;
  while (q < cur.end && (Cursor::is_blank(*q) || Cursor::is_break(*q))) ++q;
  return q >= cur.end;
}

}  // namespace

BvhReadResult parse_bvh(std::string_view text, const std::string& name,
                        const BvhReadOptions& options) {
  Cursor cur{text.data(), text.data() + text.size(), text.data(), 1, &name};
  BvhReadResult result;
  Motion& m = result.motion;

  // Hierarchy.
  {
    int l, c;
    std::string_view t = cur.token(l, c);
    if (t != "HIERARCHY") cur.fail_at(l, c, "expected 'HIERARCHY' but found " + quoted(t));
    t = cur.token(l, c);
    if (t != "ROOT") cur.fail_at(l, c, "expected 'ROOT' but found " + quoted(t));
    cur.skip_blanks();
    const int rl = cur.line, rc = cur.col();
    read_joint(cur, m.skeleton, cur.rest_of_line(), -1, rl, rc);
    t = cur.token(l, c);
    if (t == "}") cur.fail_at(l, c, "unexpected '}' after the root joint: unbalanced braces");
    if (t == "ROOT") cur.fail_at(l, c, "a second ROOT is not supported");
    if (t != "MOTION") cur.fail_at(l, c, "expected 'MOTION' but found " + quoted(t));
  }

  // Header of the motion section.
  std::int64_t declared = 0;
  int frames_line = 0, frames_col = 0;
  {
    int l, c;
    std::string_view t = cur.token(l, c);
    if (t != "Frames:") cur.fail_at(l, c, "expected 'Frames:' but found " + quoted(t));
    t = cur.token(frames_line, frames_col);
    if (!parse_int64(t, declared))
      cur.fail_at(frames_line, frames_col, "expected a frame count but found " + quoted(t));
    if (declared < 0) cur.fail_at(frames_line, frames_col, "negative frame count " + std::string(t));
    if (declared > kMaxFrames)
      cur.fail_at(frames_line, frames_col, "absurd frame count " + std::string(t));
    expect(cur, "Frame");
    expect(cur, "Time:");
    t = cur.token(l, c);
    float ft;
    if (!parse_float(t, ft)) cur.fail_at(l, c, "expected a frame time but found " + quoted(t));
    if (!(ft > 0)) cur.fail_at(l, c, "frame time must be positive, found " + std::string(t));
    m.frame_time = ft;
    cur.skip_blanks();
    if (!cur.at_line_end()) cur.fail("unexpected " + quoted(cur.rest_of_line()) + " after Frame Time");
  }

  const Skeleton& sk = m.skeleton;
  const int J = sk.joint_count();
  const int C = sk.channel_count();
  if (C == 0 && declared > 0)
    cur.fail_at(frames_line, frames_col, "Frames: " + std::to_string(declared) +
                                             " but the hierarchy declares no channels");
  // Joints without channels cost memory per frame but no text, so the
  // frame count is also capped by the samples a Motion may hold.
  if (J > 0 && declared > kMaxMotionSamples / J)
    cur.fail_at(frames_line, frames_col,
                "Frames: " + std::to_string(declared) + " of " + std::to_string(J) +
                    " joints is more than the " + std::to_string(kMaxMotionSamples) +
                    " frame-joint samples a motion may hold");
  // Every value takes at least one character and one separator, so a frame
  // needs at least 2 * C bytes: check the count against the file before
  // allocating anything for it.
  const std::uint64_t remaining = static_cast<std::uint64_t>(cur.end - cur.p);
  const bool fits = static_cast<std::uint64_t>(declared) * static_cast<std::uint64_t>(C) * 2 <=
                    remaining + 1;
  if (!fits && !options.lenient)
    cur.fail_at(frames_line, frames_col,
                "Frames: " + std::to_string(declared) + " cannot fit in the " +
                    std::to_string(remaining) + " bytes that follow (" + std::to_string(C) +
                    " channels per frame)");
  const std::int64_t reserve =
      fits ? declared : static_cast<std::int64_t>(remaining / (2 * static_cast<std::uint64_t>(C)) + 1);
  m.rotations.reserve(static_cast<size_t>(reserve) * J);
  m.translations.reserve(static_cast<size_t>(reserve) * J);

  const std::vector<JointPlan> plans = make_plans(sk);
  std::vector<float> values(static_cast<size_t>(C));
  int complete = 0;
  if (!cur.at_end() && Cursor::is_break(*cur.p)) cur.newline();
  for (std::int64_t f = 0; f < declared; ++f) {
    if (!next_content_line(cur)) {
      const std::string msg = "Frames: declares " + std::to_string(declared) +
                              " frames but the file ends after " + std::to_string(complete);
      if (!options.lenient) cur.fail(msg);
      result.warnings.push_back(cur.where(cur.line, cur.col()) + ": " + msg +
                                "; kept the " + std::to_string(complete) + " complete frames");
      break;
    }
    const int line_no = cur.line;
    bool truncated = false;
    for (int i = 0; i < C; ++i) {
      cur.skip_blanks();
      if (cur.at_line_end()) {
        const std::string msg = "frame " + std::to_string(f + 1) + " has " + std::to_string(i) +
                                " values but the hierarchy declares " + std::to_string(C) +
                                " channels";
        // In lenient mode a short last line is a file cut off mid-frame;
        // a short line in the middle is a damaged file all the same.
        if (options.lenient && is_last_content_line(cur)) {
          result.warnings.push_back(cur.where(cur.line, cur.col()) + ": " + msg +
                                    " (truncated); kept the " + std::to_string(complete) +
                                    " complete frames of " + std::to_string(declared));
          truncated = true;
          break;
        }
        cur.fail(msg);
      }
      const char* b = cur.p;
      if (*b == '+') ++b;
      if (const char* e = parse_plain_float(b, cur.end, values[i]);
          e && (e == cur.end || Cursor::is_blank(*e) || Cursor::is_break(*e))) {
        cur.p = e;
        continue;
      }
      auto r = fast_float::from_chars(b, cur.end, values[i]);
      if (r.ec != std::errc() || (r.ptr < cur.end && !Cursor::is_blank(*r.ptr) &&
                                  !Cursor::is_break(*r.ptr))) {
        const char* e = cur.p;
        while (e < cur.end && !Cursor::is_blank(*e) && !Cursor::is_break(*e)) ++e;
        cur.fail("non-numeric value " +
                 quoted(std::string_view(cur.p, static_cast<size_t>(e - cur.p))) + " in frame " +
                 std::to_string(f + 1));
      }
      if (!std::isfinite(values[i])) cur.fail("non-finite value in frame " + std::to_string(f + 1));
      cur.p = r.ptr;
    }
    if (truncated) break;
    cur.skip_blanks();
    if (!cur.at_line_end())
      cur.fail("frame " + std::to_string(f + 1) + " (line " + std::to_string(line_no) +
               ") has more values than the " + std::to_string(C) + " channels declared");
    for (int j = 0; j < J; ++j) {
      const JointPlan& pl = plans[j];
      float deg[3];
      for (int k = 0; k < 3; ++k) deg[k] = pl.rot_idx[k] >= 0 ? values[pl.rot_idx[k]] : 0.0f;
      m.rotations.push_back(euler_fast(deg, pl.rot_axis));
      Eigen::Vector3f t = sk.joints[j].offset;
      for (int k = 0; k < 3; ++k)
        if (pl.pos[k] >= 0) t[k] = values[pl.pos[k]];
      m.translations.push_back(t);
    }
    ++complete;
  }
  m.frames = complete;

  // Lines beyond the declared count are ignored with a warning.
  if (complete == declared && next_content_line(cur)) {
    const int l = cur.line;
    int extra = 0;
    while (next_content_line(cur)) {
      ++extra;
      while (!cur.at_line_end()) ++cur.p;
    }
    result.warnings.push_back(cur.where(l, 1) + ": " + std::to_string(extra) +
                              " frame lines beyond Frames: " + std::to_string(declared) + " ignored");
  }
  return result;
}

BvhReadResult load_bvh(const std::string& path, const BvhReadOptions& options) {
  const std::string text = read_file(path);
  return parse_bvh(text, path, options);
}

// ---------------------------------------------------------------------------
// 4. Writer
// ---------------------------------------------------------------------------

namespace {

// Shortest text that reads back to the same float.
void append_float(std::string& out, float v) {
  if (v == 0) v = 0;  // no "-0"
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_vec3(std::string& out, const Eigen::Vector3f& v) {
  for (int i = 0; i < 3; ++i) {
    out += ' ';
    append_float(out, v[i]);
  }
}

bool translation_varies(const Motion& m, int j) {
  if (m.frames == 0) return false;
  const Eigen::Vector3f& t0 = m.translation(0, j);
  for (int f = 1; f < m.frames; ++f) {
    const Eigen::Vector3f d = m.translation(f, j) - t0;
    if (d.cwiseAbs().maxCoeff() > 1e-6f * (1.0f + t0.cwiseAbs().maxCoeff())) return true;
  }
  return false;
}

bool rotation_varies(const Motion& m, int j) {
  if (m.frames == 0) return false;
  const Eigen::Quaternionf q0 = m.rotation(0, j).normalized();
  for (int f = 1; f < m.frames; ++f)
    if ((q0.conjugate() * m.rotation(f, j).normalized()).vec().norm() > 1e-6f) return true;
  return false;
}

// The one joint whose varying translation the conventional layout can carry
// exactly on the root, or -1. That is the case when a chain of static joints
// (constant rotation and translation, one child each) starts at the root and
// ends at a joint that moves, as in every Bandai Namco clip, whose root
// `joint_Root` stands still while its only child `Hips` moves. Moving the
// whole chain with the joint then keeps the world position of the joint and
// of every joint below it; only the static chain above it, which has no bone
// of its own but the one to the joint, travels along.
// `chain_rotation` gets the constant rotation of the joint's parent in the
// world (the chain's rotations composed), which maps the joint's local
// motion to the root's frame.
int movable_through_static_chain(const Motion& m, Eigen::Quaternionf& chain_rotation) {
  // Without frames there is no motion to carry (and no frame 0 to read).
  if (m.frames <= 0) return -1;
  const Skeleton& sk = m.skeleton;
  const int J = sk.joint_count();
  std::vector<int> children(J, 0), only_child(J, -1);
  for (int j = 1; j < J; ++j) {
    const int p = sk.joints[j].parent;
    if (p < 0 || p >= J) return -1;
    ++children[p];
    only_child[p] = j;
  }
  chain_rotation = Eigen::Quaternionf::Identity();
  for (int a = 0; a < J;) {
    if (children[a] != 1 || rotation_varies(m, a) || translation_varies(m, a)) return -1;
    chain_rotation = (chain_rotation * m.rotation(0, a)).normalized();
    const int c = only_child[a];
    if (translation_varies(m, c)) return c;
    a = c;
  }
  return -1;
}

}  // namespace

BvhWriteResult write_bvh(const Motion& m, const BvhWriteOptions& options) {
  BvhWriteResult result;
  const Skeleton& sk = m.skeleton;
  const int J = sk.joint_count();
  if (J == 0) throw Error("write_bvh: the motion has no joints");
  const size_t n = static_cast<size_t>(std::max(m.frames, 0)) * J;
  if (m.frames < 0 || m.rotations.size() != n || m.translations.size() != n)
    throw Error("write_bvh: the motion's arrays do not match its " + std::to_string(m.frames) +
                " frames of " + std::to_string(J) + " joints");
  if (!(m.frame_time > 0)) throw Error("write_bvh: the frame time must be positive");
  // OFFSET per joint: the root's is zero because its position channels
  // carry the whole translation (readers that add channels to OFFSET and
  // readers that replace it then agree); other joints get their constant
  // translation.
  std::vector<Eigen::Vector3f> offsets(J);
  std::vector<char> positions(J, 0);  // joints written with position channels
  // A moving joint below a static chain from the root hands its motion to
  // the root's position channels: root(f) = root(0) + R_chain (t_j(f) - t_j(0)),
  // with t_j(0) as its OFFSET.
  Eigen::Quaternionf chain_rotation;
  const int carried =
      options.keep_varying_positions || sk.joints[0].parent >= 0 ? -1 : movable_through_static_chain(m, chain_rotation);
  // The root also moves, once, to stand under the carried joint on the first
  // frame (its height kept, the ground for such sources): carrying the
  // joint's displacement alone would leave the root wherever the source's
  // first frame had the joint relative to it, which for Bandai Namco is 4.6 m
  // behind the body, and a game engine or Blender would show a root bone
  // trailing metres behind the character. The joint's OFFSET takes the
  // opposite shift, so every joint from it down keeps its world position.
  Eigen::Vector3f root_shift = Eigen::Vector3f::Zero();
  if (carried >= 0) {
    std::vector<Eigen::Vector3f> first;
    forward_kinematics(m, 0, first);
    root_shift = first[carried] - m.translation(0, 0);
    root_shift.y() = 0;
  }
  std::vector<Eigen::Vector3f> root_positions(static_cast<size_t>(m.frames));
  for (int f = 0; f < m.frames; ++f) {
    root_positions[f] = m.translation(f, 0);
    if (carried >= 0)
      root_positions[f] +=
          chain_rotation * (m.translation(f, carried) - m.translation(0, carried)) + root_shift;
  }
  for (int j = 0; j < J; ++j) {
    if (sk.joints[j].parent < 0) {
      offsets[j] = Eigen::Vector3f::Zero();
      positions[j] = 1;
      continue;
    }
    offsets[j] = m.frames > 0 ? m.translation(0, j) : sk.joints[j].offset;
    if (j == carried) offsets[j] -= chain_rotation.conjugate() * root_shift;
    if (j == carried || !translation_varies(m, j)) continue;
    if (options.keep_varying_positions)
      positions[j] = 1;
    else
      result.warnings.push_back("joint '" + sk.joints[j].name +
                                "': its translation varies over frames; BVH export keeps position "
                                "channels on the root only, so its first frame's value is written as "
                                "OFFSET");
  }

  std::string& out = result.text;
  out.reserve(static_cast<size_t>(J) * 120 + static_cast<size_t>(m.frames) * (J * 3 + 3) * 10);
  out += "HIERARCHY\n";
  // Joints are depth-first with parents first, so the tree is written by
  // walking the array and closing braces whenever the next joint is not a
  // descendant of the open ones.
  std::vector<int> open;
  auto indent = [&](size_t depth) { out.append(depth * 2, ' '); };
  auto close_to = [&](int parent) {
    while (!open.empty() && open.back() != parent) {
      const int j = open.back();
      open.pop_back();
      if (sk.joints[j].has_end_site) {
        indent(open.size() + 1);
        out += "End Site\n";
        indent(open.size() + 1);
        out += "{\n";
        indent(open.size() + 2);
        out += "OFFSET";
        append_vec3(out, sk.joints[j].end_site);
        out += '\n';
        indent(open.size() + 1);
        out += "}\n";
      }
      indent(open.size());
      out += "}\n";
    }
  };
  for (int j = 0; j < J; ++j) {
    const Joint& jt = sk.joints[j];
    if (j > 0 && jt.parent < 0) throw Error("write_bvh: the skeleton has more than one root");
    if (jt.parent >= j) throw Error("write_bvh: joint '" + jt.name + "' comes before its parent");
    if (jt.name.empty() || jt.name.find_first_of("\r\n{}") != std::string::npos ||
        jt.name.front() == ' ' || jt.name.back() == ' ')
      throw Error("write_bvh: joint " + std::to_string(j) + " has a name BVH cannot hold: '" + jt.name + "'");
    close_to(jt.parent);
    indent(open.size());
    out += jt.parent < 0 ? "ROOT " : "JOINT ";
    out += jt.name;
    out += '\n';
    indent(open.size());
    out += "{\n";
    indent(open.size() + 1);
    out += "OFFSET";
    append_vec3(out, offsets[j]);
    out += '\n';
    indent(open.size() + 1);
    const std::string order = sk.rotation_order_name(j);
    if (positions[j]) out += "CHANNELS 6 Xposition Yposition Zposition";
    else out += "CHANNELS 3";
    for (char a : order) {
      out += ' ';
      out += a;
      out += "rotation";
    }
    out += '\n';
    open.push_back(j);
  }
  close_to(-1);

  out += "MOTION\nFrames: ";
  out += std::to_string(m.frames);
  out += "\nFrame Time: ";
  append_float(out, m.frame_time);
  out += '\n';
  std::vector<std::array<int, 3>> orders(J);
  for (int j = 0; j < J; ++j) orders[j] = sk.rotation_order(j);
  for (int f = 0; f < m.frames; ++f) {
    bool first = true;
    auto put = [&](float v) {
      if (!first) out += ' ';
      first = false;
      append_float(out, v);
    };
    for (int j = 0; j < J; ++j) {
      if (positions[j])
        for (int k = 0; k < 3; ++k) put(j == 0 ? root_positions[f][k] : m.translation(f, j)[k]);
      for (float v : quat_to_euler(m.rotation(f, j), orders[j])) put(v);
    }
    out += '\n';
  }
  return result;
}

std::vector<std::string> save_bvh(const std::string& path, const Motion& motion,
                                  const BvhWriteOptions& options) {
  BvhWriteResult r = write_bvh(motion, options);
  write_file_atomic(path, r.text);
  return std::move(r.warnings);
}

}  // namespace saae
