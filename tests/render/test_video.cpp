// Preview videos: the GIF encoder read back by an independent decoder (and
// by ffprobe where it is installed), MP4 through ffmpeg, and the messages
// when ffmpeg is missing or fails.
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "render/gif.h"
#include "render/image.h"
#include "render/video.h"
#include "tests/render/gif_decoder.h"
#include "tests/test_paths.h"

using namespace saae;
namespace fs = std::filesystem;

namespace {

// Sets an environment variable for one scope.
struct ScopedEnv {
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_)
      setenv(name_, old_.c_str(), 1);
    else
      unsetenv(name_);
  }
  const char* name_;
  std::string old_;
  bool had_ = false;
};

std::string run_output(const std::string& command) {
  std::string out;
  if (FILE* f = popen(command.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, f)) out += buf;
    pclose(f);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

bool have_ffprobe() {
  return !run_output("command -v ffprobe").empty();
}

// A frame of solid colour with a square of another colour at (x, y).
Image frame_with_square(int w, int h, std::array<int, 3> bg, std::array<int, 3> fg, int x, int y,
                        int side) {
  Image img(w, h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const bool in = i >= x && i < x + side && j >= y && j < y + side;
      for (int c = 0; c < 3; ++c)
        img.pixel(i, j)[c] = static_cast<std::uint8_t>(in ? fg[c] : bg[c]);
      img.pixel(i, j)[3] = 255;
    }
  return img;
}

}  // namespace

TEST_CASE("GIF LZW decodes back to the indices, across table resets", "[video][gif]") {
  std::mt19937 rng(7);
  for (std::size_t n : {1u, 2u, 300u, 5000u, 70000u}) {
    for (int alphabet : {2, 17, 256}) {
      std::vector<std::uint8_t> idx(n);
      // Runs and noise, so the table both grows long strings and fills up.
      for (std::size_t i = 0; i < n; ++i)
        idx[i] = static_cast<std::uint8_t>(i % 97 < 40 ? (i / 97) % alphabet : rng() % alphabet);
      INFO("n " << n << " alphabet " << alphabet);
      CHECK(test::lzw_decode(gif_lzw(idx), 8, n) == idx);
    }
  }
}

TEST_CASE("an animated GIF has its frames, palette colours, delays and loop", "[video][gif]") {
  const int w = 40, h = 30;
  GifEncoder gif(w, h, 30);
  // Saturated colours that are in the palette exactly, so the dither cannot move them.
  gif.add_frame(frame_with_square(w, h, {255, 255, 255}, {255, 0, 0}, 2, 3, 8));
  gif.add_frame(frame_with_square(w, h, {0, 0, 0}, {0, 255, 0}, 20, 10, 8));
  gif.add_frame(frame_with_square(w, h, {0, 0, 255}, {255, 255, 0}, 30, 20, 6));
  CHECK(gif.frames == 3);
  const std::string bytes = gif.finish();
  const test::DecodedGif d = test::decode_gif(bytes);
  CHECK(d.width == w);
  CHECK(d.height == h);
  CHECK(d.loops);
  REQUIRE(d.frames.size() == 3);
  REQUIRE(d.palette.size() == 768);
  // 30 fps in hundredths: 3 + 3 + 4 = 10 for 3 frames (0.1 s).
  CHECK(d.frames[0].delay_cs + d.frames[1].delay_cs + d.frames[2].delay_cs == 10);
  auto rgb = [&](const test::GifFrame& f, int x, int y) {
    const int i = f.indices[static_cast<std::size_t>(y) * f.w + x];
    return std::array<int, 3>{d.palette[i * 3], d.palette[i * 3 + 1], d.palette[i * 3 + 2]};
  };
  CHECK(rgb(d.frames[0], 0, 0) == std::array<int, 3>{255, 255, 255});
  CHECK(rgb(d.frames[0], 5, 6) == std::array<int, 3>{255, 0, 0});
  CHECK(rgb(d.frames[1], 5, 6) == std::array<int, 3>{0, 0, 0});
  CHECK(rgb(d.frames[1], 23, 12) == std::array<int, 3>{0, 255, 0});
  CHECK(rgb(d.frames[2], 32, 22) == std::array<int, 3>{255, 255, 0});
  CHECK(rgb(d.frames[2], 0, 29) == std::array<int, 3>{0, 0, 255});
  // A grey between the palette's levels is dithered: its mean stays close.
  GifEncoder grey(16, 16, 10);
  grey.add_frame(frame_with_square(16, 16, {100, 100, 100}, {100, 100, 100}, 0, 0, 0));
  const test::DecodedGif g = test::decode_gif(grey.finish());
  double mean = 0;
  for (int i : g.frames.at(0).indices) mean += g.palette[static_cast<std::size_t>(i) * 3];
  mean /= 256;
  CHECK(mean == Approx(100).margin(6));
  CHECK_THROWS_AS(GifEncoder(0, 10, 30), Error);
  GifEncoder small(8, 8, 30);
  CHECK_THROWS_AS(small.add_frame(Image(9, 8)), Error);
}

TEST_CASE("VideoWriter writes a GIF that ffprobe reads", "[video][gif]") {
  const fs::path dir = test::scratch_dir("video-gif");
  const std::string path = (dir / "clip.gif").string();
  VideoWriter v(path, 64, 48, 25);
  for (int i = 0; i < 12; ++i)
    v.add_frame(frame_with_square(64, 48, {200, 220, 255}, {230, 120, 40}, 4 * i, 10, 12));
  CHECK_FALSE(fs::exists(path));  // nothing until it is finished
  v.finish();
  const test::DecodedGif d = test::decode_gif(read_file(path));
  CHECK(d.frames.size() == 12);
  if (!have_ffprobe())
    SAAE_SKIP("ffprobe is not installed: the GIF was checked by the test decoder only");
  CHECK(run_output("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                   "stream=nb_read_frames,width -of "
                   "csv=p=0 '" +
                   path + "'") == "64,12");
}

TEST_CASE("VideoWriter writes an H.264 MP4 through ffmpeg, or says ffmpeg is missing",
          "[video][mp4]") {
  const fs::path dir = test::scratch_dir("video-mp4");
  const std::string path = (dir / "clip.mp4").string();
  {
    // Without ffmpeg: a message naming the package, and no file.
    ScopedEnv none("SAAE_FFMPEG", "");
    CHECK(find_ffmpeg().empty());
    try {
      VideoWriter v(path, 64, 48, 30);
      FAIL("no error without ffmpeg");
    } catch (const Error& e) {
      const std::string m = e.what();
      CHECK(m.find(path) != std::string::npos);
      CHECK(m.find("apt-get install ffmpeg") != std::string::npos);
      CHECK(m.find(".gif") != std::string::npos);
    }
    CHECK_FALSE(fs::exists(path));
  }
  CHECK_THROWS_WITH(VideoWriter((dir / "clip.avi").string(), 64, 48, 30),
                    Catch::Contains(".mp4") && Catch::Contains(".gif"));
  if (find_ffmpeg().empty()) SAAE_SKIP("ffmpeg is not installed (Debian's package ffmpeg)");
  CHECK_THROWS_WITH(VideoWriter(path, 65, 48, 30), Catch::Contains("even"));
  {
    // ffmpeg that fails: its error, no file and no temporary left.
    ScopedEnv bad("SAAE_FFMPEG", "/bin/false");
    VideoWriter v(path, 64, 48, 30);
    bool threw = false;
    try {
      for (int i = 0; i < 50; ++i) v.add_frame(Image(64, 48));
      v.finish();
    } catch (const Error& e) {
      threw = true;
      CHECK(std::string(e.what()).find("ffmpeg") != std::string::npos);
    }
    CHECK(threw);
  }
  CHECK(fs::is_empty(dir));
  {
    VideoWriter v(path, 64, 48, 30);
    for (int i = 0; i < 15; ++i)
      v.add_frame(frame_with_square(64, 48, {200, 220, 255}, {230, 120, 40}, 3 * i, 10, 12));
    v.finish();
    CHECK(v.frames == 15);
  }
  CHECK(fs::exists(path));
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) ==
        1);  // no temporaries
  if (!have_ffprobe()) SAAE_SKIP("ffprobe is not installed: the MP4 was not read back");
  CHECK(run_output("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                   "stream=codec_name,width,height,pix_fmt,nb_read_frames -of csv=p=0 '" +
                   path + "'") == "h264,64,48,yuv420p,15");
}

TEST_CASE("a caption darkens a band at the bottom and draws each line", "[video][caption]") {
  Image img(200, 120);
  for (auto& b : img.rgba) b = 230;
  Image plain = img;
  draw_caption(img, {"walk, happy", "run, sad"}, {0xFF0000FFu});
  // The top is untouched; the band is darker; the first line has red ink.
  CHECK(std::equal(img.rgba.begin(), img.rgba.begin() + 200 * 60 * 4, plain.rgba.begin()));
  CHECK(img.pixel(190, 118)[0] < 100);
  int red = 0, grey = 0;
  for (int y = 90; y < 120; ++y)
    for (int x = 0; x < 200; ++x) {
      const std::uint8_t* p = img.pixel(x, y);
      if (p[0] == 255 && p[1] == 0) ++red;
      if (p[0] == 0xF2 && p[1] == 0xF2) ++grey;
    }
  CHECK(red > 20);
  CHECK(grey > 20);
}
