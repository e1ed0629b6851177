// The loss history a snapshot copies: full chunks shared, only the partial
// last chunk duplicated, so a publish costs the same after 10,000 steps as
// after 10.
#include <catch2/catch.hpp>

#include <chrono>

#include "core/model/trainer.h"

using namespace saae;

TEST_CASE("a loss history copy after 10,000 steps shares its full chunks", "[trainer][history]") {
  LossHistory h;
  for (long s = 1; s <= 10000; ++s)
    h.steps.push_back({s, static_cast<int>(s / 100) + 1, 1.0f / static_cast<float>(s), 0.5f, 0.25f, 0.75f});
  h.epochs.push_back({1, 100, 0.1f, 0.2f, 0.3f, 0.4f, -1});

  const auto t0 = std::chrono::steady_clock::now();
  const LossHistory copy = h;  // what publish() does for each snapshot
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  WARN("copying the history of 10,000 steps took " << us << " us");  // reported, not asserted

  constexpr std::size_t chunk = StepSeries<StepRecord>::kChunk;
  REQUIRE(copy.steps.size() == 10000);
  // What the copy duplicated: the partial chunk only, bounded by the chunk
  // size whatever the number of steps.
  CHECK(copy.steps.unshared_records() == 10000 % chunk);
  CHECK(copy.steps.unshared_records() < chunk);
  REQUIRE(copy.steps.full_chunks().size() == 10000 / chunk);
  for (std::size_t c = 0; c < copy.steps.full_chunks().size(); ++c)
    CHECK(copy.steps.full_chunks()[c].get() == h.steps.full_chunks()[c].get());
  // And it reads back every record in order, across chunk boundaries.
  CHECK(copy.steps[0].step == 1);
  CHECK(copy.steps[chunk - 1].step == static_cast<long>(chunk));
  CHECK(copy.steps[chunk].step == static_cast<long>(chunk) + 1);
  CHECK(copy.steps.back().step == 10000);
  CHECK(copy.steps[4999].L_rec == 1.0f / 5000.0f);
  const std::vector<StepRecord> all = copy.steps.to_vector();
  REQUIRE(all.size() == 10000);
  for (std::size_t i = 0; i < all.size(); ++i) REQUIRE(all[i].step == static_cast<long>(i) + 1);

  // Steps added to the original later do not show in the copy.
  h.steps.push_back({10001, 101, 0, 0, 0, 0});
  CHECK(copy.steps.size() == 10000);
  CHECK(h.steps.size() == 10001);
}
