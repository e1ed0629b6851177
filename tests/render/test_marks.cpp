// The marks of a comparison (render/motion_scene.h): recent trails of the root
// and feet, and a marker under each planted foot.
#include <catch2/catch.hpp>

#include "core/motion/foot_contacts.h"
#include "render/motion_scene.h"
#include "tests/render/test_motions.h"

using namespace saae;

TEST_CASE("trails follow the root and feet over the last frames only", "[render][trails][marks]") {
  const Motion walk = test::humanoid_walk(1.0f, 60);
  const std::vector<Actor> actors{{&walk, actor_color(0), -0.5f}, {&walk, actor_color(1), 0.5f}};
  const Stage stage = make_stage(actors);
  Marks marks;
  marks.trail_frames = 10;
  const Scene s = make_scene(actors, stage, 30, marks);
  // Two actors, each a root and two feet.
  REQUIRE(s.trails.size() == 6);
  for (const Trail& t : s.trails) CHECK(t.points.size() == 10);
  // The root's trail ends where the root is now, 0.5 to the right for the second.
  const Scene now = make_scene(actors, stage, 30, false);
  CHECK(s.figures.size() == now.figures.size());
  const glm::vec3 end = s.trails[3].points.back();
  CHECK(end.x == Approx(now.figures[1].joints[0].x).margin(1e-5));
  CHECK(end.z == Approx(now.figures[1].joints[0].z).margin(1e-5));
  // and starts nine frames back: the walk moves 1.2 units/s along +Z at 30 fps.
  CHECK(end.z - s.trails[3].points.front().z == Approx(1.2f * 9 / 30).margin(0.02));
  // Near the start there is less path behind; none on the first frame.
  CHECK(make_scene(actors, stage, 4, marks).trails[0].points.size() == 5);
  CHECK(make_scene(actors, stage, 0, marks).trails.empty());
  CHECK(make_scene(actors, stage, 30, Marks{}).trails.empty());
}

TEST_CASE("a marker lies under each planted foot and only then", "[render][contacts][marks]") {
  const Motion walk = test::humanoid_walk(1.0f, 60);
  // Contacts as find_contacts reports them, laid down by hand so that the
  // frames with one, two and no feet planted are known.
  FootContacts c;
  c.feet = foot_joints(walk.skeleton);
  REQUIRE(c.feet.size() == 2);
  c.in_contact.assign(2, std::vector<bool>(static_cast<std::size_t>(walk.frames), false));
  for (int f = 0; f < walk.frames; ++f) {
    c.in_contact[0][static_cast<std::size_t>(f)] = f % 2 == 0;
    c.in_contact[1][static_cast<std::size_t>(f)] = f % 3 == 0;
  }
  Actor a{&walk, actor_color(0), 0.25f, &c};
  const std::vector<Actor> actors{a};
  const Stage stage = make_stage(actors);
  Marks marks;
  marks.contacts = true;
  int some = 0, both = 0;
  for (int f = 0; f < walk.frames; ++f) {
    int planted = 0;
    for (std::size_t i = 0; i < c.feet.size(); ++i)
      planted += c.in_contact[i][static_cast<std::size_t>(f)] ? 1 : 0;
    const Scene s = make_scene(actors, stage, f, marks);
    if (planted == 0) {
      CHECK(s.figures.size() == 1);  // the character alone
      continue;
    }
    ++some;
    both += planted == 2;
    REQUIRE(s.figures.size() == 2);
    const Figure& m = s.figures[1];
    CHECK(m.color == contact_color());
    CHECK(m.joints.empty());
    REQUIRE(m.bones.size() == static_cast<std::size_t>(2 * planted));
    // Flat on the ground, centred under a planted foot.
    const Scene plain = make_scene(actors, stage, f, false);
    for (const Bone& b : m.bones) {
      CHECK(b.start.y == Approx(b.end.y));
      CHECK(b.start.y < stage.ground_y + stage.bone_radius);
      const glm::vec3 mid = 0.5f * (b.start + b.end);
      float nearest = 1e9f;
      for (std::size_t i = 0; i < c.feet.size(); ++i) {
        if (!c.in_contact[i][static_cast<std::size_t>(f)]) continue;
        // Figure joints start at the body root (0 here).
        const glm::vec3 foot = plain.figures[0].joints[static_cast<std::size_t>(c.feet[i])];
        nearest = std::min(nearest, glm::length(glm::vec2(mid.x - foot.x, mid.z - foot.z)));
      }
      CHECK(nearest < 1e-4f);
    }
  }
  CHECK(some == 40);  // frames divisible by 2 or 3 among 60
  CHECK(both == 10);  // by 6
  // Without contacts for the actor, or not asked for: no marker.
  const std::vector<Actor> bare{Actor{&walk, actor_color(0), 0.25f}};
  CHECK(make_scene(bare, stage, 10, marks).figures.size() == 1);
  CHECK(make_scene(actors, stage, 10, Marks{}).figures.size() == 1);
}
