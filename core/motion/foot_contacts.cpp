#include "core/motion/foot_contacts.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "core/motion/kinematics.h"

namespace saae {

namespace {

bool has_any(const std::string& n, std::initializer_list<const char*> words) {
  for (const char* w : words)
    if (n.find(w) != std::string::npos) return true;
  return false;
}

bool toe_name(const std::string& n) {
  return has_any(n, {"Toe", "toe"});
}
bool ankle_name(const std::string& n) {
  return has_any(n, {"Foot", "foot", "Ankle", "ankle"});
}

bool is_leaf(const Skeleton& s, int j) {
  for (const Joint& c : s.joints)
    if (c.parent == j) return false;
  return true;
}

float horizontal_speed(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float fps) {
  return std::hypot(b.x() - a.x(), b.z() - a.z()) * fps;
}

// Keeps the runs of `on` that survive gap filling and the minimum length,
// and rewrites `on` to match them.
std::vector<ContactRun> clean_runs(std::vector<bool>& on, int max_gap, int min_length) {
  std::vector<ContactRun> runs;
  const int n = static_cast<int>(on.size());
  for (int f = 0; f < n;) {
    if (!on[f]) {
      ++f;
      continue;
    }
    int last = f;
    while (last + 1 < n && on[last + 1]) ++last;
    // A gap this short is jitter inside one plant: merge it into the previous run.
    if (!runs.empty() && f - runs.back().last - 1 <= max_gap)
      runs.back().last = last;
    else
      runs.push_back({f, last});
    f = last + 1;
  }
  std::erase_if(runs, [&](const ContactRun& r) { return r.length() < min_length; });
  std::fill(on.begin(), on.end(), false);
  for (const ContactRun& r : runs) std::fill(on.begin() + r.first, on.begin() + r.last + 1, true);
  return runs;
}

}  // namespace

std::vector<int> foot_joints(const Skeleton& skeleton) {
  std::vector<int> feet;
  // Prefer the ends of named foot chains (toes over ankles).
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const std::string& n = skeleton.joints[j].name;
    if ((toe_name(n) || ankle_name(n)) && is_leaf(skeleton, j)) feet.push_back(j);
  }
  if (!feet.empty()) return feet;
  for (int j = 0; j < skeleton.joint_count(); ++j)
    if (ankle_name(skeleton.joints[j].name)) feet.push_back(j);
  if (!feet.empty()) return feet;
  // No names to go by: the two leaves lowest in the rest pose.
  Motion rest = make_rest_motion(skeleton, 1, 1.0f);
  std::vector<Eigen::Vector3f> pos;
  forward_kinematics(rest, 0, pos);
  std::vector<int> leaves;
  for (int j = 0; j < skeleton.joint_count(); ++j)
    if (is_leaf(skeleton, j)) leaves.push_back(j);
  std::sort(leaves.begin(), leaves.end(), [&](int a, int b) { return pos[a].y() < pos[b].y(); });
  leaves.resize(std::min<size_t>(2, leaves.size()));
  return leaves;
}

std::vector<Leg> find_legs(const Skeleton& skeleton) {
  std::vector<Leg> legs;
  const auto parent = [&](int j) { return j < 0 ? -1 : skeleton.joints[j].parent; };
  for (int end : foot_joints(skeleton)) {
    const std::string& n = skeleton.joints[end].name;
    Leg leg;
    leg.toe = end;
    if (ankle_name(n) && !toe_name(n) && !has_any(n, {"End", "end"})) {
      leg.ankle = end;
    } else {
      for (int j = parent(end); j >= 0 && leg.ankle < 0; j = parent(j)) {
        const std::string& pn = skeleton.joints[j].name;
        if (ankle_name(pn) && !toe_name(pn)) leg.ankle = j;
      }
      if (leg.ankle < 0) leg.ankle = parent(end);
    }
    leg.knee = parent(leg.ankle);
    leg.hip = parent(leg.knee);
    // A hip at the root would turn the whole body with the leg.
    if (leg.ankle < 0 || leg.knee < 0 || leg.hip < 0 || parent(leg.hip) < 0) continue;
    const bool taken =
        std::any_of(legs.begin(), legs.end(), [&](const Leg& l) { return l.ankle == leg.ankle; });
    if (!taken) legs.push_back(leg);
  }
  return legs;
}

std::vector<float> lowest_within(const std::vector<float>& values, int half_window) {
  const int n = static_cast<int>(values.size()), h = std::max(0, half_window);
  std::vector<float> out(values.size());
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - h), b = std::min(n - 1, f + h);
    out[f] = *std::min_element(values.begin() + a, values.begin() + b + 1);
  }
  return out;
}

float leg_length(const Skeleton& skeleton) {
  const std::vector<Leg> legs = find_legs(skeleton);
  if (legs.empty()) return 0.5f * rest_height(skeleton);
  float sum = 0;
  for (const Leg& leg : legs)
    sum += skeleton.joints[leg.knee].offset.norm() + skeleton.joints[leg.ankle].offset.norm();
  return sum / float(legs.size());
}

namespace {

// Each sample is summed in double and written back as float.
double widen(float v) {
  return v;
}
Eigen::Vector3d widen(const Eigen::Vector3f& v) {
  return v.cast<double>();
}
void narrow(double v, float& out) {
  out = static_cast<float>(v);
}
void narrow(const Eigen::Vector3d& v, Eigen::Vector3f& out) {
  out = v.cast<float>();
}

// The Gaussian low-pass of smooth_track and smooth_values.
template <class Value>
std::vector<Value> gaussian_low_pass(const std::vector<Value>& track, float fps,
                                     float sigma_seconds) {
  using Wide = decltype(widen(Value{}));
  const double sigma = double(sigma_seconds) * double(fps > 0 ? fps : 30.0f);  // in frames
  const int n = static_cast<int>(track.size());
  if (!(sigma >= 1.0 / 3.0) || n == 0) return track;
  const int reach = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> kernel(size_t(reach) + 1);
  for (int k = 0; k <= reach; ++k) kernel[k] = std::exp(-0.5 * k * k / (sigma * sigma));
  std::vector<Value> out(track.size());
  // Past an end the track is continued by its point reflection about the
  // end frame, which keeps a straight line straight: a foot still moving at
  // the clip's last frame is not pulled back towards where it was.
  const auto sample = [&](int g) -> Wide {
    if (g < 0) return 2.0 * widen(track[0]) - widen(track[std::min(n - 1, -g)]);
    if (g >= n) return 2.0 * widen(track[n - 1]) - widen(track[std::max(0, 2 * (n - 1) - g)]);
    return widen(track[g]);
  };
  for (int f = 0; f < n; ++f) {
    // A true zero to start from, not 0 * a sample: a NaN in the clip's first
    // frame would otherwise spoil every frame.
    Wide sum{};
    if constexpr (!std::is_arithmetic_v<Wide>) sum.setZero();
    double weight = 0;
    for (int g = f - reach; g <= f + reach; ++g) {
      const double w = kernel[size_t(std::abs(g - f))];
      sum += w * sample(g);
      weight += w;
    }
    narrow(Wide(sum / weight), out[f]);
  }
  return out;
}

}  // namespace

std::vector<Eigen::Vector3f> smooth_track(const std::vector<Eigen::Vector3f>& track, float fps,
                                          float sigma_seconds) {
  return gaussian_low_pass(track, fps, sigma_seconds);
}

std::vector<float> smooth_values(const std::vector<float>& values, float fps, float sigma_seconds) {
  return gaussian_low_pass(values, fps, sigma_seconds);
}

float rest_height(const Skeleton& skeleton) {
  if (skeleton.joint_count() == 0) return 0.0f;
  Eigen::Vector3f lo, hi;
  motion_bounds(make_rest_motion(skeleton, 1, 1.0f), lo, hi);
  return hi.y() - lo.y();
}

ContactThresholds contact_thresholds(const ContactOptions& options, const Skeleton& skeleton) {
  // Defaults are fractions of the leg, so they hold in any unit and body size.
  const float leg = std::max(1e-6f, leg_length(skeleton));
  ContactThresholds out;
  out.height = options.height > 0 ? options.height : 0.04f * leg;
  out.speed = options.speed > 0 ? options.speed : 1.0f * leg;
  return out;
}

FootContacts find_contacts(const Motion& motion, const std::vector<int>& feet,
                           const ContactOptions& options) {
  FootContacts out;
  out.feet = feet;
  const int F = motion.frames;
  const int J = motion.joint_count();
  const std::vector<Eigen::Vector3f> p = world_positions(motion);
  const auto at = [&](int f, int j) -> const Eigen::Vector3f& { return p[size_t(f) * J + j]; };

  const float fps = motion.fps() > 0 ? motion.fps() : 30.0f;
  for (int j : feet) {
    std::vector<Eigen::Vector3f> track(F);
    for (int f = 0; f < F; ++f) track[f] = at(f, j);
    out.smooth.push_back(smooth_track(track, fps, options.smooth_seconds));
  }

  if (options.ground) {
    out.ground = *options.ground;
  } else {
    float ground = std::numeric_limits<float>::max();
    for (const std::vector<Eigen::Vector3f>& track : out.smooth)
      for (const Eigen::Vector3f& q : track) ground = std::min(ground, q.y());
    out.ground = F > 0 && !feet.empty() ? ground : 0.0f;
  }

  const ContactThresholds enter = contact_thresholds(options, motion.skeleton);
  const float enter_h = enter.height, enter_v = enter.speed;
  const float factor = std::max(1.0f, options.exit_factor);
  const float exit_h = enter_h * factor, exit_v = enter_v * factor;
  const int min_length = std::max(1, static_cast<int>(std::lround(options.min_seconds * fps)));
  const int max_gap = std::max(0, static_cast<int>(std::lround(options.max_gap_seconds * fps)));

  for (const std::vector<Eigen::Vector3f>& track : out.smooth) {
    std::vector<bool> on(F, false);
    bool in = false;
    for (int f = 0; f < F; ++f) {
      float v = F > 1 ? std::numeric_limits<float>::max() : 0.0f;  // one frame: height alone
      if (f > 0) v = std::min(v, horizontal_speed(track[f - 1], track[f], fps));
      if (f + 1 < F) v = std::min(v, horizontal_speed(track[f], track[f + 1], fps));
      const float h = track[f].y() - out.ground;
      in = in ? (h <= exit_h && v <= exit_v) : (h < enter_h && v < enter_v);
      on[f] = in;
    }
    // A foot that slows to a stop on the ground stood there from the frame
    // it reached the ground, however fast it was still sliding: the speed
    // tells a stance from a swing skimming the floor, but a foot lands at
    // rest, so every low frame before a stance is part of it. (Not after: a
    // foot lifting off moves while it is still low, as real feet do.)
    const auto low = [&](int f) { return track[f].y() - out.ground < enter_h; };
    for (int f = F - 2; f >= 0; --f)
      if (on[f + 1] && !on[f] && low(f)) on[f] = true;
    out.runs.push_back(clean_runs(on, max_gap, min_length));
    out.in_contact.push_back(std::move(on));
  }
  return out;
}

std::optional<float> standing_height(const Motion& motion) {
  const std::vector<Leg> legs = find_legs(motion.skeleton);
  if (legs.empty() || motion.frames < 1) return std::nullopt;
  std::vector<int> toes;
  for (const Leg& leg : legs) toes.push_back(leg.toe);
  const FootContacts c = find_contacts(motion, toes);
  std::vector<float> lowest(static_cast<std::size_t>(motion.frames),
                            std::numeric_limits<float>::max());
  for (const auto& track : c.smooth)
    for (int f = 0; f < motion.frames; ++f) lowest[f] = std::min(lowest[f], track[f].y());
  const std::size_t k = lowest.size() / 4;
  std::nth_element(lowest.begin(), lowest.begin() + static_cast<std::ptrdiff_t>(k), lowest.end());
  return lowest[k];
}

}  // namespace saae
