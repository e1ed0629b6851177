// saae render and saae bench render, run in-process on a BVH the test writes
// itself (the synthetic walk of the render tests).
#include <catch2/catch.hpp>

#if SAAE_HAVE_RENDER
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "core/base/atomic_file.h"
#include "core/formats/bvh.h"
#include "core/data/demo_corpus.h"
#include "render/image.h"
#include "render/video.h"
#include "tests/render/gif_decoder.h"
#include "tests/render/test_motions.h"
#include "tests/test_paths.h"

namespace {

int run(saae::app::CommandFn fn, std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return fn(static_cast<int>(args.size()), argv.data());
}

std::string write_walk(const std::filesystem::path& dir, float unit) {
  const std::string path = (dir / "walk.bvh").string();
  saae::save_bvh(path, saae::test::humanoid_walk(unit, 45));
  return path;
}

}  // namespace

TEST_CASE("saae render writes one frame and a contact sheet of a BVH clip", "[cli][render]") {
  const auto dir = saae::test::scratch_dir("cli-render");
  const std::string bvh = write_walk(dir, 100.0f);
  const std::string one = (dir / "one.png").string(), sheet = (dir / "sheet.png").string();
  REQUIRE(run(saae::app::cmd_render, {"render", bvh, "-o", one, "--frame", "20", "--size", "160x120",
                                      "--trails"}) == 0);
  const saae::Image a = saae::read_png(one);
  CHECK(a.width == 160);
  CHECK(a.height == 120);
  REQUIRE(run(saae::app::cmd_render, {"render", bvh, "-o", sheet, "--sheet", "5", "--columns", "3",
                                      "--size", "64x80"}) == 0);
  const saae::Image s = saae::read_png(sheet);
  CHECK(s.width == 3 * 64);
  CHECK(s.height == 2 * 80);
  // Two inputs side by side, and an explicit camera.
  const std::string two = (dir / "two.png").string();
  REQUIRE(run(saae::app::cmd_render, {"render", bvh, bvh, "-o", two, "--size", "120x90", "--camera",
                                      "90,20,600"}) == 0);
  CHECK(saae::read_png(two).width == 120);
}

TEST_CASE("saae render draws clips of the demo corpus by name", "[cli][render]") {
  const auto dir = saae::test::scratch_dir("cli-render-demo");
  const std::string out = (dir / "demo.png").string();
  REQUIRE(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--clip",
                                      "walk_sad_1", "-o", out, "--size", "160x100"}) == 0);
  CHECK(saae::read_png(out).height == 100);
  const std::string bad = (dir / "bad.png").string();
  CHECK(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "moonwalk_1", "-o", bad}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", "--data", "/no/such/folder", "--clip", "x", "-o", bad}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", "--clip", "walk_happy_1", "-o", bad}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", "-o", bad}) == 2);
  CHECK_FALSE(std::filesystem::exists(bad));
}

TEST_CASE("saae render --video writes every frame of the clip, captioned, as a GIF or an MP4", "[cli][render][video]") {
  const auto dir = saae::test::scratch_dir("cli-render-video");
  const std::string gif = (dir / "walk.gif").string();
  // The demo walk: 108 frames at 30 fps, so 3.6 s, 54 frames at 15 fps.
  REQUIRE(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--video", gif, "--size",
                                      "160x120", "--fps", "15"}) == 0);
  const saae::test::DecodedGif d = saae::test::decode_gif(saae::read_file(gif));
  CHECK(d.width == 160);
  CHECK(d.height == 120);
  CHECK(d.frames.size() == 54);
  // The caption band is dark at the bottom-left, with light ink in it.
  int light = 0, dark = 0;
  for (int y = 108; y < 120; ++y)
    for (int x = 0; x < 100; ++x) {
      const int i = d.frames[0].indices[static_cast<std::size_t>(y) * 160 + x];
      const int b = (d.palette[i * 3] + d.palette[i * 3 + 1] + d.palette[i * 3 + 2]) / 3;
      light += b > 200;
      dark += b < 100;
    }
  CHECK(light > 30);
  CHECK(dark > 600);
  // Without the caption the same corner is the lit ground.
  REQUIRE(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--video", gif, "--size",
                                      "160x120", "--fps", "15", "--no-caption"}) == 0);
  const saae::test::DecodedGif plain = saae::test::decode_gif(saae::read_file(gif));
  int plain_dark = 0;
  for (int y = 108; y < 120; ++y)
    for (int x = 0; x < 100; ++x) {
      const int i = plain.frames[0].indices[static_cast<std::size_t>(y) * 160 + x];
      plain_dark += (plain.palette[i * 3] + plain.palette[i * 3 + 1] + plain.palette[i * 3 + 2]) / 3 < 100;
    }
  CHECK(plain_dark < 100);
  // Refused: another extension, --video with --sheet, an odd MP4.
  CHECK(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--video",
                                    (dir / "w.avi").string()}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--video", gif, "--sheet",
                                    "4"}) == 2);
  const std::string mp4 = (dir / "walk.mp4").string();
  {
    setenv("SAAE_FFMPEG", "", 1);
    CHECK(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--video", mp4}) == 1);
    unsetenv("SAAE_FFMPEG");
  }
  CHECK_FALSE(std::filesystem::exists(mp4));
  if (saae::find_ffmpeg().empty()) {
    WARN("SKIPPED: ffmpeg is not installed: no MP4 written");
    return;
  }
  CHECK(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--video", mp4, "--size",
                                    "161x120"}) == 1);
  REQUIRE(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--video", mp4, "--size",
                                      "160x120"}) == 0);
  CHECK(saae::read_file(mp4).substr(4, 4) == "ftyp");
}

TEST_CASE("saae render --sheet captions each row, and --rows gives each input its own", "[cli][render]") {
  const auto dir = saae::test::scratch_dir("cli-render-rows");
  const std::string rows = (dir / "rows.png").string(), plain = (dir / "plain.png").string();
  REQUIRE(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--clip", "run_angry_2",
                                      "--sheet", "4", "--rows", "--size", "100x120", "-o", rows}) == 0);
  const saae::Image r = saae::read_png(rows);
  CHECK(r.width == 4 * 100);
  CHECK(r.height == 2 * 120);
  REQUIRE(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--clip", "run_angry_2",
                                      "--sheet", "4", "--rows", "--size", "100x120", "--no-caption", "-o", plain}) == 0);
  const saae::Image p = saae::read_png(plain);
  // The caption darkens the bottom of each row, and only there.
  auto mean = [](const saae::Image& img, int y0, int y1) {
    double s = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < img.width; ++x) s += img.pixel(x, y)[1];
    return s / ((y1 - y0) * img.width);
  };
  for (int row = 0; row < 2; ++row) {
    CHECK(mean(r, row * 120 + 110, row * 120 + 118) < 0.6 * mean(p, row * 120 + 110, row * 120 + 118));
    CHECK(mean(r, row * 120 + 40, row * 120 + 60) == Approx(mean(p, row * 120 + 40, row * 120 + 60)));
  }
  CHECK(run(saae::app::cmd_render, {"render", "--data", "demo", "--clip", "walk_happy_1", "--rows", "-o", rows}) == 2);
}

TEST_CASE("saae render refuses bad input and writes nothing", "[cli][render]") {
  const auto dir = saae::test::scratch_dir("cli-render-bad");
  const std::string bvh = write_walk(dir, 1.0f);
  const std::string out = (dir / "out.png").string();
  CHECK(run(saae::app::cmd_render, {"render", (dir / "missing.bvh").string(), "-o", out}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", bvh, "-o", out, "--frame", "45"}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", bvh, "-o", out, "--size", "12"}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", bvh, "-o", out, "--camera", "10"}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", (dir / "model.safetensors").string(), "-o", out}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", bvh, "-o", out, "--backend", "vulkan"}) == 2);
  CHECK(run(saae::app::cmd_render, {"render", bvh, "-o", out, "--frame", "1", "--sheet", "4"}) == 2);
  CHECK(run(saae::app::cmd_render, {"render", bvh}) == 2);
  CHECK_FALSE(std::filesystem::exists(out));
  CHECK(run(saae::app::cmd_render, {"render", "--help"}) == 0);
}

namespace {

// The count of pixels that differ between two images of the same size
// by more than `tol` in some channel.
int differing_pixels(const saae::Image& a, const saae::Image& b, int tol) {
  int n = 0;
  for (size_t i = 0; i + 3 < a.rgba.size(); i += 4)
    for (size_t c = 0; c < 3; ++c)
      if (std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c])) > tol) {
        ++n;
        break;
      }
  return n;
}

}  // namespace

TEST_CASE("saae render draws a model's generated clip as saae generate makes it", "[cli][render][model]") {
  const auto dir = saae::test::scratch_dir("cli-render-model");
  const std::string model = (dir / "tiny.safetensors").string();
  REQUIRE(run(saae::app::cmd_train, {"train", "--data", "demo", "--model", "csaae", "--config", "tiny",
                                     "--epochs", "1", "--min-steps", "0", "--threads", "1", "--seed", "4", "--out", model}) == 0);
  // The generated clip through saae generate, then drawn from its BVH.
  const std::string bvh = (dir / "gen.bvh").string();
  REQUIRE(run(saae::app::cmd_generate, {"generate", model, "--activity", "walk", "--emotion", "sad", "--seed",
                                        "7", "--frames", "40", "-o", bvh}) == 0);
  const std::string via_bvh = (dir / "via_bvh.png").string(), direct = (dir / "direct.png").string();
  // Without their captions, which name the inputs (a file; a model's labels and seed).
  REQUIRE(run(saae::app::cmd_render, {"render", bvh, "--sheet", "4", "--size", "64x64", "--no-caption", "-o", via_bvh}) ==
          0);
  REQUIRE(run(saae::app::cmd_render, {"render", model, "--activity", "walk", "--emotion", "sad", "--seed", "7",
                                      "--frames", "40", "--sheet", "4", "--size", "64x64", "--no-caption", "-o", direct}) == 0);
  const saae::Image a = saae::read_png(via_bvh), b = saae::read_png(direct);
  REQUIRE(a.width == 2 * 64);
  REQUIRE(a.height == 2 * 64);
  REQUIRE(b.width == a.width);
  REQUIRE(b.height == a.height);
  // The BVH round trip rounds the channels to a few decimals: same clip,
  // same pixels but for a rare edge pixel.
  CHECK(differing_pixels(a, b, 8) < a.width * a.height / 200);
  // Another seed is another clip, so other pixels.
  const std::string other = (dir / "other.png").string();
  REQUIRE(run(saae::app::cmd_render, {"render", model, "--activity", "walk", "--emotion", "sad", "--seed", "8",
                                      "--frames", "40", "--sheet", "4", "--size", "64x64", "--no-caption", "-o", other}) ==
          0);
  CHECK(differing_pixels(b, saae::read_png(other), 8) > 20);
  // Unknown labels and a missing label are bad input; nothing is written.
  const std::string bad = (dir / "bad.png").string();
  CHECK(run(saae::app::cmd_render, {"render", model, "--activity", "moonwalk", "--emotion", "sad", "-o", bad}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", model, "--activity", "walk", "--emotion", "giddy", "-o", bad}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", model, "--emotion", "sad", "-o", bad}) == 1);
  CHECK_FALSE(std::filesystem::exists(bad));
}

TEST_CASE("saae render draws a clip of a dataset folder by name", "[cli][render]") {
  const auto dir = saae::test::scratch_dir("cli-render-dataset");
  // A folders-layout dataset of two demo clips: ACTIVITY/EMOTION/NAME.bvh.
  saae::DemoCorpusOptions o;
  o.takes = 1;
  const auto corpus = saae::demo_motions(o);
  const auto data = dir / "data";
  std::vector<std::string> names;
  for (const auto& m : corpus) {
    if (m.name.rfind("walk_", 0) != 0 || names.size() == 2) continue;
    const auto folder = data / "walk" / m.name.substr(5, m.name.find('_', 5) - 5);
    std::filesystem::create_directories(folder);
    saae::save_bvh((folder / (m.name + ".bvh")).string(), m.motion);
    names.push_back(m.name);
    // The same clip straight from its BVH, to compare with.
    saae::save_bvh((dir / (m.name + ".bvh")).string(), m.motion);
  }
  REQUIRE(names.size() == 2);
  const std::string by_name = (dir / "by_name.png").string(), by_file = (dir / "by_file.png").string();
  REQUIRE(run(saae::app::cmd_render, {"render", "--data", data.string(), "--clip", names[1], "--frame", "10",
                                      "--size", "96x96", "-o", by_name}) == 0);
  REQUIRE(run(saae::app::cmd_render, {"render", (dir / (names[1] + ".bvh")).string(), "--frame", "10", "--size",
                                      "96x96", "-o", by_file}) == 0);
  const saae::Image a = saae::read_png(by_name), b = saae::read_png(by_file);
  REQUIRE(a.rgba.size() == b.rgba.size());
  CHECK(differing_pixels(a, b, 2) == 0);
  // The other clip is another pose.
  const std::string first = (dir / "first.png").string();
  REQUIRE(run(saae::app::cmd_render, {"render", "--data", data.string(), "--clip", names[0], "--frame", "10",
                                      "--size", "96x96", "-o", first}) == 0);
  CHECK(differing_pixels(a, saae::read_png(first), 8) > 10);
  const std::string bad = (dir / "bad.png").string();
  CHECK(run(saae::app::cmd_render, {"render", "--data", data.string(), "--clip", "nope", "-o", bad}) == 1);
  CHECK(run(saae::app::cmd_render, {"render", "--data", data.string(), "-o", bad}) == 2);  // no clip named: usage
  CHECK_FALSE(std::filesystem::exists(bad));
}

TEST_CASE("saae bench render runs a few frames", "[cli][render][bench]") {
  const auto dir = saae::test::scratch_dir("cli-bench-render");
  const std::string bvh = write_walk(dir, 1.0f);
  CHECK(run(saae::app::cmd_bench_render, {"render", bvh, "--size", "64x64", "--frames", "3", "--json"}) == 0);
  CHECK(run(saae::app::cmd_bench_render, {"render", bvh, "--size", "nope"}) == 1);
}
#endif
