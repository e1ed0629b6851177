#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <functional>
#include <set>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/data/dataset.h"
#include "core/data/demo_corpus.h"
#include "core/formats/bvh.h"
#include "core/motion/kinematics.h"
#include "core/motion/resample.h"
#include "tests/test_paths.h"

using namespace saae;
namespace fs = std::filesystem;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  write_file_atomic(p.string(), text);
}

// Six demo clips (one per activity, two emotions), small and quick to write.
std::vector<LabelledMotion> few_clips() {
  std::vector<LabelledMotion> out;
  for (LabelledMotion& m : demo_motions({.seed = 2, .takes = 1, .seconds = 1.0f}))
    if (m.emotion == 0 || m.emotion == 2) out.push_back(std::move(m));
  return out;
}

}  // namespace

TEST_CASE("Bandai Namco dataset-1 loads as 174 clips of 31914 frames with 16 activities and 15 styles",
          "[dataset][bandai]") {
  if (!test::have_bandai()) SAAE_SKIP("../shared/data/bandai-namco is absent");
  const Dataset d = load_dataset(test::bandai_dir(1).string());
  CHECK(d.layout == "bandai");
  CHECK(d.clips.size() == 174);
  CHECK(d.total_frames() == 31914);
  CHECK(d.joints() == 22);
  CHECK(d.dim() == 136);
  CHECK(d.skeleton().joints[d.rig.layout.trajectory_joint].name == "Hips");
  CHECK(d.activities.size() == 16);  // dance-long is listed in cfg but has no clip
  CHECK(d.emotions.size() == 15);
  CHECK(std::find(d.activities.begin(), d.activities.end(), "dance-long") == d.activities.end());
  CHECK(d.activities[0] == "walk");
  CHECK(d.emotions[0] == "normal");
  bool found = false;
  for (const Clip& c : d.clips)
    if (c.name == "dataset-1_walk_sad_001") {
      found = true;
      CHECK(d.activities[c.activity] == "walk");
      CHECK(d.emotions[c.emotion] == "sad");
      CHECK(c.frames == 347);
      CHECK(c.features.rows() == 347);
      CHECK(!c.motion.has_value());
    }
  CHECK(found);
}

TEST_CASE("labels.csv layout: the written demo corpus reloads with the same counts", "[dataset]") {
  const fs::path dir = test::scratch_dir("demo-corpus-csv");
  const int n = save_demo_corpus(dir.string(), {.seed = 4});
  const Dataset mem = make_demo_corpus({.seed = 4});
  const Dataset disk = load_dataset(dir.string());
  CHECK(n == 108);
  CHECK(disk.layout == "labels.csv");
  CHECK(disk.clips.size() == mem.clips.size());
  CHECK(disk.total_frames() == mem.total_frames());
  CHECK(disk.activities == mem.activities);
  CHECK(disk.emotions == mem.emotions);
  CHECK(label_table(disk) == label_table(mem));
  CHECK(disk.dim() == mem.dim());
  // The BVH text keeps enough digits that the features barely move.
  CHECK((disk.clips[7].features - mem.clips[7].features).cwiseAbs().maxCoeff() < 1e-2f);
}

TEST_CASE("folder layout ACTIVITY/EMOTION/*.bvh with sorted labels", "[dataset]") {
  const fs::path dir = test::scratch_dir("dataset-folders");
  const auto acts = demo_activities();
  const auto emos = demo_emotions();
  for (const LabelledMotion& m : few_clips()) {
    const fs::path folder = dir / acts[m.activity] / emos[m.emotion];
    fs::create_directories(folder);
    save_bvh((folder / "take1.bvh").string(), m.motion);
  }
  const Dataset d = load_dataset(dir.string());
  CHECK(d.layout == "folders");
  CHECK(d.clips.size() == 12);
  CHECK(d.activities == std::vector<std::string>{"bow", "jump", "lift", "run", "walk", "wave"});
  CHECK(d.emotions == std::vector<std::string>{"neutral", "sad"});
  CHECK(d.clips[0].name == "bow/neutral/take1");
  for (const auto& row : label_table(d)) CHECK(row == std::vector<int>{1, 1});
}

TEST_CASE("Bandai layout: JSON labels, prefixed cfg names, unused labels dropped", "[dataset]") {
  const fs::path dir = test::scratch_dir("dataset-bandai-like");
  write(dir / "cfg/content_label.txt", "dataset-9_walk\ndataset-9_unused\ndataset-9_bow\n");
  write(dir / "cfg/style_label.txt", "dataset-9_calm\r\ndataset-9_sad");  // CRLF, no final newline
  const auto clips = few_clips();
  int k = 0;
  for (const LabelledMotion& m : clips) {
    if (m.activity != 0 && m.activity != 4) continue;
    const std::string stem = "dataset-9_clip_" + std::to_string(++k);
    fs::create_directories(dir / "data");
    save_bvh((dir / "data" / (stem + ".bvh")).string(), m.motion);
    write(dir / "data" / (stem + ".json"),
          "{\"content\": " + std::to_string(m.activity == 0 ? 0 : 2) + ", \"style\": " +
              std::to_string(m.emotion == 0 ? 0 : 1) + "}");
  }
  for (const fs::path& p : {dir, dir / "data"}) {
    const Dataset d = load_dataset(p.string());
    CHECK(d.layout == "bandai");
    CHECK(d.clips.size() == 4);
    CHECK(d.activities == std::vector<std::string>{"walk", "bow"});
    CHECK(d.emotions == std::vector<std::string>{"calm", "sad"});
  }
  // A label index past the cfg list names the JSON file.
  write(dir / "data/dataset-9_clip_1.json", "{\"content\": 5, \"style\": 0}");
  const std::string e = error_of([&] { load_dataset(dir.string()); });
  CHECK_THAT(e, Catch::Contains("dataset-9_clip_1.json") && Catch::Contains("content"));
}

TEST_CASE("a folder of clips with different skeletons is refused, naming the file", "[dataset]") {
  const fs::path dir = test::scratch_dir("dataset-mixed");
  auto clips = few_clips();
  save_bvh((dir / "a.bvh").string(), clips[0].motion);
  Motion other = clips[1].motion;
  other.skeleton.joints[3].name = "Collar";
  save_bvh((dir / "b.bvh").string(), other);
  write(dir / "labels.csv", "file,activity,emotion\na.bvh,walk,calm\nb.bvh,walk,sad\n");
  const std::string e = error_of([&] { load_dataset(dir.string()); });
  CHECK_THAT(e, Catch::Contains("b.bvh") && Catch::Contains("skeleton differs") && Catch::Contains("Collar"));
}

TEST_CASE("labels.csv errors name the file and line", "[dataset]") {
  const fs::path dir = test::scratch_dir("dataset-csv-errors");
  save_bvh((dir / "a.bvh").string(), few_clips()[0].motion);
  const std::string csv = (dir / "labels.csv").string();
  auto load_error = [&](const std::string& text) {
    write(dir / "labels.csv", text);
    return error_of([&] { load_dataset(dir.string()); });
  };
  CHECK_THAT(load_error("path,label\na.bvh,walk\n"), Catch::Contains(csv + ":1:") && Catch::Contains("header"));
  CHECK_THAT(load_error("file,activity,emotion\na.bvh,walk\n"),
             Catch::Contains(csv + ":2:") && Catch::Contains("3 fields"));
  CHECK_THAT(load_error("file,activity,emotion\na.bvh,walk,calm\n\nmissing.bvh,walk,sad\n"),
             Catch::Contains(csv + ":4:") && Catch::Contains("missing.bvh"));
  CHECK_THAT(load_error("file,activity,emotion\na.bvh,walk,calm\na.bvh,run,calm\n"),
             Catch::Contains(csv + ":3:") && Catch::Contains("twice"));
  CHECK_THAT(load_error("file,activity,emotion\na.bvh,,calm\n"),
             Catch::Contains(csv + ":2:") && Catch::Contains("empty activity"));
  CHECK_THAT(load_error("file,activity,emotion\n"), Catch::Contains("no clips"));
  // Quoted fields may hold commas; a CRLF file with a BOM is fine.
  const Dataset d = [&] {
    write(dir / "labels.csv", "\xEF\xBB\xBF" "file,activity,emotion\r\na.bvh,\"walk, slowly\",calm\r\n");
    return load_dataset(dir.string());
  }();
  CHECK(d.activities == std::vector<std::string>{"walk, slowly"});
}

TEST_CASE("a folder that is no dataset gets an error saying what was expected", "[dataset]") {
  const fs::path dir = test::scratch_dir("dataset-empty");
  CHECK_THAT(error_of([&] { load_dataset(dir.string()); }), Catch::Contains("not a dataset"));
  CHECK_THAT(error_of([&] { load_dataset((dir / "nope").string()); }), Catch::Contains("not a folder"));
}

TEST_CASE("resampling at load brings every clip to one frame rate", "[dataset]") {
  const fs::path dir = test::scratch_dir("dataset-resample");
  auto clips = few_clips();
  save_bvh((dir / "a.bvh").string(), clips[0].motion);
  save_bvh((dir / "b.bvh").string(), resample(clips[1].motion, 60.0f));
  write(dir / "labels.csv", "file,activity,emotion\na.bvh,walk,calm\nb.bvh,walk,sad\n");
  const Dataset d = load_dataset(dir.string(), {.fps = 15.0f});
  for (const Clip& c : d.clips) CHECK(c.frame_time == Approx(1.0 / 15));
  CHECK(d.clips[0].frames == (clips[0].motion.frames + 1) / 2);
  CHECK(d.clips[1].frames == (clips[1].motion.frames + 1) / 2);
}

TEST_CASE("splits are by clip, deterministic, stratified by activity", "[dataset]") {
  const Dataset d = make_demo_corpus();
  const Split a = split_by_clip(d, 11);
  const Split b = split_by_clip(d, 11);
  const Split c = split_by_clip(d, 12);
  CHECK(a.train == b.train);
  CHECK(a.val == b.val);
  CHECK(a.test == b.test);
  CHECK(a.val != c.val);
  std::set<int> all;
  for (const auto* s : {&a.train, &a.val, &a.test}) all.insert(s->begin(), s->end());
  CHECK(all.size() == d.clips.size());  // each clip in exactly one split
  CHECK(a.train.size() + a.val.size() + a.test.size() == d.clips.size());
  CHECK(a.train.size() == Approx(0.8 * 108).margin(1));
  CHECK(a.val.size() == Approx(0.1 * 108).margin(1));
  CHECK(a.test.size() == Approx(0.1 * 108).margin(1));
  // 18 clips per activity: each activity reaches validation and test.
  for (const auto* s : {&a.val, &a.test}) {
    std::set<int> acts;
    for (int i : *s) acts.insert(d.clips[i].activity);
    CHECK(acts.size() == d.activities.size());
  }
  // Three clips and 0.8/0.1/0.1: each split still gets one.
  Dataset small = make_dataset(demo_motions({.takes = 1, .seconds = 0.5f}), demo_activities(), demo_emotions());
  small.clips.resize(3);
  const Split s = split_by_clip(small, 1);
  CHECK(s.train.size() == 1);
  CHECK(s.val.size() == 1);
  CHECK(s.test.size() == 1);
  CHECK_THROWS_AS(split_by_clip(d, 1, {0, 0, 0}), Error);
  CHECK_THROWS_AS(split_by_clip(d, 1, {-1, 1, 1}), Error);
}

TEST_CASE("normalisation statistics: mean and std over the given clips' frames", "[dataset]") {
  const Dataset d = make_demo_corpus({.takes = 1});
  const std::vector<int> clips{0, 5, 9};
  const NormStats s = compute_norm_stats(d, clips);
  REQUIRE(s.mean.size() == d.dim());
  // Direct computation for the hips' height.
  const int h = d.rig.layout.height_offset;
  double sum = 0, sq = 0;
  long n = 0;
  for (int c : clips)
    for (int f = 0; f < d.clips[c].frames; ++f, ++n) sum += d.clips[c].features(f, h);
  for (int c : clips)
    for (int f = 0; f < d.clips[c].frames; ++f) sq += std::pow(d.clips[c].features(f, h) - sum / n, 2);
  CHECK(s.mean[h] == Approx(sum / n).epsilon(1e-6));
  CHECK(s.std[h] == Approx(std::sqrt(sq / n)).epsilon(1e-5));
  // A feature that never changes gets the floor, not a zero std.
  Dataset flat = d;
  for (int c : clips) flat.clips[c].features.col(0).setConstant(0.5f);
  CHECK(compute_norm_stats(flat, clips).std[0] == NormStats::kMinStd);
  // Normalised training frames have mean 0 and std 1 in every varying feature.
  FeatureMatrix all(0, d.dim());
  for (int c : clips) {
    FeatureMatrix x = d.clips[c].features;
    normalise(x, s);
    FeatureMatrix grown(all.rows() + x.rows(), d.dim());
    grown << all, x;
    all = grown;
  }
  CHECK(all.col(h).mean() == Approx(0).margin(1e-4));
  CHECK(std::sqrt(all.col(h).array().square().mean()) == Approx(1).epsilon(1e-3));
  FeatureMatrix back = all.topRows(5);
  denormalise(back, s);
  CHECK((back - d.clips[0].features.topRows(5)).cwiseAbs().maxCoeff() < 1e-3f);
  CHECK_THROWS_AS(compute_norm_stats(d, std::vector<int>{}), Error);
}

TEST_CASE("windows are views into the clips and fill_batch normalises them", "[dataset]") {
  const Dataset d = make_demo_corpus({.takes = 1});
  const std::vector<int> clips{2, 3};
  const int T = 16, stride = 8;
  const std::vector<Window> w = make_windows(d, clips, T, stride);
  size_t expected = 0;
  for (int c : clips) expected += (d.clips[c].frames - T) / stride + 1;
  REQUIRE(w.size() == expected);
  CHECK(w[1].clip == 2);
  CHECK(w[1].start == 8);
  // A view, not a copy: the pointer is into the clip's own matrix.
  CHECK(window_data(d, w[1]) == d.clips[2].features.data() + 8 * d.dim());
  const ConstFeatureMap view = window_view(d, w[1]);
  CHECK(view.rows() == T);
  CHECK(view(3, 5) == d.clips[2].features(11, 5));

  const NormStats s = compute_norm_stats(d, clips);
  const std::vector<Window> batch{w[1], w.back()};
  std::vector<float> x(batch.size() * T * d.dim());
  std::vector<int> act(2), emo(2);
  fill_batch(d, s, batch, x.data(), act.data(), emo.data());
  const int D = d.dim();
  const Window& last = w.back();
  const int j = d.rig.layout.velocity_offset + 1;
  CHECK(x[(1 * T + 4) * D + j] ==
        Approx((d.clips[last.clip].features(last.start + 4, j) - s.mean[j]) / s.std[j]).epsilon(1e-6));
  CHECK(act[0] == d.clips[2].activity);
  CHECK(emo[1] == d.clips[last.clip].emotion);
  // Bad windows are refused before anything is written.
  std::vector<Window> bad{w[0], {2, d.clips[2].frames - 4, T}};
  std::fill(x.begin(), x.end(), 7.0f);
  CHECK_THROWS_AS(fill_batch(d, s, bad, x.data(), nullptr, nullptr), Error);
  CHECK(x[0] == 7.0f);
  std::vector<Window> mixed{w[0], {2, 0, T / 2}};
  CHECK_THROWS_AS(fill_batch(d, s, mixed, x.data(), nullptr, nullptr), Error);
  CHECK_THROWS_AS(make_windows(d, clips, 0, 1), Error);
  // Clips shorter than T give no windows.
  CHECK(make_windows(d, clips, 10000, 1).empty());
}

TEST_CASE("load_dataset_or_demo: \"demo\" names the built-in corpus", "[dataset]") {
  const Dataset d = load_dataset_or_demo("demo");
  CHECK(d.layout == "demo");
  CHECK(d.clips.size() == 108);
  const Dataset fast = load_dataset_or_demo("demo", {.fps = 15.0f});
  CHECK(fast.clips[0].frame_time == Approx(1.0 / 15));
  CHECK(fast.total_frames() < d.total_frames() / 2 + 108);
}

TEST_CASE("every Bandai Namco dataset-1 clip round-trips through its features", "[dataset][bandai]") {
  if (!test::have_bandai()) SAAE_SKIP("../shared/data/bandai-namco is absent");
  const Dataset d = load_dataset(test::bandai_dir(1).string(), {.keep_motions = true});
  const int tj = d.rig.layout.trajectory_joint;
  // Joints from the trajectory joint down; an ancestor (joint_Root) that
  // drifts in a few clips comes back at its first frame's place by design.
  std::vector<bool> below(d.joints(), false);
  for (int j = 0; j < d.joints(); ++j) {
    const int p = d.skeleton().joints[j].parent;
    below[j] = j == tj || (p >= 0 && below[p]);
  }
  float worst = 0;
  std::string worst_clip;
  for (int c = 0; c < static_cast<int>(d.clips.size()); ++c) {
    const Clip& clip = d.clips[c];
    const Motion back = features_to_motion(clip.features, clip_rig(d, c), clip.start);
    const auto a = world_positions(*clip.motion), b = world_positions(back);
    for (size_t i = 0; i < a.size(); ++i)
      if (below[i % d.joints()] && (a[i] - b[i]).norm() > worst) {
        worst = (a[i] - b[i]).norm();
        worst_clip = clip.name;
      }
  }
  INFO("largest joint error " << worst << " cm in " << worst_clip);
  CHECK(worst < 0.017f);  // 1e-4 of a 170 cm actor
}

TEST_CASE("a clip shorter than a window but at least half as long is held to one window",
          "[dataset]") {
  const Dataset d = make_demo_corpus({.takes = 1});
  const int c = 2, n = d.clips[c].frames;
  const std::vector<int> clips{c};
  // Windows of n + 11 frames: one, the clip after 5 frames of its first pose.
  const int T = n + 11;
  const std::vector<Window> w = make_windows(d, clips, T, 4);
  REQUIRE(w.size() == 1);
  CHECK(w[0].start == 0);
  CHECK(w[0].lead == 5);
  CHECK(held_window(d, w[0]));
  CHECK(make_windows(d, clips, T, 4, /*held=*/false).empty());
  // Half a window is the shortest clip held; a shorter one gives none.
  CHECK(make_windows(d, clips, 2 * n, 4).size() == 1);
  CHECK(make_windows(d, clips, 2 * n + 1, 4).empty());
  // Views are of whole windows only.
  CHECK_THROWS_WITH(window_view(d, w[0]), Catch::Contains("window_features"));

  const FeatureMatrix& x = d.clips[c].features;
  const FeatureMatrix h = window_features(d, w[0]);
  REQUIRE(h.rows() == T);
  const FeatureLayout& L = d.rig.layout;
  const std::vector<int> still{L.velocity_offset, L.velocity_offset + 1, L.yaw_velocity_offset};
  // The clip itself in the middle, every feature as it is.
  CHECK((h.middleRows(5, n) - x).cwiseAbs().maxCoeff() == 0.0f);
  // The held frames: the first and last poses, standing (no velocity).
  for (int f : {0, 4, n + 5, T - 1}) {
    INFO("frame " << f);
    const int src = f < 5 ? 0 : n - 1;
    for (int k = 0; k < d.dim(); ++k) {
      const bool velocity = std::find(still.begin(), still.end(), k) != still.end();
      CHECK(h(f, k) == (velocity ? 0.0f : x(src, k)));
    }
  }
  // The source clip's first frame moves: a held frame that kept its
  // velocity would differ.
  CHECK(x.row(0)(still).cwiseAbs().maxCoeff() > 0.0f);
  // fill_batch normalises that copy.
  const NormStats s = compute_norm_stats(d, clips);
  std::vector<float> b(static_cast<std::size_t>(T) * d.dim());
  fill_batch(d, s, w, b.data(), nullptr, nullptr);
  const int j = L.height_offset;
  CHECK(b[static_cast<std::size_t>(2) * d.dim() + j] ==
        Approx((x(0, j) - s.mean[j]) / s.std[j]).epsilon(1e-6));
  CHECK(b[static_cast<std::size_t>(2) * d.dim() + L.velocity_offset] ==
        Approx((0.0f - s.mean[L.velocity_offset]) / s.std[L.velocity_offset]).epsilon(1e-6));
  // A held window is checked as any other: a lead that pushes the clip past
  // the window's end is refused.
  std::vector<Window> bad{{c, 0, T, 12}};
  CHECK_THROWS_AS(fill_batch(d, s, bad, b.data(), nullptr, nullptr), Error);
  CHECK_THROWS_AS(window_features(d, {c, 3, T, 5}), Error);
}
