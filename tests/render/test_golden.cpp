// Golden-image regressions of the renderer, headless through OSMesa, at small
// fixed sizes, fixed clips and fixed cameras.
#include <catch2/catch.hpp>

#include "golden.h"
#include "render/contact_sheet.h"
#include "render/motion_scene.h"
#include "test_motions.h"

using namespace saae;
using saae::test::check_golden;

namespace {

Image render_actors(Renderer& r, std::span<const Actor> actors, int frame, int w, int h,
                    float yaw = 30.0f, float pitch = 12.0f, bool trails = false) {
  const Stage stage = make_stage(actors);
  Camera cam;
  cam.yaw_deg = yaw;
  cam.pitch_deg = pitch;
  frame_camera(cam, actors, stage, frame, float(w) / float(h));
  return r.render_image(make_scene(actors, stage, frame, trails), cam, w, h);
}

}  // namespace

TEST_CASE("golden: rest pose", "[golden]") {
  test::Headless h;
  const Motion rest = make_rest_motion(test::humanoid_skeleton(1.0f), 1, 1 / 30.f);
  const std::vector<Actor> actors{{&rest, actor_color(0), 0.0f}};
  check_golden(render_actors(h.renderer, actors, 0, 256, 256), "rest_pose");
}

TEST_CASE("golden: walking frame with trails", "[golden]") {
  test::Headless h;
  const Motion walk = test::humanoid_walk(1.0f, 60);
  const std::vector<Actor> actors{{&walk, actor_color(0), 0.0f}};
  check_golden(render_actors(h.renderer, actors, 12, 256, 256, 60.0f, 15.0f, true), "walk_frame");
}

TEST_CASE("golden: contact sheet of a walk", "[golden]") {
  test::Headless h;
  const Motion walk = test::humanoid_walk(1.0f, 60);
  const std::vector<Actor> actors{{&walk, actor_color(0), 0.0f}};
  const Stage stage = make_stage(actors);
  Camera cam;
  cam.yaw_deg = 90.0f;  // side view: strides read best
  SheetOptions opt;
  opt.frames = 4;
  opt.tile_width = 128;
  opt.tile_height = 160;
  opt.columns = 4;
  const Image sheet = render_contact_sheet(h.renderer, actors, stage, cam, opt);
  CHECK(sheet.width == 512);
  CHECK(sheet.height == 160);
  check_golden(sheet, "walk_sheet");
}

TEST_CASE("golden: two characters side by side", "[golden]") {
  test::Headless h;
  const Motion walk = test::humanoid_walk(1.0f, 60);
  Motion late = walk;  // the same walk half a stride later: a "reconstruction" that lags
  for (int f = 0; f < walk.frames; ++f)
    for (int j = 0; j < walk.joint_count(); ++j) {
      late.rotation(f, j) = walk.rotation((f + 15) % walk.frames, j);
      late.translation(f, j) = walk.translation(f, j);
    }
  const std::vector<Actor> actors{{&walk, actor_color(0), -0.45f}, {&late, actor_color(1), 0.45f}};
  check_golden(render_actors(h.renderer, actors, 20, 320, 240, 20.0f, 12.0f), "two_characters");
}

TEST_CASE("golden: a tiny 40-joint snake", "[golden]") {
  test::Headless h;
  const Motion s = test::snake(0.05f, 30);  // 5 cm long in metres: tiny
  const std::vector<Actor> actors{{&s, actor_color(2), 0.0f}};
  check_golden(render_actors(h.renderer, actors, 7, 256, 256, 35.0f, 35.0f), "snake_tiny");
}

TEST_CASE("golden: a walk in centimetres", "[golden]") {
  test::Headless h;
  const Motion walk = test::humanoid_walk(100.0f, 60);
  const std::vector<Actor> actors{{&walk, actor_color(0), 0.0f}};
  check_golden(render_actors(h.renderer, actors, 30, 256, 256), "walk_centimetres");
}
