// Training windows are views into each clip's normalised frames, stored once.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/data/demo_corpus.h"
#include "core/model/training_data.h"

using namespace saae;

TEST_CASE("training windows are views of each clip's normalised frames, stored once", "[training_data]") {
  const Dataset d = make_demo_corpus({.takes = 1});
  std::vector<int> clips(d.clips.size());
  std::iota(clips.begin(), clips.end(), 0);
  const NormStats stats = compute_norm_stats(d, clips);
  const int T = 16, stride = 4;
  const WindowSet w = make_window_set(d, stats, clips, T, stride);
  const std::vector<Window> windows = make_windows(d, clips, T, stride);
  REQUIRE(w.count() == static_cast<int>(windows.size()));
  REQUIRE(w.count() > static_cast<int>(d.clips.size()));  // overlapping windows

  // Each frame once: the rows are the clips' frames, not windows * T.
  long frames = 0;
  for (const Clip& c : d.clips)
    if (c.frames >= T) frames += c.frames;
  CHECK(w.frame_count() == frames);
  CHECK(w.frame_count() < static_cast<long>(w.count()) * T);

  // Every window's view holds what fill_batch normalises from the dataset.
  std::vector<float> x(static_cast<std::size_t>(T) * d.dim());
  int act = -1, emo = -1;
  for (int i = 0; i < w.count(); ++i) {
    fill_batch(d, stats, std::span<const Window>(&windows[i], 1), x.data(), &act, &emo);
    const float* v = w.window(i);
    float worst = 0;
    for (std::size_t k = 0; k < x.size(); ++k) worst = std::max(worst, std::abs(v[k] - x[k]));
    INFO("window " << i);
    CHECK(worst <= 1e-6f);
    CHECK(w.activity[i] == act);
    CHECK(w.emotion[i] == emo);
  }
  // Consecutive windows of a clip overlap in memory by T - stride rows.
  CHECK(w.window(1) - w.window(0) == static_cast<std::ptrdiff_t>(stride) * d.dim());
}

TEST_CASE("a held window (a clip shorter than T) is stored as its own T rows", "[training_data]") {
  const Dataset d = make_demo_corpus({.takes = 1});
  std::vector<int> clips(d.clips.size());
  std::iota(clips.begin(), clips.end(), 0);
  const NormStats stats = compute_norm_stats(d, clips);
  // The demo's clips last 105 to 135 frames: windows of 120 hold the shorter ones.
  const int T = 120, stride = 5;
  const WindowSet w = make_window_set(d, stats, clips, T, stride);
  const std::vector<Window> windows = make_windows(d, clips, T, stride);
  REQUIRE(w.count() == static_cast<int>(windows.size()));
  long frames = 0;
  int held = 0;
  for (const Clip& c : d.clips) {
    if (c.frames >= T)
      frames += c.frames;
    else if (2 * c.frames >= T)
      frames += T, ++held;
  }
  REQUIRE(held > 3);
  REQUIRE(held < static_cast<int>(d.clips.size()) - 3);
  CHECK(w.frame_count() == frames);
  std::vector<float> x(static_cast<std::size_t>(T) * d.dim());
  for (int i = 0; i < w.count(); ++i) {
    fill_batch(d, stats, std::span<const Window>(&windows[i], 1), x.data(), nullptr, nullptr);
    float worst = 0;
    for (std::size_t k = 0; k < x.size(); ++k)
      worst = std::max(worst, std::abs(w.window(i)[k] - x[k]));
    INFO("window " << i << (held_window(d, windows[i]) ? " (held)" : ""));
    CHECK(worst <= 1e-6f);
  }
}
