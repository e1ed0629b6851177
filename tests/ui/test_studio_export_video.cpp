// The studio's Export > Video: a captioned preview of what plays, written
// over the following frames; a clear message without ffmpeg; Cancel.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>

#include "app/studio/studio_app.h"
#include "core/base/atomic_file.h"
#include "render/video.h"
#include "tests/render/gif_decoder.h"
#include "tests/render/palette_pixels.h"
#include "tests/test_paths.h"
#include "tests/ui/studio_fixtures.h"

using namespace saae;
namespace fs = std::filesystem;

TEST_CASE("Export video writes a captioned GIF of what plays while frames go on",
          "[ui][app][video]") {
  auto o = test::headless("app-video");
  o.model = test::write_model(o.config_dir, 6, true);
  app::App app(o);
  app.apply(ui::cmd::SetLabels{1, 2, 2, 0});
  app.apply(ui::cmd::Randomise{3});
  test::frames(app, 1);
  REQUIRE(app.view.play.has_motion);
  const std::string title = app.view.play.title;
  CHECK(title.find(app.bundle->activities[1]) != std::string::npos);
  const std::string path = o.config_dir + "/preview.gif";
  app.apply(ui::cmd::ExportVideo{path, 1.0f, 12});
  REQUIRE(app.view.exporting.error.empty());
  CHECK(app.view.exporting.video_progress >= 0);
  test::frames(app, 2);  // the window goes on while the video is written
  CHECK_FALSE(fs::exists(path));
  app.wait_for_video();
  CHECK(app.view.exporting.error.empty());
  CHECK(app.view.exporting.video_progress < 0);
  CHECK(app.view.exporting.last_path.find("12 frames") != std::string::npos);
  const test::DecodedGif gif = test::decode_gif(read_file(path));
  CHECK(gif.width == app::App::kVideoWidth);
  CHECK(gif.height == app::App::kVideoHeight);
  REQUIRE(gif.frames.size() == 12);
  // The caption: a darkened band at the bottom with light text in it; just
  // above it, the ground is lit.
  auto brightness = [&](const test::GifFrame& f, int x, int y) {
    const int i = f.indices[static_cast<std::size_t>(y) * f.w + x];
    return (gif.palette[i * 3] + gif.palette[i * 3 + 1] + gif.palette[i * 3 + 2]) / 3;
  };
  int dark = 0, light = 0, ground_dark = 0;
  const int h = gif.height;
  for (int x = 0; x < gif.width; ++x) {
    for (int y = h - 26; y < h; ++y) {
      const int b = brightness(gif.frames[0], x, y);
      dark += b < 100;
      light += b > 200;
    }
    ground_dark += brightness(gif.frames[0], x, h - 60) < 100;
  }
  CHECK(dark > gif.width * 26 / 2);
  CHECK(light > 100);
  CHECK(ground_dark < gif.width / 4);
  // The motion moves: frames differ.
  CHECK(gif.frames[0].indices != gif.frames[11].indices);
}

TEST_CASE("Export video says ffmpeg is missing for an MP4, and Cancel leaves nothing",
          "[ui][app][video]") {
  auto o = test::headless("app-video-mp4");
  app::App app(o);
  app.apply(ui::cmd::SelectClip{0});
  test::frames(app, 1);
  const std::string mp4 = o.config_dir + "/preview.mp4";
  {
    setenv("SAAE_FFMPEG", "", 1);
    app.apply(ui::cmd::ExportVideo{mp4, 1.0f, 10});
    unsetenv("SAAE_FFMPEG");
  }
  CHECK(app.view.exporting.error.find("apt-get install ffmpeg") != std::string::npos);
  CHECK(app.view.exporting.video_progress < 0);
  CHECK_FALSE(app.video);
  // Cancelled half-way: no file, no temporary.
  const std::string gif = o.config_dir + "/cancelled.gif";
  app.apply(ui::cmd::ExportVideo{gif, 2.0f, 10});
  REQUIRE(app.video);
  test::frames(app, 1);
  app.apply(ui::cmd::CancelVideo{});
  CHECK_FALSE(app.video);
  CHECK_FALSE(fs::exists(gif));
  if (find_ffmpeg().empty()) SAAE_SKIP("ffmpeg is not installed: the MP4 path was not run");
  // A dataset clip as an H.264 MP4.
  app.apply(ui::cmd::ExportVideo{mp4, 0.5f, 30});
  REQUIRE(app.view.exporting.error.empty());
  app.wait_for_video();
  CHECK(app.view.exporting.error.empty());
  REQUIRE(fs::exists(mp4));
  CHECK(read_file(mp4).substr(4, 4) == "ftyp");
  for (const auto& e : fs::directory_iterator(o.config_dir))
    CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
}

TEST_CASE("Export video of the Compare view shows its characters as the view lays them out",
          "[ui][app][video][compare]") {
  auto o = test::headless("app-video-compare");
  o.model = test::write_model(o.config_dir, 5, true);
  app::App app(o);
  REQUIRE(app.bundle);
  app.apply(ui::cmd::SelectClip{0});
  ui::CompareSettings s;
  s.on = true;
  app.apply(ui::cmd::SetCompare{s});
  test::frames(app, 1);
  REQUIRE(app.compare_cast.size() == 4);
  const std::string path = o.config_dir + "/compare.gif";
  app.apply(ui::cmd::ExportVideo{path, 0.2f, 10});
  REQUIRE(app.view.exporting.error.empty());
  REQUIRE(app.video);
  // The caption names the characters left to right, each with its colour.
  REQUIRE(app.video->caption.size() == 1);
  const std::string& caption = app.video->caption[0];
  CHECK(caption.rfind("left to right: real: ", 0) == 0);
  CHECK(caption.find("(blue)") < caption.find("(green)"));
  CHECK(caption.find("(violet)") < caption.find("(orange)"));
  app.wait_for_video();
  CHECK(app.view.exporting.error.empty());
  const test::DecodedGif gif = test::decode_gif(read_file(path));
  REQUIRE(gif.frames.size() == 2);
  // The first frame as an image, above the caption: the four colours, left
  // to right in the legend's order.
  const test::GifFrame& f = gif.frames[0];
  REQUIRE(f.w == gif.width);
  REQUIRE(f.h == gif.height);
  const int rows = gif.height - 80;
  Image img(gif.width, rows);
  for (int i = 0; i < gif.width * rows; ++i) {
    const int c = f.indices[static_cast<std::size_t>(i)];
    for (int k = 0; k < 3; ++k) img.rgba[static_cast<std::size_t>(i) * 4 + k] = gif.palette[c * 3 + k];
    img.rgba[static_cast<std::size_t>(i) * 4 + 3] = 255;
  }
  std::vector<glm::vec3> palette(ui::kCompareRoles);
  for (const auto& c : app.compare_cast) palette[static_cast<std::size_t>(c.role)] = c.color;
  const auto spans = test::colour_spans(img, palette, 16);
  for (int i = 0; i < 4; ++i) {
    INFO("role " << i << ": " << spans[i].count << " pixels, x " << spans[i].x_lo << ".." << spans[i].x_hi);
    CHECK(spans[i].count > 100);
    if (i + 1 < 4) CHECK(spans[i].x_mean + 40 < spans[i + 1].x_mean);
  }
}
