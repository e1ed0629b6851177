// The skinned-mesh renderer: characters built in code (test_characters.h)
// drawn through Actors, as the command line and the studio draw them.
#include <algorithm>
#include <catch2/catch.hpp>

#include "core/base/error.h"
#include "render/motion_scene.h"
#include "tests/render/golden.h"
#include "tests/render/palette_pixels.h"
#include "tests/render/test_characters.h"

using namespace saae;
using saae::test::check_golden;

namespace {

// Frame `frame` of the character, the camera framed on frame `frame_on`
// (-1: on `frame` itself).
Image render_character(Renderer& r, const Character& c, int mesh, const Motion& m, int frame, int w,
                       int h, bool overlay = false, float yaw = 25.0f, float pitch = 10.0f,
                       int frame_on = -1) {
  // Green: no blend of the checker's red and yellow comes near its hue.
  Actor a{&m, actor_color(2), 0.0f};
  a.character = &c;
  a.character_mesh = mesh;
  a.skeleton_overlay = overlay;
  const std::vector<Actor> actors{a};
  const Stage stage = make_stage(actors);
  Camera cam;
  cam.yaw_deg = yaw;
  cam.pitch_deg = pitch;
  frame_camera(cam, actors, stage, frame_on >= 0 ? frame_on : frame, float(w) / float(h));
  return r.render_image(make_scene(actors, stage, frame, false), cam, w, h);
}

// Pixels of an image by hue class: the column's blue body, the checker's
// red and yellow, the overlay's green.
struct HueCounts {
  long blue = 0, red = 0, yellow = 0, green = 0;
  int red_x0 = 1 << 30, red_x1 = -1;
};

HueCounts hue_counts(const Image& img) {
  HueCounts n;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto* p = img.pixel(x, y);
      float hue, s, v;
      test::hsv(p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f, hue, s, v);
      if (s < 0.35f || v < 0.2f) continue;
      if (hue > 195 && hue < 225) {
        ++n.blue;
      } else if (hue < 12 || hue > 350) {
        ++n.red;
        n.red_x0 = std::min(n.red_x0, x);
        n.red_x1 = std::max(n.red_x1, x);
      } else if (hue > 48 && hue < 62) {
        ++n.yellow;
      } else if (hue > 100 && hue < 140) {
        ++n.green;
      }
    }
  return n;
}

}  // namespace

TEST_CASE("golden: a skinned character in its rest pose", "[golden][skinned]") {
  test::Headless h;
  const Character c = test::column_character();
  const int id = h.renderer.add_character(c);
  CHECK(h.renderer.character_triangles(id) == c.triangle_count());
  const Motion rest = test::column_motion(c, 1, 0.0f);
  check_golden(render_character(h.renderer, c, id, rest, 0, 256, 256), "skinned_rest");
}

TEST_CASE("golden: a skinned character bent, with its skeleton over it", "[golden][skinned]") {
  test::Headless h;
  const Character c = test::column_character();
  const int id = h.renderer.add_character(c);
  const Motion bend = test::column_motion(c, 2, 40.0f);
  check_golden(render_character(h.renderer, c, id, bend, 1, 256, 256, true),
               "skinned_bent_overlay");
}

TEST_CASE("golden: a skinned character bent, fast quality", "[golden][skinned][fast]") {
  test::Headless h(renderer_options(RenderQuality::fast));
  const Character c = test::column_character();
  const int id = h.renderer.add_character(c);
  const Motion bend = test::column_motion(c, 2, 40.0f);
  check_golden(render_character(h.renderer, c, id, bend, 1, 256, 256), "skinned_bent_fast");
}

TEST_CASE("a skinned mesh shows its base colour, its texture and bends with its joints",
          "[render][skinned]") {
  test::Headless h;
  Character c = test::column_character();
  const int id = h.renderer.add_character(c);
  const Motion m = test::column_motion(c, 2, 40.0f);
  // Seen from the front (the column faces +Z, the camera's yaw 0 looks at its front).
  // The same camera for all, framed on the rest pose.
  auto shot = [&](int id_, int frame, bool overlay) {
    return render_character(h.renderer, c, id_, m, frame, 200, 200, overlay, 0.0f, 0.0f, 0);
  };
  const Image rest_image = shot(id, 0, false), bent_image = shot(id, 1, false),
              over_image = shot(id, 1, true);
  const auto scratch = test::scratch_dir("skinned-colours");  // to look at when a check fails
  write_png((scratch / "rest.png").string(), rest_image);
  write_png((scratch / "bent.png").string(), bent_image);
  write_png((scratch / "overlay.png").string(), over_image);
  const HueCounts rest = hue_counts(rest_image), bent = hue_counts(bent_image);
  // The body's factor (blue) and both colours of the head's checker show.
  CHECK(rest.blue > 3000);
  CHECK(rest.red > 150);
  CHECK(rest.yellow > 80);
  // No capsules: nothing of the actor's green without the overlay.
  CHECK(rest.green == 0);
  // Bent 40 degrees about +Z, the chest and head lean towards -X, the
  // character's right and the image's left seen from the front: the
  // textured head moves left and down.
  CHECK(bent.red_x0 < rest.red_x0 - 15);
  CHECK(bent.red_x1 < rest.red_x1 - 15);
  // The overlay draws the skeleton in the actor's colour, seen through the mesh.
  const HueCounts over = hue_counts(over_image);
  CHECK(over.green > 200);
  CHECK(over.blue < bent.blue);
  // Another base colour factor is drawn as such once uploaded again.
  c.materials[0].base_color = {0.75f, 0.1f, 0.1f, 1.0f};
  h.renderer.remove_character(id);
  CHECK(h.renderer.character_triangles(id) == 0);
  const int red_id = h.renderer.add_character(c);
  const HueCounts red = hue_counts(shot(red_id, 0, false));
  CHECK(red.blue == 0);
  CHECK(red.red > rest.red + 3000);
}

TEST_CASE("GPU skinning of a 60-joint chain matches skinning on the CPU", "[render][skinned]") {
  // More joints than the mannequin's 45, each vertex on four of them: the
  // image skinned in the shader is the image of the mesh skinned on the CPU
  // (core's skin_positions) and drawn unskinned.
  test::Headless h;
  const Character chain = test::chain_character(60);
  const Motion bent = test::chain_motion(chain, 3.0f);
  std::vector<Eigen::Matrix4f> skinning;
  skinning_matrices(chain, bent, 0, skinning);
  Character baked = chain;
  for (SkinnedMesh& m : baked.meshes) {
    m.positions = skin_positions(m, skinning);
    for (size_t v = 0; v < m.normals.size(); ++v) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      for (int k = 0; k < 4; ++k)
        n += m.weights[v][k] * skinning[m.joints[v][k]].block<3, 3>(0, 0) * m.normals[v];
      m.normals[v] = n.normalized();
    }
  }
  const int gpu = h.renderer.add_character(chain), cpu = h.renderer.add_character(baked);
  CHECK(gpu != cpu);
  Camera cam;
  cam.yaw_deg = 20.0f;
  cam.pitch_deg = 15.0f;
  frame_bounds(cam, {-1.6f, 0.0f, -0.5f}, {0.2f, 1.0f, 0.5f}, 1.0f);
  auto shot = [&](int id, const std::vector<glm::mat4>& matrices) {
    Scene s;
    SkinnedFigure f;
    f.character = id;
    f.skinning = matrices;
    s.skinned.push_back(f);
    return h.renderer.render_image(s, cam, 192, 192);
  };
  const Image on_gpu = shot(gpu, skinning_at(chain, bent, 0, glm::vec3(0.0f)));
  const Image on_cpu = shot(cpu, std::vector<glm::mat4>(60, glm::mat4(1.0f)));
  Scene empty;
  const Image nothing = h.renderer.render_image(empty, cam, 192, 192);
  const auto scratch = test::scratch_dir("skinned-chain");  // to look at when a check fails
  write_png((scratch / "gpu.png").string(), on_gpu);
  write_png((scratch / "cpu.png").string(), on_cpu);
  // The chain curls well away from the straight line up (it is in view and
  // not where the rest pose stands), and both images agree.
  CHECK(test::count_changed(on_gpu, nothing, 20) > 1500);
  CHECK(test::count_changed(on_gpu, on_cpu, 12) < 192 * 192 / 250);
  const Image rest = shot(gpu, skinning_at(chain, rest_motion(chain), 0, glm::vec3(0.0f)));
  CHECK(test::count_changed(on_gpu, rest, 20) > 1000);
}

TEST_CASE("a figure with too few matrices, or a freed character, is not drawn",
          "[render][skinned]") {
  test::Headless h;
  const Character c = test::column_character();
  const int id = h.renderer.add_character(c);
  Camera cam;
  frame_bounds(cam, {-1, 0, -1}, {1, 2, 1}, 1.0f);
  Scene s;
  const Image nothing = h.renderer.render_image(s, cam, 96, 96);
  SkinnedFigure f;
  f.character = id;
  f.skinning.assign(3, glm::mat4(1.0f));
  s.skinned.push_back(f);
  CHECK(test::count_changed(h.renderer.render_image(s, cam, 96, 96), nothing, 20) > 300);
  s.skinned[0].skinning.resize(2);
  CHECK(test::count_changed(h.renderer.render_image(s, cam, 96, 96), nothing, 0) == 0);
  s.skinned[0].skinning.resize(3, glm::mat4(1.0f));
  h.renderer.remove_character(id);
  CHECK(test::count_changed(h.renderer.render_image(s, cam, 96, 96), nothing, 0) == 0);
}

TEST_CASE("a mesh weighted to a joint the skeleton lacks is refused, naming the file",
          "[render][skinned][errors]") {
  test::Headless h;
  Character c = test::column_character();
  c.meshes[1].joints[5] = {7, 0, 0, 0};
  try {
    h.renderer.add_character(c);
    FAIL("accepted a vertex weighted to joint 7 of 3");
  } catch (const Error& e) {
    CHECK_THAT(e.what(), Catch::Contains("column.glb") && Catch::Contains("joint 7") &&
                             Catch::Contains("head"));
  }
}
