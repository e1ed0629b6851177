// Characters: rigs, bind poses, meshes and materials read from glTF and BVH;
// skinning on the CPU; an animated character written back as glTF.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/character/character.h"
#include "core/character/character_export.h"
#include "core/data/demo_corpus.h"
#include "core/formats/bvh.h"
#include "core/formats/gltf.h"
#include "core/motion/kinematics.h"
#include "core/retarget/retarget.h"
#include "tests/core/node_tools.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {

std::filesystem::path characters_dir() {
  return test::shared_dir() / "characters";
}
bool have_characters() {
  return std::filesystem::exists(characters_dir() / "mannequiny.glb");
}

Motion demo_walk() {
  DemoCorpusOptions o;
  o.takes = 1;
  for (auto& m : demo_motions(o))
    if (m.name == "walk_sad_1") return m.motion;
  return {};
}

// The lowest and highest skinned vertex over a clip, along Y.
std::pair<float, float> vertex_range(const Character& c, const Motion& m, int step = 5) {
  float lo = INFINITY, hi = -INFINITY;
  std::vector<Eigen::Matrix4f> skin;
  for (int f = 0; f < m.frames; f += step) {
    skinning_matrices(c, m, f, skin);
    for (const auto& mesh : c.meshes)
      for (const auto& p : skin_positions(mesh, skin))
        lo = std::min(lo, p.y()), hi = std::max(hi, p.y());
  }
  return {lo, hi};
}

}  // namespace

TEST_CASE("a motion exported as glTF reads back as a character whose bind pose skins to its mesh",
          "[character]") {
  const auto dir = test::scratch_dir("character_own_export");
  const Motion walk = demo_walk();
  const std::string path = (dir / "walk.glb").string();
  save_gltf(path, walk);
  const Character c = load_character(path);
  CHECK(c.joint_count() == walk.joint_count());
  REQUIRE(c.has_mesh());
  CHECK(c.triangle_count() > 100);
  CHECK(c.name == "walk");
  // In the bind pose every skinning matrix is the identity, so the skinned
  // vertices are the file's.
  std::vector<Eigen::Matrix4f> skin;
  skinning_matrices(c, rest_motion(c), 0, skin);
  float worst = 0;
  for (const auto& mesh : c.meshes) {
    const auto p = skin_positions(mesh, skin);
    for (size_t v = 0; v < p.size(); ++v)
      worst = std::max(worst, (p[v] - mesh.positions[v]).norm());
    for (const auto& w : mesh.weights) CHECK(w.sum() == Approx(1.0f).epsilon(1e-4));
  }
  CHECK(worst < 1e-4f);
  // The file's own motion plays on it: the same joints, frame by frame.
  const Motion again = load_gltf(path);
  REQUIRE(again.joint_count() == c.joint_count());
  for (int j = 0; j < c.joint_count(); ++j)
    CHECK(again.skeleton.joints[j].name == c.skeleton.joints[j].name);
}

TEST_CASE("load_character refuses what is not a character, naming the file", "[character]") {
  const auto dir = test::scratch_dir("character_errors");
  CHECK_THROWS_WITH(load_character((dir / "missing.glb").string()), Catch::Contains("missing.glb"));
  write_file_atomic((dir / "notes.txt").string(), "hello");
  CHECK_THROWS_WITH(load_character((dir / "notes.txt").string()),
                    Catch::Contains("notes.txt") && Catch::Contains(".glb"));
  write_file_atomic((dir / "empty.gltf").string(),
                    R"({"asset": {"version": "2.0"}, "nodes": [{"name": "a"}]})");
  CHECK_THROWS_WITH(load_character((dir / "empty.gltf").string()),
                    Catch::Contains("empty.gltf") && Catch::Contains("no skin"));
  write_file_atomic((dir / "bad.glb").string(), "glTF\x02\x00\x00\x00");
  CHECK_THROWS_WITH(load_character((dir / "bad.glb").string()), Catch::Contains("bad.glb"));
}

TEST_CASE("the shared characters load with their rigs, meshes, materials and textures",
          "[character]") {
  if (!have_characters()) SAAE_SKIP("no shared characters at " << characters_dir());
  const Character man = load_character((characters_dir() / "mannequiny.glb").string());
  CHECK(man.joint_count() >= 45);
  CHECK(man.triangle_count() > 13000);
  CHECK(man.textures.empty());
  REQUIRE(!man.meshes.empty());
  CHECK(!man.meshes[0].colors.empty());  // its colours are per vertex
  CHECK(character_height(man) == Approx(1.79f).margin(0.03f));

  const Character cesium = load_character((characters_dir() / "cesium_man.glb").string());
  CHECK(cesium.joint_count() == 19);
  REQUIRE(cesium.textures.size() == 1);
  CHECK(cesium.textures[0].mime_type == "image/jpeg");
  CHECK(cesium.textures[0].encoded.size() > 1000);
  REQUIRE(cesium.materials.size() == 1);
  CHECK(cesium.materials[0].base_color_texture == 0);
  // Its Z_UP node is baked in: it stands along +Y, about 1.5 m tall.
  const float h = character_height(cesium);
  CHECK(h > 1.3f);
  CHECK(h < 1.7f);

  const Character kay =
      load_character((characters_dir() / "kaykit_mannequin/manny_med_mod.gltf").string());
  CHECK(kay.joint_count() == 21);
  CHECK(kay.meshes.size() >= 8);
  REQUIRE(kay.textures.size() == 1);
  CHECK(kay.textures[0].encoded.size() ==
        std::filesystem::file_size(characters_dir() / "kaykit_mannequin/mannequin_texture.png"));
  CHECK(kay.materials[0].double_sided);
}

TEST_CASE("a clip on a shared character exports as a glb that keeps its mesh and plays the clip",
          "[character]") {
  if (!have_characters()) SAAE_SKIP("no shared characters at " << characters_dir());
  const auto dir = test::scratch_dir("character_export");
  const Motion walk = demo_walk();
  for (const char* file :
       {"mannequiny.glb", "cesium_man.glb", "kaykit_mannequin/manny_med_mod.gltf"}) {
    INFO(file);
    const Character c = load_character((characters_dir() / file).string());
    RetargetReport rep;
    const Motion on = retarget(walk, c, {}, &rep);
    CHECK(rep.feet.legs == 2);
    // The mesh stays on the floor: its lowest vertex over the clip is no
    // more than a centimetre under where the character's own stands at
    // rest, nor more than a few above it (a foot is down on every frame of
    // a walk), and its height is kept.
    const auto rest = vertex_range(c, rest_motion(c), 1);
    const auto moving = vertex_range(c, on, 1);
    CHECK(moving.first >= rest.first - 0.01f);
    CHECK(moving.first <= rest.first + 0.05f);
    CHECK(moving.second - moving.first <= (rest.second - rest.first) * 1.05f);
    const std::string out = (dir / (std::filesystem::path(file).stem().string() + ".glb")).string();
    save_character_gltf(out, c, on);
    const Character back = load_character(out);
    CHECK(back.joint_count() == c.joint_count());
    CHECK(back.triangle_count() == c.triangle_count());
    CHECK(back.textures.size() == c.textures.size());
    if (!c.textures.empty()) CHECK(back.textures[0].encoded == c.textures[0].encoded);
    // The animation on the file's nodes plays the retargeted clip.
    const Motion played = load_gltf(out, {.fps = walk.fps()});
    REQUIRE(played.frames == on.frames);
    float worst = 0;
    std::vector<Eigen::Vector3f> a, b;
    for (int f = 0; f < on.frames; f += 3) {
      forward_kinematics(on, f, a);
      forward_kinematics(played, f, b);
      for (size_t j = 0; j < a.size(); ++j) worst = std::max(worst, (a[j] - b[j]).norm());
    }
    CHECK(worst < 1e-3f);

    // As an engine reads it: the Khronos validator finds no error, and
    // three.js builds a skinned mesh whose vertices, played to 0.5 s, lie on
    // ours.
    if (const std::string missing = test::node_tools_missing("gltf-validator"); !missing.empty()) {
      WARN("SKIPPED the validator and three.js: " << missing);
      continue;
    }
    const nlohmann::json report =
        nlohmann::json::parse(test::run_node("validate.mjs", out, out + ".validator.json"));
    INFO(report["issues"].dump(2));
    CHECK(report["issues"]["numErrors"] == 0);
    CHECK(report["info"]["animationCount"] == 1);
    if (!test::node_tools_missing("three").empty()) continue;
    const nlohmann::json three =
        nlohmann::json::parse(test::run_node("three-check.mjs", out, out + ".three.json", "0.5"));
    CHECK(three["bones"].get<int>() > 0);
    CHECK(three["duration"].get<double>() == Approx((on.frames - 1) * on.frame_time).margin(1e-3));
    const int frame = static_cast<int>(std::lround(0.5 / on.frame_time));
    std::vector<Eigen::Matrix4f> skin;
    skinning_matrices(c, on, frame, skin);
    std::vector<Eigen::Vector3f> ours;
    for (const auto& mesh : c.meshes)
      for (const auto& p : skin_positions(mesh, skin)) ours.push_back(p);
    float far = 0;
    const auto& theirs = three["skinned"];
    for (size_t i = 0; i < theirs.size(); i += 17) {
      const Eigen::Vector3f q(theirs[i][0].get<float>(), theirs[i][1].get<float>(),
                              theirs[i][2].get<float>());
      float nearest = INFINITY;
      for (const auto& p : ours) nearest = std::min(nearest, (p - q).squaredNorm());
      far = std::max(far, std::sqrt(nearest));
    }
    CHECK(far < 0.005f);  // metres

    // Blender's own importer, where Blender is installed: the armature with
    // every joint, and the mesh as it deforms it standing on the floor at
    // its height (Blender is Z up), each second of the clip.
    if (std::system("blender --version > /dev/null 2>&1") != 0) continue;
    const std::string report_path = out + ".blender.json";
    std::string times;
    for (float t = 0; t < on.duration() - 0.1f; t += 1.0f)
      times += (times.empty() ? "" : ",") + std::to_string(t);
    const std::string cmd =
        "blender -b --factory-startup --python '" +
        (std::filesystem::path(SAAE_SOURCE_DIR) / "tools/blender/check_gltf.py").string() +
        "' -- '" + out + "' '" + report_path + "' --fps 30 --times " + times + " > '" + out +
        ".blender.log' 2>&1";
    INFO(cmd);
    REQUIRE(std::system(cmd.c_str()) == 0);
    const nlohmann::json blender = nlohmann::json::parse(read_file(report_path));
    CHECK(blender["bones"].get<int>() == c.joint_count());
    for (const auto& sample : blender["samples"]) {
      float lo = INFINITY, hi = -INFINITY;
      for (const auto& v : sample["vertices"])
        lo = std::min(lo, v[2].get<float>()), hi = std::max(hi, v[2].get<float>());
      INFO("Blender at " << sample["time"] << " s: lowest vertex " << lo << ", height " << hi - lo);
      CHECK(lo >= rest.first - 0.01f);
      CHECK(lo <= rest.first + 0.06f);
      CHECK(hi - lo == Approx(rest.second - rest.first).epsilon(0.06));
    }
  }
}

TEST_CASE("a recording retargeted onto the rig it was made for comes out as the recording",
          "[character][retarget]") {
  if (!have_characters()) SAAE_SKIP("no shared characters at " << characters_dir());
  // CesiumMan's own walk, read as a clip (its bind pose, an A-pose with bent
  // knees, from its skin) and put back on it as a character: every limb must point
  // where the recording points it, through the rest alignment, the world
  // deltas and the travel of a real rig whose bind pose is not the identity.
  const std::string file = (characters_dir() / "cesium_man.glb").string();
  const Motion walk = load_gltf(file);
  const Character source_rig = load_character(file);
  const Character target = source_rig;
  RetargetOptions o;
  o.lock_feet = false;
  RetargetReport rep;
  const Motion out = retarget(walk, RestPose{source_rig.rest_rotations}, target, o, &rep);
  CHECK(rep.map.pairs.size() == 19);
  CHECK(rep.travel_scale == Approx(1.0f).margin(1e-3));
  std::vector<double> angles, errors;
  std::vector<Eigen::Vector3f> ps, pt;
  for (int f = 0; f < walk.frames; ++f) {
    forward_kinematics(walk, f, ps);
    forward_kinematics(out, f, pt);
    for (const JointPair& a : rep.map.pairs)
      for (const JointPair& b : rep.map.pairs) {
        if (walk.skeleton.joints[b.source].parent != a.source) continue;
        const Eigen::Vector3f ds = (ps[b.source] - ps[a.source]).normalized(),
                              dt = (pt[b.target] - pt[a.target]).normalized();
        angles.push_back(std::acos(std::clamp(ds.dot(dt), -1.0f, 1.0f)) * 180.0 / M_PI);
      }
    for (const JointPair& p : rep.map.pairs)
      errors.push_back((ps[p.source] - pt[p.target]).squaredNorm());
  }
  std::sort(angles.begin(), angles.end());
  const double h = character_height(target);
  double mse = 0;
  for (double e : errors) mse += e;
  mse /= double(errors.size()) * h * h;
  WARN("limb directions against the recording: median "
       << angles[angles.size() / 2] << " deg, 95th percentile " << angles[angles.size() * 95 / 100]
       << " deg; position error / height^2: " << mse);
  CHECK(angles[angles.size() / 2] < 1.0);
  CHECK(angles[angles.size() * 95 / 100] < 3.0);
  CHECK(mse < 1e-4);
}
