// The labels of one clip from the dataset folder it sits in (saae restyle's
// default for --from-activity / --from-emotion).
#include <catch2/catch.hpp>

#include "core/base/atomic_file.h"
#include "core/data/dataset.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {

const std::vector<std::string> kActivities = {"walk", "run", "raise-up-both-hands"};
const std::vector<std::string> kEmotions = {"happy", "sad", "active"};

std::string touch(const std::filesystem::path& p) {
  std::filesystem::create_directories(p.parent_path());
  write_file_atomic(p.string(), "not read");
  return p.string();
}

}  // namespace

TEST_CASE("clip labels come from a Bandai Namco file name", "[dataset][labels]") {
  const auto dir = test::scratch_dir("clip_labels_bandai");
  const auto l = infer_clip_labels(touch(dir / "data" / "dataset-2_raise-up-both-hands_active_001.bvh"),
                                   kActivities, kEmotions);
  REQUIRE(l);
  CHECK(l->activity == "raise-up-both-hands");
  CHECK(l->emotion == "active");
  CHECK_THAT(l->source, Catch::Contains("Bandai"));
  // A name of the pattern whose labels the model does not have gives none.
  CHECK_FALSE(infer_clip_labels(touch(dir / "data" / "dataset-1_dance_angry_003.bvh"), kActivities, kEmotions));
  CHECK_FALSE(infer_clip_labels(touch(dir / "data" / "dataset-1_walk.bvh"), kActivities, kEmotions));
}

TEST_CASE("clip labels come from ACTIVITY/EMOTION folders or a labels.csv that lists the clip",
          "[dataset][labels]") {
  const auto dir = test::scratch_dir("clip_labels_folders");
  const auto f = infer_clip_labels(touch(dir / "run" / "sad" / "take1.bvh"), kActivities, kEmotions);
  REQUIRE(f);
  CHECK(f->activity == "run");
  CHECK(f->emotion == "sad");

  // labels.csv one folder up lists clips/a.bvh; it wins over the folder names.
  const std::string a = touch(dir / "csv" / "walk" / "sad" / "a.bvh");
  touch(dir / "csv" / "walk" / "sad" / "b.bvh");
  write_file_atomic((dir / "csv" / "labels.csv").string(),
                    "file,activity,emotion\nwalk/sad/a.bvh,run,happy\n");
  const auto c = infer_clip_labels(a, kActivities, kEmotions);
  REQUIRE(c);
  CHECK(c->activity == "run");
  CHECK(c->emotion == "happy");
  CHECK_THAT(c->source, Catch::Contains("labels.csv"));
  // b.bvh is not listed: its folders speak for it.
  const auto b = infer_clip_labels((dir / "csv" / "walk" / "sad" / "b.bvh").string(), kActivities, kEmotions);
  REQUIRE(b);
  CHECK(b->activity == "walk");
  CHECK(b->emotion == "sad");

  // Nothing tells: no labels.
  CHECK_FALSE(infer_clip_labels(touch(dir / "misc" / "clip.bvh"), kActivities, kEmotions));
}
