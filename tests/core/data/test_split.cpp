// Tests of the splits of core/data/split.h: by take (whole take numbers on
// one side) and by clip (as it always was).
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <functional>
#include <set>

#include "core/base/error.h"
#include "core/data/demo_corpus.h"
#include "core/data/split.h"
#include "core/model/training_data.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// The demo corpus with ten takes of every label pair, a second long: 360
// clips named ACTIVITY_EMOTION_TAKE, like Bandai's dataset-2.
Dataset ten_takes() {
  return make_demo_corpus({.takes = 10, .seconds = 1.0f});
}

std::set<int> take_set(const Dataset& d, const std::vector<int>& clips) {
  const std::vector<int> t = takes_of(d, clips);
  return {t.begin(), t.end()};
}

}  // namespace

TEST_CASE("a clip's take number is the number its name ends in", "[split]") {
  CHECK(take_number("dataset-2_walk_active_007") == 7);
  CHECK(take_number("walk_happy_3") == 3);
  CHECK(take_number("sub/take12") == 12);
  CHECK(take_number("010") == 10);
  CHECK_FALSE(take_number("walk_happy"));
  CHECK_FALSE(take_number(""));
  CHECK_FALSE(take_number("clip_1234567890"));  // ten digits: no take number
  CHECK(parse_split_by("take") == SplitBy::take);
  CHECK(split_by_name(parse_split_by("clip")) == "clip");
  CHECK_THROWS_AS(parse_split_by("window"), Error);
}

TEST_CASE("a split by take puts every clip of a take number on one side", "[split]") {
  const Dataset d = ten_takes();
  REQUIRE(d.clips.size() == 360);
  const Split s = split_by_take(d, 1);
  // Each clip once.
  std::set<int> all;
  for (const auto* side : {&s.train, &s.val, &s.test}) all.insert(side->begin(), side->end());
  CHECK(all.size() == d.clips.size());
  CHECK(s.train.size() + s.val.size() + s.test.size() == d.clips.size());
  // No take number on two sides, and 8/1/1 of the ten.
  const std::set<int> train = take_set(d, s.train), val = take_set(d, s.val),
                      test = take_set(d, s.test);
  CHECK(train.size() == 8);
  CHECK(val.size() == 1);
  CHECK(test.size() == 1);
  for (int t : val) CHECK_FALSE(train.count(t));
  for (int t : test) CHECK_FALSE(train.count(t));
  for (int t : test) CHECK_FALSE(val.count(t));
  // Every clip of a held-out take number is held out: 36 label pairs each.
  CHECK(s.val.size() == 36);
  CHECK(s.test.size() == 36);
}

TEST_CASE("a split by take is deterministic with its seed and moves with it", "[split]") {
  const Dataset d = ten_takes();
  const Split a = split_by_take(d, 5), b = split_by_take(d, 5);
  CHECK(a.train == b.train);
  CHECK(a.val == b.val);
  CHECK(a.test == b.test);
  // Over a few seeds the held-out take numbers are not always the same.
  std::set<std::vector<int>> tests;
  for (std::uint64_t seed = 1; seed <= 6; ++seed)
    tests.insert(takes_of(d, split_by_take(d, seed).test));
  CHECK(tests.size() > 1);
  // make_split and the training split pick it by name.
  CHECK(make_split(d, SplitBy::take, 5).test == a.test);
  CHECK(training_split(d, 5, SplitBy::take).val == a.val);
  CHECK(make_split(d, SplitBy::clip, 5).test == split_by_clip(d, 5).test);
}

TEST_CASE("a split by take names what it lacks: take numbers, or enough of them", "[split]") {
  // Three take numbers: one each.
  const Dataset three = make_demo_corpus({.takes = 3, .seconds = 1.0f});
  const Split s = split_by_take(three, 2);
  CHECK(take_set(three, s.train).size() == 1);
  CHECK(take_set(three, s.val).size() == 1);
  CHECK(take_set(three, s.test).size() == 1);
  // Two are not enough for training, validation and test.
  const Dataset two = make_demo_corpus({.takes = 2, .seconds = 1.0f});
  const std::string few = error_of([&] { split_by_take(two, 1); });
  CHECK(few.find("at least 3 take numbers") != std::string::npos);
  CHECK(few.find("1 (36 clips), 2 (36 clips)") != std::string::npos);
  CHECK(few.find("split it by clip") != std::string::npos);
  // ...but they are for training and test alone.
  const Split no_val = split_by_take(two, 1, {0.5, 0, 0.5});
  CHECK(no_val.val.empty());
  CHECK(no_val.train.size() == 36);
  // A clip without a number at the end of its name.
  Dataset named = three;
  named.source = "my-corpus";
  named.clips[4].name = "walk_happy_final";
  const std::string none = error_of([&] { split_by_take(named, 1); });
  CHECK(none.find("my-corpus") != std::string::npos);
  CHECK(none.find("'walk_happy_final' has none") != std::string::npos);
  CHECK_THROWS_AS(split_by_take(three, 1, {0, 0, 0}), Error);
}

TEST_CASE("the split by clip is the one of before, and stays training's default", "[split]") {
  // The validation and test clips of the demo corpus at seeds 1 and 7,
  // as the split by clip dealt them before the split by take existed.
  const Dataset d = make_demo_corpus();
  const Split one = split_by_clip(d, 1);
  CHECK(one.val == std::vector<int>{12, 16, 18, 23, 45, 53, 56, 57, 89, 99, 104});
  CHECK(one.test == std::vector<int>{8, 9, 30, 32, 48, 49, 58, 73, 83, 95, 98});
  const Split seven = split_by_clip(d, 7);
  CHECK(seven.val == std::vector<int>{10, 13, 18, 19, 52, 60, 68, 73, 76, 98, 101});
  CHECK(seven.test == std::vector<int>{2, 14, 31, 43, 53, 54, 58, 79, 87, 90, 103});
  // Training cuts its windows from that split unless told otherwise.
  const TrainingData td = make_training_data(d, 64, 16, 1);
  CHECK(td.split.train == one.train);
  CHECK(td.split.val == one.val);
  CHECK(td.train.count() == static_cast<int>(make_windows(d, one.train, 64, 16).size()));
  const TrainingData by_take = make_training_data(d, 64, 16, 1, SplitBy::take);
  CHECK(take_set(d, by_take.split.train).size() == 1);
  CHECK(by_take.train.count() < td.train.count());
}

TEST_CASE("Bandai dataset-2 splits by take into eight take numbers of training",
          "[split][bandai]") {
  const auto dir = test::bandai_dir(2);
  if (!std::filesystem::exists(dir / "data")) SAAE_SKIP("no Bandai dataset-2 in " << dir.string());
  const DatasetListing listing = list_dataset_folder(dir.string());
  // The split reads names alone: a dataset of the listing's names and labels.
  Dataset d;
  d.source = dir.string();
  d.activities = listing.activities;
  d.emotions = listing.emotions;
  for (const auto& e : listing.entries) {
    Clip c;
    c.name = e.name;
    c.activity = e.activity;
    c.emotion = e.emotion;
    d.clips.push_back(std::move(c));
  }
  const Split s = split_by_take(d, 1);
  CHECK(take_set(d, s.train).size() == 8);
  CHECK(s.val.size() == 70);
  CHECK(s.test.size() == 70);
  // Dataset-1 has two take numbers (156 clips of take 1, 18 of take 2): no split by take.
  const auto d1 = test::bandai_dir(1);
  if (!std::filesystem::exists(d1 / "data")) return;
  const DatasetListing l1 = list_dataset_folder(d1.string());
  Dataset one;
  one.source = d1.string();
  for (const auto& e : l1.entries) {
    Clip c;
    c.name = e.name;
    one.clips.push_back(std::move(c));
  }
  const std::string why = error_of([&] { split_by_take(one, 1); });
  CHECK(why.find("1 (156 clips), 2 (18 clips)") != std::string::npos);
}
