// core/data/dataset.h: labelled clips as features, cut into windows for training.
//
// A dataset is a folder of BVH clips that share one skeleton (same joint
// names and parents; bone lengths may differ), each labelled with an
// activity and an emotion (or style). Three folder layouts are recognised,
// tried in this order:
//   labels.csv   `file,activity,emotion` header, one row per clip, paths
//                relative to the folder;
//   Bandai Namco `data/*.bvh`, a JSON `{"content": i, "style": j}` beside
//                each, names in `cfg/content_label.txt` / `cfg/style_label.txt`
//                (the `dataset-K_` prefix stripped); DIR may be the dataset
//                folder or its `data/` folder;
//   folders      `ACTIVITY/EMOTION/*.bvh`.
// Label lists hold only the labels some clip uses, in the order of the cfg
// files (Bandai), of first use (labels.csv) or sorted (folders).
//
// Clips keep their features, not their Motion (unless asked): Bandai
// dataset-2 would otherwise hold every joint's quaternion twice over.
// Windows are (clip, start) pairs whose frames are a contiguous block of the
// clip's row-major feature matrix, or a short clip held to a window's length;
// the model reads them through fill_batch.
// Splits are by clip (here) or by take (core/data/split.h), never by window,
// so no frame of a validation or test clip is ever seen in training.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/data/features.h"

namespace saae {

struct Clip {
  std::string name;  // file stem (or the demo corpus's generated name)
  std::string path;  // the BVH file it came from; empty for the demo corpus
  int activity = 0;  // index into Dataset::activities
  int emotion = 0;   // index into Dataset::emotions
  int frames = 0;
  float frame_time = 1.0f / 30.0f;
  FeatureMatrix features;                     // (frames, D)
  TrajectoryStart start;                      // where the clip's trajectory begins
  std::vector<Eigen::Vector3f> translations;  // (J) this clip's constant local translations
  std::optional<Motion> motion;               // only with DatasetOptions::keep_motions
};

struct Dataset {
  std::string source;  // the folder, or "demo"
  std::string layout;  // "labels.csv", "bandai", "folders" or "demo"
  FeatureRig rig;      // skeleton, layout and translations of the first clip
  std::vector<std::string> activities;
  std::vector<std::string> emotions;
  std::vector<Clip> clips;

  const Skeleton& skeleton() const { return rig.skeleton; }
  const FeatureLayout& layout_of_features() const { return rig.layout; }
  int dim() const { return rig.layout.dim; }
  int joints() const { return rig.layout.joints; }
  long long total_frames() const;
};

struct DatasetOptions {
  // Resample every clip to this rate at load (frames per second); 0 keeps
  // each file's own rate.
  float fps = 0.0f;
  // Keep each clip's Motion beside its features (costs memory).
  bool keep_motions = false;
  // Threads used to read and convert clips; 0 lets OpenMP decide.
  int threads = 0;
};

// A clip's motion with its labels, before features are computed.
struct LabelledMotion {
  std::string name;
  std::string path;
  int activity = 0;
  int emotion = 0;
  Motion motion;
};

// One row of a labels.csv file, as written (paths not yet checked).
struct LabelsCsvRow {
  std::string file, activity, emotion;
  int line = 0;  // 1-based line in the file, for messages
};

// Parse the text of a labels.csv (header `file,activity,emotion`, any case,
// optional UTF-8 byte order mark, "quoted" fields, CRLF or LF). `name` is used
// in messages as `name:line: ...`. Throws saae::Error on a bad header, a row
// without exactly three non-empty fields, an unterminated quote, no rows, or
// a file larger than kMaxLabelsCsvBytes. Only the text is checked here: that
// the files exist is list_labels_csv's business, inside load_dataset.
inline constexpr std::size_t kMaxLabelsCsvBytes = 64u << 20;
std::vector<LabelsCsvRow> parse_labels_csv(std::string_view text, const std::string& name);

// Load a dataset folder in any of the three layouts. Throws saae::Error
// naming the folder, file (and line of labels.csv) on any problem, including
// a clip whose skeleton differs from the first clip's.
Dataset load_dataset(const std::string& dir, const DatasetOptions& options = {});

// "demo" names the built-in procedural corpus (core/data/demo_corpus.h, seed 1);
// anything else is a folder for load_dataset.
Dataset load_dataset_or_demo(const std::string& path_or_demo, const DatasetOptions& options = {});

// The height a clip stands at (standing_height, core/motion/foot_contacts.h),
// NaN for a skeleton without legs; and a dataset's floor from its clips'
// (FeatureRig::floor): the median of the finite ones, unset without any.
float clip_standing_height(const Motion& motion);
std::optional<float> dataset_floor(std::vector<float> standing);

// Turn motions into a dataset: checks that they share one skeleton, picks
// one trajectory joint for all clips (the joint whose translation varies in
// the most clips, the first on a tie; a clip's ancestors of it that move as
// well still place it correctly, but come back at their first frame's place
// from features_to_motion) and computes features, and the floor
// (dataset_floor). Motions are consumed. Label indices must be
// valid for the given lists; unused labels are dropped and indices remapped.
Dataset make_dataset(std::vector<LabelledMotion> motions, std::vector<std::string> activities,
                     std::vector<std::string> emotions, const DatasetOptions& options = {});

// The steps of make_dataset one clip at a time, for readers that see a
// dataset in parts (core/model/window_export.h streams one too large to
// hold): what make_dataset does to every clip is exactly these calls.
// Resamples to `fps` unless 0 or the clip is already at that rate (then it
// is kept bit for bit).
void resample_for_dataset(Motion& motion, float fps);

// The labels a dataset keeps: of `names`, those whose `used` flag is set, in
// their given order, appended to `kept`. Returns, for each given label, its
// index among the kept ones (-1 for an unused one), so that a clip's label
// can be renumbered; make_dataset and the windows export both call it.
std::vector<int> labels_in_use(const std::vector<std::string>& names, const std::vector<bool>& used,
                               std::vector<std::string>& kept);
// Throws saae::Error naming both clips if `other`'s skeleton differs from
// `first`'s (joint count, names, parents).
void check_same_skeleton(const LabelledMotion& first, const LabelledMotion& other);
// The trajectory joint of a dataset from varying_translations of each of
// its clips: the joint that moves in the most clips, the first on a tie.
int pick_trajectory_joint(const std::vector<std::vector<bool>>& varies, int joints);
// A clip's features with the dataset's trajectory joint and its (remapped)
// labels; the motion is moved into the clip when `keep_motion`, else freed.
Clip clip_from_motion(LabelledMotion& motion, int trajectory, int activity, int emotion,
                      bool keep_motion);

// The clips a dataset folder lists, with their labels, before any is read
// (the layouts and label orders described at the top). Throws saae::Error
// as load_dataset does.
struct DatasetListing {
  std::string layout;
  std::vector<std::string> activities, emotions;
  struct Entry {
    std::string path, name;
    int activity, emotion;
  };
  std::vector<Entry> entries;
};
DatasetListing list_dataset_folder(const std::string& dir);

// The labels of one BVH file from the dataset folder it sits in: a
// labels.csv beside it (or up to two folders above) that lists it, the
// Bandai Namco name dataset-K_CONTENT_STYLE_TAKE.bvh, or ACTIVITY/EMOTION
// parent folders, tried in that order. Only labels in the given lists (a
// model's) count; nullopt when no source gives them.
struct ClipLabels {
  std::string activity, emotion;
  std::string source;  // where they came from, for messages
};
std::optional<ClipLabels> infer_clip_labels(const std::string& bvh_path,
                                            const std::vector<std::string>& activities,
                                            const std::vector<std::string>& emotions);

// The rig that rebuilds clip `clip` with its own bone lengths.
FeatureRig clip_rig(const Dataset& dataset, int clip);

// Number of clips per (activity, emotion): table[a][e].
std::vector<std::vector<int>> label_table(const Dataset& dataset);

// ---- splits -------------------------------------------------------------

struct SplitFractions {
  double train = 0.8, val = 0.1, test = 0.1;
};

struct Split {
  std::vector<int> train, val, test;  // clip indices, ascending
};

// Deterministic split of the clips from a seed. Clips are grouped by
// activity, shuffled within each group, and dealt out in turn to the split
// that is furthest below its share, so that every activity is spread over
// the splits. A split with a non-zero fraction gets at least one clip when
// there are enough clips. Throws saae::Error on negative or all-zero fractions.
Split split_by_clip(const Dataset& dataset, std::uint64_t seed,
                    const SplitFractions& fractions = {});

// ---- normalisation ------------------------------------------------------

struct NormStats {
  Eigen::VectorXf mean;  // (D)
  Eigen::VectorXf std;   // (D), floored at kMinStd
  static constexpr float kMinStd = 1e-4f;
};

// Per-feature mean and standard deviation over every frame of the given
// clips (accumulated in double). Throws saae::Error if they hold no frame.
NormStats compute_norm_stats(const Dataset& dataset, std::span<const int> clips);

// In place: row = (row - mean) / std, and back.
void normalise(FeatureMatrix& features, const NormStats& stats);
void denormalise(FeatureMatrix& features, const NormStats& stats);

// ---- windows ------------------------------------------------------------

// Frames start .. start+frames-1 of clip `clip`; or, for a held window, the
// whole of a clip shorter than the window (start 0) after `lead` frames of
// its first pose, then its last pose until the window ends.
struct Window {
  int clip = 0;
  int start = 0;
  int frames = 0;  // T
  int lead = 0;    // held window: frames of the first pose before the clip's first frame
};
// True for a held window: one with a lead, or longer than its clip from `start` on.
bool held_window(const Dataset& dataset, const Window& window);

// Every window of T frames with the given stride in each listed clip
// (starts 0, stride, 2*stride, ... while start + T <= frames). A clip
// shorter than T but at least T/2 long gives one held window, the clip in
// its middle. Without them, the activities made of short takes are learned
// and judged from their longest takes alone: Bandai dataset-2's raise-ups
// last 40 to 150 frames at 30 fps, and every raise-up take of its active and
// normal styles is shorter than 64 frames. `held` false leaves them out (the
// windows of before). Shorter clips give none. Throws saae::Error if T or
// stride is not positive.
std::vector<Window> make_windows(const Dataset& dataset, std::span<const int> clips, int T,
                                 int stride, bool held = true);

// A view of a window's (T, D) features: no copy.
using ConstFeatureMap = Eigen::Map<const FeatureMatrix>;
// Throws saae::Error if the window does not lie inside its clip, or is held
// (window_features copies those).
ConstFeatureMap window_view(const Dataset& dataset, const Window& window);
// The window's first float; frames * D floats follow contiguously.
const float* window_data(const Dataset& dataset, const Window& window);
// A copy of the window's (T, D) features. The held frames of a held window
// repeat the first or last pose with the trajectory's velocities (ground
// and yaw) at zero: the body stands where the take begins and ends.
FeatureMatrix window_features(const Dataset& dataset, const Window& window);
// A clip's features held to `frames` frames: `lead` frames of its first pose,
// the clip, then its last pose, velocities zero on held frames (`layout`'s
// trajectory block, when its dimension is the clip's). A clip normalised
// with `normalised` gets the velocities' zero in that normalisation. Throws
// saae::Error if the clip does not fit.
FeatureMatrix held_frames(const FeatureMatrix& clip, int frames, int lead,
                          const FeatureLayout& layout, const NormStats* normalised = nullptr);

// Fill a batch for the model: x is (B, T, D) row-major with B =
// windows.size() and T their common length, each window normalised with
// `stats`; activity and emotion are (B) label indices (either may be null).
// Throws saae::Error if the windows differ in length or one runs past its
// clip's end, before writing anything.
void fill_batch(const Dataset& dataset, const NormStats& stats, std::span<const Window> windows,
                float* x, int* activity, int* emotion);

}  // namespace saae
