// Golden-image regressions of the renderer, headless through OSMesa, at small
// fixed sizes, fixed clips and fixed cameras.
#include <catch2/catch.hpp>

#include <algorithm>

#include "core/data/demo_corpus.h"
#include "tests/render/golden.h"
#include "render/contact_sheet.h"
#include "render/motion_scene.h"
#include "tests/render/test_motions.h"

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

namespace {
Motion demo_clip(const std::string& name) {
  DemoCorpusOptions opt;
  opt.takes = 1;
  for (LabelledMotion& m : demo_motions(opt))
    if (m.name == name) return std::move(m.motion);
  FAIL("no demo clip " << name);
  return {};
}
}  // namespace

TEST_CASE("golden: a demo-corpus walk frame", "[golden]") {
  test::Headless h;
  const Motion walk = demo_clip("walk_neutral_1");
  const std::vector<Actor> actors{{&walk, actor_color(0), 0.0f}};
  check_golden(render_actors(h.renderer, actors, 40, 256, 256, 50.0f, 12.0f, true), "demo_walk");
}

TEST_CASE("golden: a demo-corpus walk frame, fast quality", "[golden][fast]") {
  test::Headless h(renderer_options(RenderQuality::fast));
  const Motion walk = demo_clip("walk_neutral_1");
  const std::vector<Actor> actors{{&walk, actor_color(0), 0.0f}};
  check_golden(render_actors(h.renderer, actors, 40, 256, 256, 50.0f, 12.0f, true), "demo_walk_fast");
}

TEST_CASE("golden: contact sheet of a demo-corpus jump", "[golden]") {
  test::Headless h;
  const Motion jump = demo_clip("jump_happy_1");
  const std::vector<Actor> actors{{&jump, actor_color(3), 0.0f}};
  const Stage stage = make_stage(actors);
  Camera cam;
  cam.yaw_deg = 70.0f;
  SheetOptions opt;
  opt.frames = 6;
  opt.tile_width = 96;
  opt.tile_height = 128;
  opt.columns = 6;
  check_golden(render_contact_sheet(h.renderer, actors, stage, cam, opt), "demo_jump_sheet");
}

TEST_CASE("golden: a demo walk beside its restyled version", "[golden]") {
  test::Headless h;
  const Motion a = demo_clip("walk_neutral_1"), b = demo_clip("walk_sad_1");
  const std::vector<Actor> actors{{&a, actor_color(0), -50.0f}, {&b, actor_color(1), 50.0f}};
  check_golden(render_actors(h.renderer, actors, 30, 320, 240, 25.0f, 12.0f), "demo_two_styles");
}
