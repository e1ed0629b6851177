// Retargeting: names read as bones, bodies found on rigs that say nothing,
// and clips carried onto rigs with a known answer (renamed, scaled, moved,
// an A-pose, a Z-up world), there and back.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/base/error.h"
#include "core/data/demo_corpus.h"
#include "core/eval/metrics.h"
#include "core/motion/kinematics.h"
#include "core/retarget/retarget.h"
#include "tests/core/retarget/retarget_fixtures.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {

Motion demo_clip(const std::string& name) {
  DemoCorpusOptions o;
  o.takes = 1;
  for (auto& m : demo_motions(o))
    if (m.name == name) return m.motion;
  FAIL("no demo clip " << name);
  return {};
}

float rest_height_of(const Skeleton& s) {
  Eigen::Vector3f lo, hi;
  motion_bounds(make_rest_motion(s, 1, 1.0f), lo, hi);
  return hi.y() - lo.y();
}

// The largest distance between the two clips' joints relative to each
// clip's hips, with b's scaled back by 1/k and turned back by world^-1.
float shape_error(const Motion& a, const Motion& b, float k, const Eigen::Quaternionf& world) {
  float worst = 0;
  std::vector<Eigen::Vector3f> pa, pb;
  for (int f = 0; f < a.frames; ++f) {
    forward_kinematics(a, f, pa);
    forward_kinematics(b, f, pb);
    for (int j = 0; j < a.joint_count(); ++j) {
      const Eigen::Vector3f da = pa[j] - pa[1], db = world.conjugate() * (pb[j] - pb[1]) / k;
      worst = std::max(worst, (da - db).norm());
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("role_of_name reads the sides and bones of every naming scheme", "[retarget]") {
  struct Case {
    const char* name;
    int side;
    const char* role;
  };
  const Case cases[] = {
      {"mixamorig:LeftUpLeg", 1, "thigh"},
      {"lThigh", 1, "thigh"},
      {"thigh.l", 1, "thigh"},
      {"thigh_r", -1, "thigh"},
      {"UpperLeg_L", 1, "thigh"},
      {"Bip01 R Calf", -1, "calf"},
      {"mixamorig:RightLeg", -1, "calf"},
      {"lowerleg.l", 1, "calf"},
      {"rShin", -1, "calf"},
      {"LeftShoulder", 1, "clavicle"},
      {"clavicle_l", 1, "clavicle"},
      {"lShldr", 1, "upperarm"},
      {"mixamorig:RightArm", -1, "upperarm"},
      {"upperarm.r", -1, "upperarm"},
      {"RightForeArm", -1, "forearm"},
      {"lowerarm_l", 1, "forearm"},
      {"wrist.l", 1, "wrist"},
      {"Hand_R", -1, "hand"},
      {"mixamorig:LeftHandThumb1", 1, "thumb1"},
      {"index_02_r", -1, "index2"},
      {"Toes_L", 1, "toe"},
      {"ball.r", -1, "toe"},
      {"LeftToeBase", 1, "toe"},
      {"foot.l", 1, "foot"},
      {"pelvis", 0, "hips"},
      {"Hips", 0, "hips"},
      {"spine_02", 0, "spine"},
      {"mixamorig:Spine1", 0, "spine"},
      {"neck_01", 0, "neck"},
      {"HeadTop_End", 0, "end"},
      {"upperarm_twist_01_l", 1, "twist"},
      {"LHipJoint", 1, "hipjoint"},
      {"joint_Root", 0, "root"},
      {"Skeleton_torso_joint_1", 0, "spine"},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const NameRole r = role_of_name(c.name);
    CHECK(r.side == c.side);
    CHECK(r.role == c.role);
  }
}

TEST_CASE("find_body reads the demo rig and the same rig renamed, A-posed and turned Z up",
          "[retarget]") {
  const Skeleton demo = demo_skeleton();
  const Body b = find_body(demo, identity_rest(demo).rotations, "demo");
  auto name = [&](const Skeleton& s, int j) { return j < 0 ? std::string("-") : s.joints[j].name; };
  CHECK(name(demo, b.hips) == "Hips");
  REQUIRE(b.spine.size() == 2);
  CHECK(name(demo, b.spine.back()) == "Chest");
  CHECK(name(demo, b.head) == "Head");
  CHECK(name(demo, b.neck) == "Neck");
  CHECK(name(demo, b.left.thigh) == "UpperLeg_L");
  CHECK(name(demo, b.right.toe) == "Toes_R");
  CHECK(name(demo, b.left.clavicle) == "Shoulder_L");
  CHECK(name(demo, b.right.hand) == "Hand_R");
  CHECK(b.up.isApprox(Eigen::Vector3f::UnitY(), 1e-3f));
  CHECK(b.left_axis.isApprox(Eigen::Vector3f::UnitX(), 1e-3f));
  CHECK(b.forward.isApprox(Eigen::Vector3f::UnitZ(), 1e-3f));

  test::KnownRig k;
  k.world = Eigen::Quaternionf(
      Eigen::AngleAxisf(float(M_PI / 2), Eigen::Vector3f::UnitX()));  // Y up -> Z up
  const Character c = test::known_character(demo, k);
  const Body t = find_body(c.skeleton, c.rest_rotations, c.path);
  CHECK(name(c.skeleton, t.left.thigh) == "mixamorig:LeftUpLeg");
  CHECK(name(c.skeleton, t.right.forearm) == "mixamorig:RightForeArm");
  CHECK(t.up.isApprox(Eigen::Vector3f::UnitZ(), 1e-3f));
  CHECK(t.leg_length == Approx(0.8f * b.leg_length).epsilon(1e-3));

  // With every name gone, the same joints by the rig's shape alone.
  Skeleton anon = demo;
  for (int j = 0; j < anon.joint_count(); ++j)
    anon.joints[j].name = "bone" + std::to_string(j * 7 % 23);
  const Body a = find_body(anon, identity_rest(anon).rotations, "anonymous");
  CHECK(a.hips == b.hips);
  CHECK(a.spine == b.spine);
  CHECK(a.head == b.head);
  for (auto side : {&Body::left, &Body::right}) {
    CHECK((a.*side).thigh == (b.*side).thigh);
    CHECK((a.*side).calf == (b.*side).calf);
    CHECK((a.*side).foot == (b.*side).foot);
    CHECK((a.*side).toe == (b.*side).toe);
    CHECK((a.*side).upper_arm == (b.*side).upper_arm);
    CHECK((a.*side).hand == (b.*side).hand);
  }
}

TEST_CASE("find_body refuses a rig without legs, naming it", "[retarget]") {
  Skeleton s;
  s.joints.push_back({"a", -1, {0, 0, 0}, {}, false, {}});
  s.joints.push_back({"b", 0, {0, 1, 0}, {}, false, {}});
  CHECK_THROWS_WITH(find_body(s, identity_rest(s).rotations, "stick.bvh"),
                    Catch::Contains("stick.bvh") && Catch::Contains("hips"));
}

TEST_CASE(
    "retarget onto a renamed, scaled, moved, A-posed rig keeps every joint where the scaled source "
    "has it",
    "[retarget]") {
  const Motion src = demo_clip("walk_happy_1");
  for (bool z_up : {false, true}) {
    INFO("z up: " << z_up);
    test::KnownRig k;
    if (z_up)
      k.world = Eigen::Quaternionf(Eigen::AngleAxisf(float(M_PI / 2), Eigen::Vector3f::UnitX()));
    const Character target = test::known_character(src.skeleton, k);
    RetargetOptions o;
    o.lock_feet = false;
    RetargetReport rep;
    const Motion out = retarget(src, target, o, &rep);
    REQUIRE(out.frames == src.frames);
    CHECK(rep.map.pairs.size() == 21);
    CHECK(rep.travel_scale == Approx(0.8f).epsilon(1e-3));
    const float height = rest_height_of(src.skeleton);
    // Every joint relative to the hips, and the hips' travel, scaled by 0.8.
    CHECK(shape_error(src, out, 0.8f, k.world) < 1e-3f * height);
    std::vector<Eigen::Vector3f> a0, af, b0, bf;
    forward_kinematics(src, 0, a0);
    forward_kinematics(src, src.frames - 1, af);
    forward_kinematics(out, 0, b0);
    forward_kinematics(out, out.frames - 1, bf);
    const Eigen::Vector3f travel_s = af[1] - a0[1],
                          travel_t = k.world.conjugate() * (bf[1] - b0[1]);
    CHECK((travel_t - 0.8f * travel_s).norm() < 1e-3f * height);
    CHECK(travel_s.norm() > 0.2f * height);  // the walk goes somewhere

    // And back onto the demo rig: where it started, within 1% of the height.
    Character back_rig;
    back_rig.path = "demo";
    back_rig.skeleton = src.skeleton;
    back_rig.rest_rotations = identity_rest(src.skeleton).rotations;
    const Motion back = retarget(out, RestPose{target.rest_rotations}, back_rig, o);
    CHECK(shape_error(src, back, 1.0f, Eigen::Quaternionf::Identity()) < 1e-3f * height);
    float worst = 0;
    for (int f = 0; f < src.frames; ++f) {
      std::vector<Eigen::Vector3f> p, q;
      forward_kinematics(src, f, p);
      forward_kinematics(back, f, q);
      for (int j = 0; j < src.joint_count(); ++j) worst = std::max(worst, (p[j] - q[j]).norm());
    }
    CHECK(worst < 0.01f * height);
  }
}

TEST_CASE(
    "retarget plants the target's feet: no more skating than the source, none under the floor",
    "[retarget]") {
  for (const char* clip : {"walk_neutral_1", "run_angry_1", "jump_happy_1"}) {
    INFO(clip);
    const Motion src = demo_clip(clip);
    test::KnownRig k;
    const Character target = test::known_character(src.skeleton, k);
    RetargetReport rep;
    const Motion out = retarget(src, target, {}, &rep);
    CHECK(rep.feet.legs == 2);
    // Skating in leg lengths per second, so the two sizes compare.
    const double skate_s = plausibility(src).foot_skating / rep.source_body.leg_length;
    const double skate_t = plausibility(out).foot_skating / rep.target_body.leg_length;
    CHECK(skate_t <= skate_s * 1.05 + 1e-3);
    float lowest = INFINITY;
    std::vector<Eigen::Vector3f> p;
    for (int f = 0; f < out.frames; ++f) {
      forward_kinematics(out, f, p);
      for (int j : {rep.target_body.left.toe, rep.target_body.right.toe, rep.target_body.left.foot,
                    rep.target_body.right.foot})
        lowest = std::min(lowest, p[j].y());
    }
    CHECK(lowest >= rep.target_body.floor - 1e-3f * rep.target_body.leg_length);
  }
}

TEST_CASE("root motion in place moves the travel onto the root joint, or drops it", "[retarget]") {
  const Motion src = demo_clip("walk_neutral_1");
  const Character target = test::known_character(src.skeleton, {});
  RetargetOptions o;
  o.lock_feet = false;
  o.root_motion = RootMotion::InPlace;
  const Motion out = retarget(src, target, o);
  // The demo's hips are its root: the travel is dropped, the hips stay over
  // their rest spot while they still bob up and down.
  float drift = 0, bob = 0;
  for (int f = 0; f < out.frames; ++f) {
    const Eigen::Vector3f t = out.translation(f, 0), r = target.skeleton.joints[0].offset;
    drift = std::max(drift, std::hypot(t.x() - r.x(), t.z() - r.z()));
    bob = std::max(bob, std::abs(t.y() - out.translation(0, 0).y()));
  }
  CHECK(drift < 1e-3f);
  CHECK(bob > 0.1f);

  // A rig with a root joint above the hips: the root carries the travel.
  Character rooted = target;
  Skeleton& s = rooted.skeleton;
  Joint root{"root",
             -1,
             Eigen::Vector3f::Zero(),
             {Channel::Xposition, Channel::Yposition, Channel::Zposition, Channel::Zrotation,
              Channel::Xrotation, Channel::Yrotation},
             false,
             {}};
  for (auto& j : s.joints) j.parent = j.parent + 1;
  s.joints.insert(s.joints.begin(), root);
  s.joints[1].parent = 0;
  rooted.rest_rotations.insert(rooted.rest_rotations.begin(), Eigen::Quaternionf::Identity());
  rooted.inverse_bind.insert(rooted.inverse_bind.begin(), Eigen::Matrix4f::Identity());
  rooted.joint_nodes.insert(rooted.joint_nodes.begin(), -1);
  const Motion kept = retarget(
      src, rooted, {.map = std::nullopt, .root_motion = RootMotion::Keep, .lock_feet = false});
  const Motion moved = retarget(src, rooted, o);
  for (int f = 0; f < moved.frames; f += 7) {
    std::vector<Eigen::Vector3f> a, b;
    forward_kinematics(kept, f, a);
    forward_kinematics(moved, f, b);
    CHECK((a[1] - b[1]).norm() < 1e-3f);                   // the hips end where they were
    CHECK(std::abs(moved.translation(f, 0).y()) < 1e-4f);  // the root stays on the ground
  }
  CHECK((moved.translation(moved.frames - 1, 0) - moved.translation(0, 0)).norm() > 10.0f);
}

TEST_CASE("joint map files round-trip and name what is wrong", "[retarget]") {
  const Skeleton demo = demo_skeleton();
  const Character c = test::known_character(demo, {});
  const JointMap m = match_joints(demo, find_body(demo, identity_rest(demo).rotations, "demo"),
                                  c.skeleton, find_body(c.skeleton, c.rest_rotations, "c"));
  const std::string text = joint_map_json(m, demo, c.skeleton);
  CHECK(text.find("\"mixamorig:LeftUpLeg\"") != std::string::npos);
  const JointMap back = parse_joint_map(text, "map.json", demo, c.skeleton);
  REQUIRE(back.pairs.size() == m.pairs.size());
  for (size_t i = 0; i < m.pairs.size(); ++i) {
    CHECK(back.pairs[i].source == m.pairs[i].source);
    CHECK(back.pairs[i].target == m.pairs[i].target);
  }
  CHECK_THROWS_WITH(
      parse_joint_map(
          R"({"format": "saae-joint-map", "pairs": [{"source": "Hips", "target": "nope"}]})",
          "fix.json", demo, c.skeleton),
      Catch::Contains("fix.json: pair 1") && Catch::Contains("'nope'"));
  CHECK_THROWS_WITH(
      parse_joint_map(
          R"({"format": "saae-joint-map", "pairs": [{"source": "Hips", "target": "mixamorig:Hips"},
                                      {"source": "Spine", "target": "mixamorig:Hips"}]})",
          "twice.json", demo, c.skeleton),
      Catch::Contains("twice.json: pair 2") && Catch::Contains("already driven"));
  CHECK_THROWS_WITH(parse_joint_map("{", "broken.json", demo, c.skeleton),
                    Catch::Contains("broken.json"));
}
