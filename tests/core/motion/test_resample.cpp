// Frame-rate resampling: slerp for rotations, lerp for translations, the
// duration kept.
#include <catch2/catch.hpp>

#include "core/formats/bvh.h"
#include "tests/core/bvh_fixtures.h"
#include "core/base/error.h"
#include "core/motion/resample.h"

namespace {

saae::Motion clip_30fps(int frames) {
  saae::test::DialectOptions o;
  o.frames = frames;
  o.frame_time = "0.0333333333";
  return saae::parse_bvh(saae::test::dialect_bvh(o), "clip.bvh").motion;
}

}  // namespace

TEST_CASE("resample: 30 -> 60 -> 30 fps returns the original frames", "[resample]") {
  const saae::Motion src = clip_30fps(12);
  const saae::Motion up = saae::resample(src, 60);
  CHECK(up.frames == 24);
  CHECK(up.frame_time == Approx(1.0 / 60));
  CHECK(up.duration() == Approx(src.duration()).epsilon(1e-5));
  const saae::Motion down = saae::resample(up, 30);
  REQUIRE(down.frames == src.frames);
  CHECK(down.duration() == Approx(src.duration()).epsilon(1e-5));
  for (int f = 0; f < src.frames; ++f)
    for (int j = 0; j < src.joint_count(); ++j) {
      CHECK(std::abs(std::abs(down.rotation(f, j).dot(src.rotation(f, j))) - 1) < 1e-4);
      CHECK((down.translation(f, j) - src.translation(f, j)).norm() < 1e-4);
    }
}

TEST_CASE("resample: in-between frames are slerp and lerp of their neighbours", "[resample]") {
  const saae::Motion src = clip_30fps(6);
  const saae::Motion up = saae::resample(src, 60);
  for (int f = 0; f + 1 < src.frames; ++f)
    for (int j = 0; j < src.joint_count(); ++j) {
      const Eigen::Quaternionf want = src.rotation(f, j).slerp(0.5f, src.rotation(f + 1, j));
      CHECK(std::abs(std::abs(up.rotation(2 * f + 1, j).dot(want)) - 1) < 1e-5);
      const Eigen::Vector3f mid = 0.5f * (src.translation(f, j) + src.translation(f + 1, j));
      CHECK((up.translation(2 * f + 1, j) - mid).norm() < 1e-4);
      CHECK(up.rotation(2 * f, j).isApprox(src.rotation(f, j)));
    }
  // The midpoint rotation really lies between: equal angles to both ends.
  const float a = up.rotation(3, 2).angularDistance(src.rotation(1, 2));
  const float b = up.rotation(3, 2).angularDistance(src.rotation(2, 2));
  CHECK(a == Approx(b).epsilon(1e-3));
  CHECK(a > 1e-3f);
}

TEST_CASE("resample: 30 -> 24 fps keeps the duration, and bad rates are refused", "[resample]") {
  const saae::Motion src = clip_30fps(30);
  const saae::Motion r = saae::resample(src, 24);
  CHECK(r.frames == 24);
  CHECK(r.duration() == Approx(src.duration()).epsilon(1e-5));
  CHECK_THROWS_AS(saae::resample(src, 0), saae::Error);
  CHECK_THROWS_AS(saae::resample(src, -5), saae::Error);
  CHECK_THROWS_AS(saae::resample(src, std::numeric_limits<float>::quiet_NaN()), saae::Error);
}
