// core/data/dataset.cpp: motions -> dataset, splits, statistics, windows and
// batches of core/data/dataset.h (reading folders is core/data/dataset_load.cpp).
//
// Sections:
//   1. motions -> dataset (skeleton check, trajectory joint, features)
//   2. splits, normalisation, windows, batches
#include "core/data/dataset.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "core/base/error.h"
#include "core/base/parallel_for.h"
#include "core/base/random.h"
#include "core/motion/foot_contacts.h"
#include "core/motion/resample.h"

namespace saae {

namespace {

// ---- 1. motions -> dataset ------------------------------------------------

std::string clip_where(const LabelledMotion& m) { return m.path.empty() ? m.name : m.path; }

}  // namespace

long long Dataset::total_frames() const {
  long long n = 0;
  for (const Clip& c : clips) n += c.frames;
  return n;
}

void check_same_skeleton(const LabelledMotion& first, const LabelledMotion& other) {
  const Skeleton& a = first.motion.skeleton;
  const Skeleton& b = other.motion.skeleton;
  const std::string prefix = clip_where(other) + ": skeleton differs from " + clip_where(first) + ": ";
  if (a.joint_count() != b.joint_count())
    throw Error(prefix + std::to_string(b.joint_count()) + " joints instead of " + std::to_string(a.joint_count()));
  for (int j = 0; j < a.joint_count(); ++j) {
    if (a.joints[j].name != b.joints[j].name)
      throw Error(prefix + "joint " + std::to_string(j) + " is '" + b.joints[j].name + "', expected '" +
                  a.joints[j].name + "'");
    if (a.joints[j].parent != b.joints[j].parent) {
      auto parent_name = [](const Skeleton& s, int p) { return p < 0 ? std::string("(none)") : s.joints[p].name; };
      throw Error(prefix + "joint '" + b.joints[j].name + "' has parent '" + parent_name(b, b.joints[j].parent) +
                  "', expected '" + parent_name(a, a.joints[j].parent) + "'");
    }
  }
}

std::vector<int> labels_in_use(const std::vector<std::string>& names, const std::vector<bool>& used,
                               std::vector<std::string>& kept) {
  std::vector<int> index(names.size(), -1);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (i < used.size() && used[i]) {
      index[i] = static_cast<int>(kept.size());
      kept.push_back(names[i]);
    }
  return index;
}

void resample_for_dataset(Motion& m, float fps) {
  // Clips already at the target rate are kept bit for bit.
  if (fps > 0.0f && std::abs(m.frame_time * fps - 1.0f) > 1e-5f) m = resample(m, fps);
}

int pick_trajectory_joint(const std::vector<std::vector<bool>>& varies, int joints) {
  int trajectory = 0, best = 0;
  for (int j = 0; j < joints; ++j) {
    int count = 0;
    for (const auto& v : varies) count += v[j] ? 1 : 0;
    if (count > best) {
      best = count;
      trajectory = j;
    }
  }
  return trajectory;
}

Clip clip_from_motion(LabelledMotion& m, int trajectory, int activity, int emotion, bool keep_motion) {
  Clip c;
  c.name = m.name;
  c.path = m.path;
  c.activity = activity;
  c.emotion = emotion;
  c.frames = m.motion.frames;
  c.frame_time = m.motion.frame_time;
  c.features = motion_to_features(m.motion, trajectory);
  c.start = trajectory_start(m.motion, trajectory);
  c.translations = make_feature_rig(m.motion, trajectory).translations;
  if (keep_motion) c.motion = std::move(m.motion);
  m.motion = Motion{};  // release the quaternions as soon as possible
  return c;
}

float clip_standing_height(const Motion& motion) {
  return standing_height(motion).value_or(std::numeric_limits<float>::quiet_NaN());
}

std::optional<float> dataset_floor(std::vector<float> standing) {
  std::erase_if(standing, [](float g) { return !std::isfinite(g); });
  if (standing.empty()) return std::nullopt;
  const auto mid = standing.begin() + static_cast<std::ptrdiff_t>(standing.size() / 2);
  std::nth_element(standing.begin(), mid, standing.end());
  return *mid;
}

Dataset make_dataset(std::vector<LabelledMotion> motions, std::vector<std::string> activities,
                     std::vector<std::string> emotions, const DatasetOptions& options) {
  if (motions.empty()) throw Error("a dataset needs at least one clip");
  const int n = static_cast<int>(motions.size());
  if (options.fps < 0.0f || !std::isfinite(options.fps))
    throw Error("the frame rate to resample to must be positive (got " + std::to_string(options.fps) + ")");
  if (options.fps > 0.0f)
    parallel_for(n, options.threads, [&](int i) { resample_for_dataset(motions[i].motion, options.fps); });
  for (const LabelledMotion& m : motions) {
    check_same_skeleton(motions[0], m);
    if (m.activity < 0 || m.activity >= static_cast<int>(activities.size()) || m.emotion < 0 ||
        m.emotion >= static_cast<int>(emotions.size()))
      throw Error(clip_where(m) + ": label index out of range");
    if (m.motion.frames < 1) throw Error(clip_where(m) + ": no frames");
  }

  // One trajectory joint for all clips, so that every clip's features mean
  // the same thing: the joint whose translation varies in the most clips,
  // the first such joint on a tie. Bandai's joint_Root drifts with the hips
  // in a handful of clips, but only the Hips move in all of them.
  const int J = motions[0].motion.joint_count();
  std::vector<std::vector<bool>> varies(n);
  parallel_for(n, options.threads, [&](int i) { varies[i] = varying_translations(motions[i].motion); });
  const int trajectory = pick_trajectory_joint(varies, J);

  std::vector<bool> act_used(activities.size(), false), emo_used(emotions.size(), false);
  for (const LabelledMotion& m : motions) act_used[m.activity] = emo_used[m.emotion] = true;
  Dataset d;
  const std::vector<int> act_map = labels_in_use(activities, act_used, d.activities);
  const std::vector<int> emo_map = labels_in_use(emotions, emo_used, d.emotions);

  d.rig = make_feature_rig(motions[0].motion, trajectory);
  // The floor: the height each clip stands at (standing_height), the
  // median over the clips, so that a few takes recorded off the floor do
  // not move it.
  std::vector<float> standing(n);
  parallel_for(n, options.threads,
               [&](int i) { standing[i] = clip_standing_height(motions[i].motion); });
  d.rig.floor = dataset_floor(std::move(standing));
  d.clips.resize(n);
  parallel_for(n, options.threads, [&](int i) {
    LabelledMotion& m = motions[i];
    d.clips[i] = clip_from_motion(m, trajectory, act_map[m.activity], emo_map[m.emotion], options.keep_motions);
  });
  return d;
}

FeatureRig clip_rig(const Dataset& dataset, int clip) {
  if (clip < 0 || clip >= static_cast<int>(dataset.clips.size()))
    throw Error("clip " + std::to_string(clip) + " is not in the dataset (" + std::to_string(dataset.clips.size()) +
                " clips)");
  FeatureRig rig = dataset.rig;
  const Clip& c = dataset.clips[clip];
  rig.translations = c.translations;
  rig.frame_time = c.frame_time;
  for (int j = 0; j < rig.skeleton.joint_count(); ++j)
    if (j != rig.layout.trajectory_joint) rig.skeleton.joints[j].offset = c.translations[j];
  return rig;
}

std::vector<std::vector<int>> label_table(const Dataset& dataset) {
  std::vector<std::vector<int>> t(dataset.activities.size(), std::vector<int>(dataset.emotions.size(), 0));
  for (const Clip& c : dataset.clips) ++t[c.activity][c.emotion];
  return t;
}

// ---- 2. splits, normalisation, windows, batches ---------------------------

Split split_by_clip(const Dataset& dataset, std::uint64_t seed, const SplitFractions& fr) {
  const std::array<double, 3> share{fr.train, fr.val, fr.test};
  double total = 0;
  for (double s : share) {
    if (!(s >= 0.0)) throw Error("split fractions must not be negative");
    total += s;
  }
  if (!(total > 0.0)) throw Error("split fractions must not all be zero");
  std::mt19937_64 g(seed);
  // Clips grouped by activity, shuffled within each group; the groups
  // themselves in a shuffled order so that no activity always comes first.
  std::vector<std::vector<int>> groups(dataset.activities.size());
  for (int i = 0; i < static_cast<int>(dataset.clips.size()); ++i) groups[dataset.clips[i].activity].push_back(i);
  std::vector<int> order(groups.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  shuffle_portable(order, g);
  std::array<std::vector<int>, 3> out;
  std::array<double, 3> count{0, 0, 0};
  double dealt = 0;
  for (int gi : order) {
    shuffle_portable(groups[gi], g);
    for (int clip : groups[gi]) {
      dealt += 1;
      int best = 0;
      double best_deficit = -1e300;
      for (int s = 0; s < 3; ++s) {
        if (share[s] <= 0) continue;
        const double deficit = dealt * share[s] / total - count[s];
        if (deficit > best_deficit + 1e-12) {
          best_deficit = deficit;
          best = s;
        }
      }
      out[best].push_back(clip);
      count[best] += 1;
    }
  }
  // Small datasets: give every split that asked for clips at least one,
  // taken from the largest split, while that one keeps at least one.
  for (int s = 0; s < 3; ++s) {
    if (share[s] <= 0 || !out[s].empty()) continue;
    int largest = 0;
    for (int k = 1; k < 3; ++k)
      if (out[k].size() > out[largest].size()) largest = k;
    if (out[largest].size() < 2) continue;
    out[s].push_back(out[largest].back());
    out[largest].pop_back();
  }
  for (auto& v : out) std::sort(v.begin(), v.end());
  return {std::move(out[0]), std::move(out[1]), std::move(out[2])};
}

NormStats compute_norm_stats(const Dataset& dataset, std::span<const int> clips) {
  const int D = dataset.dim();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(D), sq = Eigen::VectorXd::Zero(D);
  long long n = 0;
  // Two passes (mean, then squared deviations) in double: a single-pass
  // sum of squares would cancel catastrophically for features with a large
  // mean and a small spread, such as the height of the hips.
  for (int c : clips) {
    const FeatureMatrix& X = dataset.clips.at(c).features;
    sum += X.cast<double>().colwise().sum().transpose();
    n += X.rows();
  }
  if (n == 0) throw Error("normalisation statistics need at least one frame");
  const Eigen::VectorXd mean = sum / static_cast<double>(n);
  for (int c : clips) {
    const FeatureMatrix& X = dataset.clips[c].features;
    sq += (X.cast<double>().rowwise() - mean.transpose()).array().square().colwise().sum().matrix().transpose();
  }
  NormStats s;
  s.mean = mean.cast<float>();
  s.std = (sq / static_cast<double>(n)).cwiseSqrt().cwiseMax(static_cast<double>(NormStats::kMinStd)).cast<float>();
  return s;
}

void normalise(FeatureMatrix& features, const NormStats& stats) {
  if (features.cols() != stats.mean.size()) throw Error("normalise: feature dimension does not match the statistics");
  features = ((features.rowwise() - stats.mean.transpose()).array().rowwise() / stats.std.transpose().array()).matrix();
}

void denormalise(FeatureMatrix& features, const NormStats& stats) {
  if (features.cols() != stats.mean.size())
    throw Error("denormalise: feature dimension does not match the statistics");
  features = ((features.array().rowwise() * stats.std.transpose().array()).matrix().rowwise() + stats.mean.transpose());
}

std::vector<Window> make_windows(const Dataset& dataset, std::span<const int> clips, int T,
                                 int stride, bool held) {
  if (T <= 0 || stride <= 0)
    throw Error("windows need a positive length and stride (got " + std::to_string(T) + " and " +
                std::to_string(stride) + ")");
  std::vector<Window> out;
  for (int c : clips) {
    const int frames = dataset.clips.at(c).frames;
    for (int s = 0; s + T <= frames; s += stride) out.push_back({c, s, T, 0});
    if (held && frames < T && 2 * frames >= T) out.push_back({c, 0, T, (T - frames) / 2});
  }
  return out;
}

bool held_window(const Dataset& dataset, const Window& w) {
  return w.lead > 0 || (w.clip >= 0 && w.clip < static_cast<int>(dataset.clips.size()) &&
                        w.start + w.frames > dataset.clips[w.clip].frames);
}

namespace {
// Inside its clip, or a held window: the whole clip after `lead` held frames.
void check_window(const Dataset& dataset, const Window& w) {
  const bool known = w.clip >= 0 && w.clip < static_cast<int>(dataset.clips.size()) && w.frames > 0;
  const int n = known ? dataset.clips[w.clip].frames : 0;
  const bool inside = w.lead == 0 && w.start >= 0 && w.start + w.frames <= n;
  const bool held = w.start == 0 && w.lead >= 0 && n > 0 && w.lead + n <= w.frames;
  if (!known || !(inside || held))
    throw Error("window (clip " + std::to_string(w.clip) + ", frames " + std::to_string(w.start) +
                ".." + std::to_string(w.start + w.frames - 1) + ", lead " + std::to_string(w.lead) +
                ") is outside the dataset");
}
}  // namespace

const float* window_data(const Dataset& dataset, const Window& window) {
  check_window(dataset, window);
  if (held_window(dataset, window))
    throw Error(
        "window (clip " + std::to_string(window.clip) +
        ") holds a clip shorter than itself: it has no view, only a copy (window_features)");
  return dataset.clips[window.clip].features.data() + static_cast<size_t>(window.start) * dataset.dim();
}

ConstFeatureMap window_view(const Dataset& dataset, const Window& window) {
  return ConstFeatureMap(window_data(dataset, window), window.frames, dataset.dim());
}

FeatureMatrix held_frames(const FeatureMatrix& clip, int frames, int lead,
                          const FeatureLayout& layout, const NormStats* normalised) {
  if (clip.rows() < 1 || lead < 0 || lead + clip.rows() > frames)
    throw Error("held_frames: a clip of " + std::to_string(clip.rows()) + " frames after " +
                std::to_string(lead) + " held ones does not fit " + std::to_string(frames) +
                " frames");
  const int n = static_cast<int>(clip.rows());
  const bool trajectory = layout.dim == clip.cols();
  FeatureMatrix out(frames, clip.cols());
  for (int f = 0; f < frames; ++f) {
    const int at = f - lead;
    out.row(f) = clip.row(std::clamp(at, 0, n - 1));
    if (trajectory && (at < 0 || at >= n))
      for (int d : {layout.velocity_offset, layout.velocity_offset + 1, layout.yaw_velocity_offset})
        out(f, d) = normalised ? -normalised->mean[d] / normalised->std[d] : 0.0f;
  }
  return out;
}

FeatureMatrix window_features(const Dataset& dataset, const Window& w) {
  check_window(dataset, w);
  const Clip& c = dataset.clips[w.clip];
  if (!held_window(dataset, w)) return c.features.middleRows(w.start, w.frames);
  return held_frames(c.features, w.frames, w.lead, dataset.rig.layout);
}

void fill_batch(const Dataset& dataset, const NormStats& stats, std::span<const Window> windows, float* x,
                int* activity, int* emotion) {
  if (windows.empty()) return;
  const int D = dataset.dim();
  if (stats.mean.size() != D || stats.std.size() != D)
    throw Error("fill_batch: statistics of dimension " + std::to_string(stats.mean.size()) + " for features of " +
                std::to_string(D));
  const int T = windows[0].frames;
  for (const Window& w : windows) {
    check_window(dataset, w);
    if (w.frames != T) throw Error("fill_batch: windows of different lengths in one batch");
  }
  const Eigen::RowVectorXf mean = stats.mean.transpose();
  const Eigen::RowVectorXf sd = stats.std.transpose();
  for (size_t b = 0; b < windows.size(); ++b) {
    const Window& w = windows[b];
    Eigen::Map<FeatureMatrix> out(x + b * static_cast<size_t>(T) * D, T, D);
    // A held window is a copy; any other is read in place.
    const auto normalised = [&](const auto& src) {
      out = ((src.rowwise() - mean).array().rowwise() / sd.array()).matrix();
    };
    if (held_window(dataset, w))
      normalised(window_features(dataset, w));
    else
      normalised(window_view(dataset, w));
    if (activity) activity[b] = dataset.clips[w.clip].activity;
    if (emotion) emotion[b] = dataset.clips[w.clip].emotion;
  }
}

}  // namespace saae
