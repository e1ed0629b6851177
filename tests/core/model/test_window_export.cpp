// The windows file (core/model/window_export.h) holds exactly the windows,
// statistics, split and model-file metadata that saae train prepares from
// the same data, whether the dataset was in memory or streamed from a
// folder in chunks.
#include <catch2/catch.hpp>
#include <cstring>
#include <fstream>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/data/demo_corpus.h"
#include "core/model/training_data.h"
#include "core/model/window_export.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {

// Window i of a and b hold the same floats, labels and count.
void require_same_windows(const WindowSet& a, const WindowSet& b) {
  REQUIRE(a.count() == b.count());
  REQUIRE(a.T == b.T);
  REQUIRE(a.D == b.D);
  const std::size_t n = static_cast<std::size_t>(a.T) * a.D;
  for (int i = 0; i < a.count(); ++i) {
    INFO("window " << i);
    REQUIRE(std::memcmp(a.window(i), b.window(i), n * sizeof(float)) == 0);
    REQUIRE(a.activity[i] == b.activity[i]);
    REQUIRE(a.emotion[i] == b.emotion[i]);
  }
}

void require_matches_training_data(const WindowFile& w, const Dataset& d, int T, int stride,
                                   std::uint64_t seed) {
  const TrainingData td = make_training_data(d, T, stride, seed);
  // The statistics bit for bit: the same sums in the same order.
  REQUIRE(w.stats.mean == td.stats.mean);
  REQUIRE(w.stats.std == td.stats.std);
  require_same_windows(w.sets[0], td.train);
  require_same_windows(w.sets[1], td.val);
  require_same_windows(w.sets[2], make_window_set(d, td.stats, td.split.test, T, stride));
  const std::array<const std::vector<int>*, 3> parts{&td.split.train, &td.split.val,
                                                     &td.split.test};
  for (int s = 0; s < 3; ++s) {
    REQUIRE(w.clips[s].size() == parts[s]->size());
    for (std::size_t k = 0; k < parts[s]->size(); ++k)
      REQUIRE(w.clips[s][k] == d.clips[(*parts[s])[k]].name);
  }
  for (const auto& [key, value] : model_file_data_metadata(model_file_template(d, td.stats))) {
    INFO(key);
    REQUIRE(w.metadata.at(key) == value);
  }
  REQUIRE(w.metadata.at("window") == std::to_string(T));
  REQUIRE(w.metadata.at("stride") == std::to_string(stride));
}

// The demo corpus, one take of each pair (seed 3), as a folder of BVH files.
std::string save_one_take_corpus(const std::filesystem::path& dir) {
  DemoCorpusOptions demo;
  demo.seed = 3;
  demo.takes = 1;
  save_demo_corpus((dir / "corpus").string(), demo);
  return (dir / "corpus").string();
}

// Windows of T every 7 frames, split seed 5, read 4 clips at a time
// (several chunks, the last one short) and resampled to 24 fps on the way,
// as saae train --fps does.
WindowExportOptions chunked_at_24_fps(int T) {
  WindowExportOptions o;
  o.T = T;
  o.stride = 7;
  o.seed = 5;
  o.chunk_clips = 4;
  o.fps = 24;
  return o;
}

}  // namespace

TEST_CASE(
    "export-windows of the demo corpus holds saae train's windows, statistics, split and "
    "metadata") {
  const auto dir = test::scratch_dir("window_export_demo");
  const Dataset d = load_dataset_or_demo("demo");
  WindowExportOptions o;
  o.T = 16;
  o.chunk_clips = 5;
  const std::string path = (dir / "w.safetensors").string();
  const WindowExportSummary s = export_windows(d, path, o);
  CHECK(s.D == d.dim());
  CHECK(s.clips[0] + s.clips[1] + s.clips[2] == static_cast<int>(d.clips.size()));
  const WindowFile w = load_window_file(path);
  require_matches_training_data(w, d, 16, 4, 1);
  CHECK(s.windows[0] == w.sets[0].count());
}

TEST_CASE(
    "export-windows streams a folder in chunks to the same windows as the dataset loaded whole") {
  const auto dir = test::scratch_dir("window_export_folder");
  const std::string corpus = save_one_take_corpus(dir);
  const std::string path = (dir / "w.safetensors").string();
  export_windows(corpus, path, chunked_at_24_fps(20));
  DatasetOptions dopt;
  dopt.fps = 24;
  require_matches_training_data(load_window_file(path), load_dataset(corpus, dopt), 20, 7, 5);
}

TEST_CASE("a windows file with a flipped byte is refused, naming the file") {
  const auto dir = test::scratch_dir("window_export_damage");
  WindowExportOptions o;
  o.T = 16;
  const std::string path = (dir / "w.safetensors").string();
  export_windows(load_dataset_or_demo("demo"), path, o);
  std::string bytes = read_file(path);
  bytes[bytes.size() - 5] ^= 0x10;
  write_file_atomic(path, bytes);
  REQUIRE_THROWS_WITH(load_window_file(path),
                      Catch::Contains(path) && Catch::Contains("checksum mismatch"));
}

TEST_CASE("export-windows refuses windows longer than every training clip") {
  const auto dir = test::scratch_dir("window_export_short");
  WindowExportOptions o;
  o.T = 100000;
  const std::string path = (dir / "w.safetensors").string();
  REQUIRE_THROWS_WITH(export_windows(load_dataset_or_demo("demo"), path, o),
                      Catch::Contains("no training clip"));
  REQUIRE_FALSE(std::filesystem::exists(path));
}

TEST_CASE("export-windows holds a clip shorter than a window to one, as saae train does") {
  // The demo's clips last 3.5 to 4.5 s: at 24 fps windows of 100 frames
  // cut the longer ones and hold the shorter ones.
  const auto dir = test::scratch_dir("window_export_held");
  const std::string corpus = save_one_take_corpus(dir);
  DatasetOptions dopt;
  dopt.fps = 24;
  const Dataset d = load_dataset(corpus, dopt);
  int held = 0, whole = 0;
  for (const Clip& c : d.clips) (c.frames < 100 ? held : whole) += 1;
  REQUIRE(held > 3);
  REQUIRE(whole > 3);
  const WindowExportOptions o = chunked_at_24_fps(100);
  const std::string streamed = (dir / "streamed.safetensors").string();
  const std::string whole_path = (dir / "whole.safetensors").string();
  export_windows(corpus, streamed, o);
  export_windows(d, whole_path, o);
  for (const std::string& p : {streamed, whole_path}) {
    INFO(p);
    const WindowFile w = load_window_file(p);
    require_matches_training_data(w, d, 100, 7, 5);
    // Each held clip is stored once as itself and once as its window.
    const TrainingData td = make_training_data(d, 100, 7, 5);
    long rows = 0;
    for (int c : td.split.train) rows += d.clips[c].frames + (d.clips[c].frames < 100 ? 100 : 0);
    CHECK(w.sets[0].frame_count() == rows);
  }
}
