// core/model/window_export.h: the training windows of a dataset as one
// safetensors file, for trainers outside the studio (pytorch/train.py).
//
// A windows file holds everything `saae train` prepares before its first
// step, so that another trainer writes no feature code of its own:
//
//   tensors  norm.mean, norm.std (D) F32     z-scoring of the training clips' features
//            S.frames (F_S, D) F32            normalised frames of every clip of split S,
//                                             clip after clip in the split's order; a clip
//                                             shorter than T held to a window (make_windows)
//                                             is followed by that window's T rows
//            S.start (N_S) I64                window i is rows start[i] .. start[i]+T-1 of S.frames
//            S.activity, S.emotion (N_S) I32  the labels of window i (indices into the names)
//            S.clip (N_S) I32                 the clip of window i (index into split's names)
//   for S in train, val, test (a split may hold no windows: shapes (0, D) and (0)).
//   metadata format = "saae-windows", format_version, window (T), stride, fps, seed,
//            D, source, split (JSON {"train": [clip names], "val": [...], "test": [...]}),
//            activities, emotions, skeleton, frame_time, feature_layout (exactly the
//            strings a model file of this data carries: copy them into it),
//            saae.checksum (as core/base/safetensors.h describes, with each
//            tensor's own dtype in the canonical text).
// The windows, split and statistics are those `saae train` makes from the
// same data, window, stride, fps and seed (core/model/training_data.h).
//
// Streaming: a folder is read in chunks of clips, twice (once for the frame
// counts, the skeleton check and the trajectory joint, once for the
// features), and the normalisation is done in place in the file being
// written, so memory holds one chunk of clips however large the dataset.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/data/dataset.h"
#include "core/model/trainer.h"

namespace saae {

inline constexpr int kWindowFileVersion = 1;

struct WindowExportOptions {
  int T = 64;
  int stride = 0;  // 0: T/4, as saae train
  float fps = 0;   // resample clips to this rate (0: keep)
  std::uint64_t seed = 1;
  int threads = 0;                                   // clips read in parallel (0: OpenMP's default)
  int chunk_clips = 64;                              // clips held in memory at once
  std::function<void(const std::string&)> progress;  // one line per stage (may be empty)
};

struct WindowExportSummary {
  int D = 0;
  std::array<int, 3> clips{};  // train, val, test
  std::array<std::int64_t, 3> windows{};
  std::array<std::int64_t, 3> frames{};
  std::uint64_t bytes = 0;  // size of the file written
};

// `data` is a dataset folder or "demo"; writes `path` atomically. Throws
// saae::Error naming the file at fault.
WindowExportSummary export_windows(const std::string& data, const std::string& path,
                                   const WindowExportOptions& options);
// The same from a dataset already in memory (the demo corpus, tests).
WindowExportSummary export_windows(const Dataset& dataset, const std::string& path,
                                   const WindowExportOptions& options);

// A windows file read whole (for files that fit in memory: tests, checks),
// validated and its checksum verified; throws saae::Error naming the path.
struct WindowFile {
  std::map<std::string, std::string> metadata;
  NormStats stats;
  std::array<WindowSet, 3> sets;                  // train, val, test
  std::array<std::vector<std::string>, 3> clips;  // the split's clip names
  std::array<std::vector<int>, 3> window_clip;    // S.clip
};
WindowFile load_window_file(const std::string& path);

}  // namespace saae
