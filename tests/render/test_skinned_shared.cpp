// The skinned-mesh renderer on real characters from the shared folder
// (../shared/characters, see its README): the Godot mannequin (45 joints,
// 13.8k triangles, T-pose, Y up) and the Khronos CesiumMan (19 joints,
// textured, A-pose, Z-up vertices), each in its rest pose and in a pose
// set in world space (arms lowered, a leg lifted), so that the same pose
// reads the same on rigs whose joints' axes differ. Skipped where the
// shared folder is absent.
#include <catch2/catch.hpp>
#include <filesystem>

#include "core/character/character.h"
#include "core/motion/kinematics.h"
#include "render/motion_scene.h"
#include "tests/render/golden.h"

using namespace saae;
using saae::test::check_golden;
namespace fs = std::filesystem;

namespace {

struct WorldTurn {
  std::string joint;
  Eigen::Vector3f axis;  // in world space
  float degrees;
};

// The rest pose with each named joint turned about a world axis: its local
// rotation becomes P^-1 * R * P * rest, P its parent's world rotation at rest.
Motion posed(const Character& c, const std::vector<WorldTurn>& turns) {
  Motion m = rest_motion(c, 1);
  for (const WorldTurn& t : turns) {
    const int j = c.skeleton.find(t.joint);
    REQUIRE(j >= 0);
    std::vector<Eigen::Vector3f> pos;
    std::vector<Eigen::Quaternionf> rot;
    forward_kinematics(m, 0, pos, &rot);
    const int p = c.skeleton.joints[j].parent;
    const Eigen::Quaternionf parent = p >= 0 ? rot[p] : Eigen::Quaternionf::Identity();
    const Eigen::Quaternionf turn(
        Eigen::AngleAxisf(t.degrees * 3.14159265f / 180.0f, t.axis.normalized()));
    m.rotation(0, j) = (parent.conjugate() * turn * parent * m.rotation(0, j)).normalized();
  }
  return m;
}

Image render(Renderer& r, const Character& c, const Motion& m, bool overlay) {
  Actor a{&m, actor_color(0), 0.0f};
  a.character = &c;
  a.character_mesh = r.add_character(c);
  a.skeleton_overlay = overlay;
  const std::vector<Actor> actors{a};
  const Stage stage = make_stage(actors);
  Camera cam;
  cam.yaw_deg = 30.0f;
  cam.pitch_deg = 10.0f;
  frame_camera(cam, actors, stage, 0, 1.0f);
  const Image img = r.render_image(make_scene(actors, stage, 0, false), cam, 256, 256);
  r.remove_character(a.character_mesh);
  return img;
}

}  // namespace

TEST_CASE("golden: the Godot mannequin at rest and posed", "[golden][skinned][shared]") {
  const fs::path file = test::shared_dir() / "characters/mannequiny.glb";
  if (!fs::exists(file)) SAAE_SKIP("no shared characters at " << file);
  test::Headless h;
  const Character c = load_character(file.string());
  CHECK(c.joint_count() == 45);
  check_golden(render(h.renderer, c, rest_motion(c, 1), false), "skinned_mannequiny_rest");
  const Motion pose = posed(c, {{"upperarm.l", {0, 0, 1}, -65},
                                {"upperarm.r", {0, 0, 1}, 65},
                                {"lowerarm.l", {0, 1, 0}, 50},
                                {"thigh.l", {1, 0, 0}, -45},
                                {"calf.l", {1, 0, 0}, 60},
                                {"spine_02", {0, 1, 0}, 20}});
  check_golden(render(h.renderer, c, pose, true), "skinned_mannequiny_posed");
}

TEST_CASE("golden: CesiumMan, textured, at rest and posed", "[golden][skinned][shared]") {
  const fs::path file = test::shared_dir() / "characters/cesium_man.glb";
  if (!fs::exists(file)) SAAE_SKIP("no shared characters at " << file);
  test::Headless h;
  const Character c = load_character(file.string());
  CHECK(c.joint_count() == 19);
  REQUIRE_FALSE(c.textures.empty());
  check_golden(render(h.renderer, c, rest_motion(c, 1), false), "skinned_cesium_man_rest");
  const Motion pose = posed(c, {{"Skeleton_arm_joint_L__4_", {0, 0, 1}, 40},
                                {"leg_joint_L_1", {1, 0, 0}, -40},
                                {"leg_joint_L_2", {1, 0, 0}, 50}});
  check_golden(render(h.renderer, c, pose, false), "skinned_cesium_man_posed");
}
