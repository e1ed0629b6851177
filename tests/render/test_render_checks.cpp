// Render checks that do not need a golden: framing at any scale, the shadow,
// colours of two characters, trails, readback orientation, and errors.
#include <catch2/catch.hpp>

#include <glm/gtc/matrix_transform.hpp>
#include <string>

#include "core/base/error.h"
#include "tests/render/golden.h"
#include "render/motion_scene.h"
#include "render/gl/shader.h"
#include "tests/render/test_motions.h"

using namespace saae;

namespace {

struct Shot {
  Image with, without;  // the scene, and the same scene without its figures
};

// Renders frame `frame` with the figures and without them (same ground, same
// camera): the pixels that differ are the character (and, with shadows, its
// shadow).
Shot shoot(Renderer& r, std::span<const Actor> actors, int frame, int w, int h, bool shadows) {
  const Stage stage = make_stage(actors);
  Camera cam;
  frame_camera(cam, actors, stage, frame, float(w) / float(h));
  Scene scene = make_scene(actors, stage, frame, false);
  scene.shadows = shadows;
  Shot s;
  s.with = r.render_image(scene, cam, w, h);
  scene.figures.clear();
  s.without = r.render_image(scene, cam, w, h);
  return s;
}

struct Mask {
  long count = 0;
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
};

Mask changed_mask(const Image& a, const Image& b, int tol) {
  Mask m;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a.pixel(x, y)[c] - b.pixel(x, y)[c]));
      if (d > tol) {
        ++m.count;
        m.x0 = std::min(m.x0, x), m.y0 = std::min(m.y0, y);
        m.x1 = std::max(m.x1, x), m.y1 = std::max(m.y1, y);
      }
    }
  return m;
}

int luminance(const std::uint8_t* p) { return (2 * p[0] + 5 * p[1] + p[2]) / 8; }

}  // namespace

TEST_CASE("framing keeps the whole character in view in centimetres and in metres", "[render][framing]") {
  test::Headless h;
  const int W = 200, H = 160;
  std::vector<Image> shots;
  for (float unit : {1.0f, 100.0f, 39.37f}) {
    INFO("unit " << unit);
    const Motion walk = test::humanoid_walk(unit, 60);
    for (int frame : {0, 25, 59}) {
      INFO("frame " << frame);
      const std::vector<Actor> actors{{&walk, actor_color(0), 0.0f}};
      const Shot s = shoot(h.renderer, actors, frame, W, H, false);
      const Mask m = changed_mask(s.with, s.without, 10);
      // Inside the image with a margin, and large enough to judge.
      CHECK(m.x0 >= 2);
      CHECK(m.y0 >= 2);
      CHECK(m.x1 <= W - 3);
      CHECK(m.y1 <= H - 3);
      const double fraction = double(m.count) / (W * H);
      CHECK(fraction > 0.04);
      CHECK(fraction < 0.5);
      // The character's height fills most of the view's height.
      CHECK(m.y1 - m.y0 > H / 2);
      if (frame == 25) shots.push_back(s.with);
    }
  }
  // The same walk in metres and centimetres renders the same image (in
  // inches the grid spacing, a round number of inches, differs).
  REQUIRE(shots.size() == 3);
  CHECK(test::count_changed(shots[0], shots[1], 12) < W * H / 200);
}

TEST_CASE("the stage scales radius, grid and ground with the skeleton's units", "[render][framing]") {
  const Motion m = test::humanoid_walk(1.0f, 30);
  const Motion cm = test::humanoid_walk(100.0f, 30);
  const std::vector<Actor> a{{&m, actor_color(0), 0.0f}}, b{{&cm, actor_color(0), 0.0f}};
  const Stage sm = make_stage(a), sc = make_stage(b);
  CHECK(sm.grid_spacing == Approx(0.5f));
  CHECK(sc.grid_spacing == Approx(50.0f));
  CHECK(sc.bone_radius == Approx(100.0f * sm.bone_radius).epsilon(1e-4));
  CHECK(sm.size > 1.6f);
  CHECK(sm.size < 2.2f);
  // The ground lies just under the lowest toe (the walk's toes reach y ~ 0.02).
  CHECK(sm.ground_y < sm.lo.y);
  CHECK(sm.ground_y > sm.lo.y - 0.1f);
  CHECK(nice_grid_spacing(7.0f) == Approx(2.0f));
  CHECK(nice_grid_spacing(0.05f) == Approx(0.01f));
}

TEST_CASE("the shadow darkens the ground beside the character", "[render][shadow]") {
  test::Headless h;
  const Motion walk = test::humanoid_walk(1.0f, 60);
  const std::vector<Actor> actors{{&walk, actor_color(0), 0.0f}};
  const int W = 200, H = 200;
  const Shot lit = shoot(h.renderer, actors, 10, W, H, true);
  const Shot flat = shoot(h.renderer, actors, 10, W, H, false);
  // Without figures, shadows on or off give the same ground.
  CHECK(test::count_changed(lit.without, flat.without, 2) == 0);
  const Mask character = changed_mask(flat.with, flat.without, 10);
  long darker = 0, lighter = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      // Ground pixels only: where the unshadowed render shows no character.
      int d = 0;
      for (int c = 0; c < 3; ++c)
        d = std::max(d, std::abs(flat.with.pixel(x, y)[c] - flat.without.pixel(x, y)[c]));
      if (d > 3) continue;
      const int delta = luminance(lit.with.pixel(x, y)) - luminance(flat.with.pixel(x, y));
      if (delta < -15) ++darker;
      if (delta > 3) ++lighter;
    }
  CHECK(character.count > 500);
  CHECK(darker > 300);
  CHECK(lighter == 0);
}

TEST_CASE("fast quality: the character where high quality draws it, its shadow on the ground", "[render][shadow][fast]") {
  test::Headless high;
  test::Headless fast(renderer_options(RenderQuality::fast));
  const Motion walk = test::humanoid_walk(1.0f, 60);
  const std::vector<Actor> actors{{&walk, actor_color(0), 0.0f}};
  const int W = 200, H = 200;
  const Shot hq = shoot(high.renderer, actors, 10, W, H, false);
  const Shot lit = shoot(fast.renderer, actors, 10, W, H, true);
  const Shot flat = shoot(fast.renderer, actors, 10, W, H, false);
  // The same figure in the same place: the character's pixels (what the
  // figures change, shadows off) agree between the qualities.
  const Mask mh = changed_mask(hq.with, hq.without, 10), mf = changed_mask(flat.with, flat.without, 10);
  CHECK(mf.count > 500);
  // (MSAA edges and the coarser capsule mesh make the counts differ a little.)
  CHECK(std::abs(mf.count - mh.count) < mh.count / 5);
  CHECK(std::abs(mf.x0 - mh.x0) <= 2);
  CHECK(std::abs(mf.x1 - mh.x1) <= 2);
  CHECK(std::abs(mf.y0 - mh.y0) <= 2);
  CHECK(std::abs(mf.y1 - mh.y1) <= 2);
  // The fast ground is the high one's within a few levels where no grid
  // line passes (most pixels), and its image is opaque.
  CHECK(test::count_changed(flat.without, hq.without, 12) < W * H / 6);
  long translucent = 0;
  for (size_t i = 3; i < lit.with.rgba.size(); i += 4) translucent += lit.with.rgba[i] != 255;
  CHECK(translucent == 0);
  // Without figures, shadows on or off give the same ground.
  CHECK(test::count_changed(lit.without, flat.without, 0) == 0);
  // Shadows only darken, and only the ground; the darkest are under the
  // feet (the contact spots), below the character's lowest pixels.
  long darker = 0, lighter = 0, under_feet = 0, character_changed = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      int d = 0;
      for (int c = 0; c < 3; ++c)
        d = std::max(d, std::abs(flat.with.pixel(x, y)[c] - flat.without.pixel(x, y)[c]));
      if (d > 40) {
        // Character pixels (well inside it) are untouched by the shadows.
        for (int c = 0; c < 3; ++c)
          if (lit.with.pixel(x, y)[c] != flat.with.pixel(x, y)[c]) {
            ++character_changed;
            break;
          }
        continue;
      }
      if (d > 3) continue;
      const int delta = luminance(lit.with.pixel(x, y)) - luminance(flat.with.pixel(x, y));
      if (delta < -15) ++darker;
      if (delta > 0) ++lighter;
      if (delta < -30 && y > mf.y1 - 12) ++under_feet;
    }
  CHECK(darker > 300);
  CHECK(lighter == 0);
  CHECK(under_feet > 20);
  CHECK(character_changed == 0);
}

TEST_CASE("two characters show two distinct colours", "[render][colour]") {
  test::Headless h;
  const Motion walk = test::humanoid_walk(1.0f, 60);
  auto count = [](const Image& img, bool blue) {
    long n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const auto* p = img.pixel(x, y);
        if (blue ? (p[2] > p[0] + 60 && p[2] > p[1] + 25) : (p[0] > p[2] + 70 && p[0] > p[1] + 25)) ++n;
      }
    return n;
  };
  const std::vector<Actor> two{{&walk, actor_color(0), -0.5f}, {&walk, actor_color(1), 0.5f}};
  const std::vector<Actor> one{{&walk, actor_color(0), -0.5f}};
  const Image both = shoot(h.renderer, two, 5, 240, 180, true).with;
  const Image single = shoot(h.renderer, one, 5, 240, 180, true).with;
  CHECK(count(both, false) > 400);
  CHECK(count(both, true) > 400);
  CHECK(count(single, false) > 400);
  CHECK(count(single, true) < 20);
  // Side by side: the orange one on the left half, the blue one on the right.
  long orange_left = 0, blue_right = 0;
  for (int y = 0; y < both.height; ++y)
    for (int x = 0; x < both.width; ++x) {
      const auto* p = both.pixel(x, y);
      if (p[0] > p[2] + 70 && p[0] > p[1] + 25 && x < both.width / 2) ++orange_left;
      if (p[2] > p[0] + 60 && p[2] > p[1] + 25 && x >= both.width / 2) ++blue_right;
    }
  CHECK(orange_left > count(both, false) * 9 / 10);
  CHECK(blue_right > count(both, true) * 9 / 10);
}

TEST_CASE("trails draw the paths of the root and the feet", "[render][trails]") {
  const Motion walk = test::humanoid_walk(1.0f, 60);
  CHECK(foot_joints(walk) == std::vector<int>{walk.skeleton.find("LeftToe"), walk.skeleton.find("RightToe")});
  test::Headless h;
  const std::vector<Actor> actors{{&walk, actor_color(0), 0.0f}};
  const Stage stage = make_stage(actors);
  Camera cam;
  cam.yaw_deg = 80.0f;
  frame_camera(cam, actors, stage, 30, 1.0f);
  const Scene with = make_scene(actors, stage, 30, true);
  REQUIRE(with.trails.size() == 3);
  CHECK(with.trails[0].points.size() == 60);
  const Image a = h.renderer.render_image(with, cam, 160, 160);
  const Image b = h.renderer.render_image(make_scene(actors, stage, 30, false), cam, 160, 160);
  CHECK(test::count_changed(a, b, 20) > 150);
}

TEST_CASE("images read back top row first: sky above, ground below", "[render]") {
  test::Headless h;
  Scene scene;
  Camera cam;
  cam.pitch_deg = 5.0f;
  const Image img = h.renderer.render_image(scene, cam, 64, 64);
  const auto* top = img.pixel(32, 0);
  const auto* bottom = img.pixel(32, 63);
  const int sky_blue = int(top[2]) - int(top[0]), ground_blue = int(bottom[2]) - int(bottom[0]);
  CHECK(sky_blue > 12);                // blue sky on the first row
  CHECK(std::abs(ground_blue) < 8);    // grey ground on the last
  CHECK(top[3] == 255);
}

TEST_CASE("MSAA and no-MSAA renderers draw the same scene", "[render]") {
  const Motion walk = test::humanoid_walk(1.0f, 30);
  const std::vector<Actor> actors{{&walk, actor_color(0), 0.0f}};
  const Stage stage = make_stage(actors);
  Camera cam;
  frame_camera(cam, actors, stage, 3, 1.0f);
  const Scene scene = make_scene(actors, stage, 3, false);
  auto ctx = make_context("osmesa", 16, 16, false);
  Renderer msaa(*ctx, RendererOptions{4, 1024});
  Renderer plain(*ctx, RendererOptions{1, 1024});
  const Image a = msaa.render_image(scene, cam, 128, 128);
  const Image b = plain.render_image(scene, cam, 128, 128);
  // Only edge pixels may differ.
  const long changed = test::count_changed(a, b, 40);
  CHECK(changed < 128 * 128 / 20);
  CHECK(test::count_changed(a, b, 0) > 0);  // MSAA did smooth some edges
}

TEST_CASE("a shader that does not compile is reported with its name and the driver's log", "[render][errors]") {
  auto ctx = make_context("osmesa", 16, 16, false);
  try {
    compile_shader(ctx->gl(), GL_FRAGMENT_SHADER, "broken.frag.glsl",
                   "out vec4 c;\nvoid main() { c = vec4(undefined_thing); }\n");
    FAIL("a broken shader compiled");
  } catch (const Error& e) {
    const std::string msg = e.what();
    CHECK(msg.find("broken.frag.glsl") != std::string::npos);
    CHECK(msg.find("undefined_thing") != std::string::npos);
  }
}

TEST_CASE("context backends are chosen by name and an unknown one is refused", "[render][errors]") {
  CHECK_THROWS_WITH(make_context("vulkan", 16, 16, false),
                    Catch::Contains("vulkan") && Catch::Contains("osmesa"));
  CHECK_THROWS_WITH(make_context("osmesa", 0, 16, false), Catch::Contains("out of range"));
  auto ctx = make_context("osmesa", 32, 32, false);
  CHECK(ctx->backend() == "osmesa");
  CHECK(ctx->framebuffer_width() == 32);
  CHECK(ctx->native_window() == nullptr);
}

TEST_CASE("a reference root at the origin is neither drawn nor framed", "[render][framing]") {
  // Exporters such as the Bandai-Namco set put a fixed "joint_Root" at the
  // origin above the moving hips; a bone from there is no part of the body.
  const Motion walk = test::humanoid_walk(100.0f, 30);
  Motion ref;
  ref.frame_time = walk.frame_time;
  ref.frames = walk.frames;
  Joint root;
  root.name = "joint_Root";
  root.channels = walk.skeleton.joints[0].channels;
  ref.skeleton.joints.push_back(root);
  for (Joint j : walk.skeleton.joints) {
    j.parent += 1;
    ref.skeleton.joints.push_back(j);
  }
  for (int f = 0; f < walk.frames; ++f) {
    ref.rotations.push_back(Eigen::Quaternionf::Identity());
    ref.translations.push_back(Eigen::Vector3f::Zero());
    for (int j = 0; j < walk.joint_count(); ++j) {
      ref.rotations.push_back(walk.rotation(f, j));
      // Walk far from the origin, so a drawn root bone would be long.
      ref.translations.push_back(walk.translation(f, j) + (j == 0 ? Eigen::Vector3f(300, 0, 500) : Eigen::Vector3f::Zero()));
    }
  }
  CHECK(body_root(ref) == 1);
  CHECK(body_root(walk) == 0);
  const std::vector<Actor> a{{&walk, actor_color(0), 0.0f}}, b{{&ref, actor_color(0), 0.0f}};
  const Stage sa = make_stage(a), sb = make_stage(b);
  CHECK(sb.size == Approx(sa.size));
  CHECK(sb.lo.x == Approx(sa.lo.x + 300.0f));
  const Scene scene = make_scene(b, sb, 5, true);
  CHECK(scene.figures[0].joints.size() == walk.skeleton.joints.size());
  CHECK(scene.figures[0].bones.size() == make_scene(a, sa, 5, false).figures[0].bones.size());
  for (const Bone& bone : scene.figures[0].bones) CHECK(glm::length(bone.start) > 100.0f);
  CHECK(foot_joints(ref) == std::vector<int>{ref.skeleton.find("LeftToe"), ref.skeleton.find("RightToe")});
  // The same skeleton in the conventional layout (positions on the root
  // only, as a model file keeps it): still a reference root, at zero offset.
  Motion conventional = ref;
  for (std::size_t j = 1; j < conventional.skeleton.joints.size(); ++j)
    conventional.skeleton.joints[j].channels = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  CHECK(body_root(conventional) == 1);
  conventional.skeleton.joints[0].offset = Eigen::Vector3f(0, 5, 0);  // a real bone: drawn
  CHECK(body_root(conventional) == 0);
}
