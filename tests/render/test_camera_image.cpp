// The camera's math and the image helpers, without GL.
#include <catch2/catch.hpp>

#include <filesystem>

#include "core/base/error.h"
#include "render/camera.h"
#include "render/image.h"
#include "render/motion_scene.h"
#include "tests/test_paths.h"

using namespace saae;

TEST_CASE("frame_bounds puts every corner of the box inside the view", "[camera]") {
  for (float yaw : {0.0f, 37.0f, 145.0f, -80.0f})
    for (float pitch : {-20.0f, 0.0f, 12.0f, 60.0f})
      for (float aspect : {0.5f, 1.0f, 2.0f}) {
        Camera cam;
        cam.yaw_deg = yaw;
        cam.pitch_deg = pitch;
        const glm::vec3 lo(-30, 0, -10), hi(40, 170, 25);
        frame_bounds(cam, lo, hi, aspect, 0.05f);
        const glm::mat4 vp = projection_matrix(cam, aspect) * view_matrix(cam);
        float extent = 0.0f;
        for (int i = 0; i < 8; ++i) {
          const glm::vec3 c((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
          const glm::vec4 p = vp * glm::vec4(c, 1.0f);
          const glm::vec2 ndc = glm::vec2(p) / p.w;
          INFO("yaw " << yaw << " pitch " << pitch << " aspect " << aspect);
          CHECK(p.w > 0.0f);
          CHECK(std::abs(ndc.x) <= 0.9f + 1e-4f);
          CHECK(std::abs(ndc.y) <= 0.9f + 1e-4f);
          extent = std::max({extent, std::abs(ndc.x), std::abs(ndc.y)});
        }
        // Tight: some corner touches the margin.
        CHECK(extent > 0.89f);
      }
}

TEST_CASE("orbit clamps the pitch, zoom scales the distance, pan moves in the view plane", "[camera]") {
  Camera cam;
  orbit(cam, 10.0f, 200.0f);
  CHECK(cam.pitch_deg == Approx(89.0f));
  CHECK(cam.yaw_deg == Approx(40.0f));
  cam.pitch_deg = 0.0f;
  cam.yaw_deg = 0.0f;
  cam.distance = 10.0f;
  zoom(cam, 0.5f);
  CHECK(cam.distance == Approx(5.0f));
  const glm::vec3 eye0 = eye_position(cam);
  CHECK(eye0.z == Approx(5.0f));  // yaw 0 looks from +Z
  pan(cam, 1.0f, 0.0f);
  // One screen height to the right: along +X, none towards the eye.
  const float height = 2.0f * 5.0f * std::tan(glm::radians(cam.fov_y_deg) / 2);
  CHECK(cam.target.x == Approx(height));
  CHECK(cam.target.z == Approx(0.0f).margin(1e-5));
  follow(cam, glm::vec3(3, 7, -2));
  CHECK(cam.target.x == Approx(3.0f));
  CHECK(cam.target.y == Approx(0.0f).margin(1e-5));
  CHECK(cam.target.z == Approx(-2.0f));
}

TEST_CASE("image comparison counts pixels over the tolerance and marks them", "[image]") {
  Image a(8, 4), b(8, 4);
  for (auto& v : a.rgba) v = 100;
  b = a;
  b.pixel(3, 1)[0] = 130;  // 30 off
  b.pixel(5, 2)[2] = 105;  // 5 off
  const ImageDiff d = compare_images(a, b, 10);
  CHECK(d.same_size);
  CHECK(d.max_channel_diff == 30);
  CHECK(d.differing_pixels == 1);
  CHECK(d.diff.pixel(3, 1)[0] == 255);
  CHECK(d.diff.pixel(3, 1)[1] == 0);
  CHECK(d.diff.pixel(5, 2)[1] != 0);
  CHECK(compare_images(a, b, 3).differing_pixels == 2);
  CHECK_FALSE(compare_images(a, Image(4, 4), 0).same_size);
}

TEST_CASE("PNG files round-trip and a bad one is refused with its path", "[image]") {
  const auto dir = test::scratch_dir("render-png");
  Image img(5, 3);
  for (size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = static_cast<std::uint8_t>(i * 7);
  const std::string path = (dir / "x.png").string();
  write_png(path, img);
  const Image back = read_png(path);
  CHECK(back.width == 5);
  CHECK(back.height == 3);
  CHECK(back.rgba == img.rgba);
  const std::string bad = (dir / "bad.png").string();
  {
    std::FILE* f = std::fopen(bad.c_str(), "wb");
    std::fputs("not a png", f);
    std::fclose(f);
  }
  CHECK_THROWS_WITH(read_png(bad), Catch::Contains(bad));
}

TEST_CASE("tiles and labels: a sheet of three tiles with a frame number", "[image]") {
  std::vector<Image> tiles(3, Image(10, 12));
  for (int i = 0; i < 3; ++i)
    for (auto& v : tiles[i].rgba) v = static_cast<std::uint8_t>(50 * (i + 1));
  const Image sheet = tile_images(tiles, 2, 0x000000FFu);
  CHECK(sheet.width == 20);
  CHECK(sheet.height == 24);
  CHECK(sheet.pixel(15, 3)[0] == 100);  // tile 1: top right
  CHECK(sheet.pixel(5, 15)[0] == 150);  // tile 2: bottom left
  CHECK(sheet.pixel(15, 15)[0] == 0);   // no tile 3: background
  CHECK(sheet.pixel(15, 15)[3] == 255);
  Image label(40, 12);
  draw_label(label, 1, 1, "12", 1, 0xFFFFFFFFu);
  long white = 0;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 40; ++x) white += label.pixel(x, y)[0] == 255;
  CHECK(white == 10 + 14);  // the lit pixels of the glyphs "1" and "2"
  CHECK(label_width("12", 1) == 11);
}

TEST_CASE("spread_frames covers the clip evenly, first and last included", "[image]") {
  CHECK(spread_frames(100, 4) == std::vector<int>{0, 33, 66, 99});
  CHECK(spread_frames(10, 1) == std::vector<int>{0});
  CHECK(spread_frames(3, 5) == std::vector<int>{0, 1, 1, 2, 2});
}
