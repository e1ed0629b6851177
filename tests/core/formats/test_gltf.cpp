// Tests of core/formats/gltf.h: export structure, import sampling, round trips, bad
// input, and (when Node and tools/node are installed) the Khronos validator
// and three.js's GLTFLoader on real exports, and (when blender is on PATH)
// Blender's own glTF importer.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/formats/bvh.h"
#include "core/formats/gltf.h"
#include "core/motion/bone_mesh.h"
#include "core/motion/kinematics.h"
#include "tests/core/bvh_fixtures.h"
#include "tests/core/node_tools.h"
#include "tests/test_paths.h"

using namespace saae;
using nlohmann::json;

namespace {

const std::vector<Channel> kRootChannels{Channel::Xposition, Channel::Yposition,
                                         Channel::Zposition, Channel::Zrotation,
                                         Channel::Xrotation, Channel::Yrotation};

std::vector<Channel> rotations(const char* order) {
  std::vector<Channel> c;
  for (const char* p = order; *p; ++p) c.push_back(static_cast<Channel>(3 + (*p - 'X')));
  return c;
}

// A small body in centimetres: a root, a spine, a head with an End Site, two
// arms and a leg, with rotation orders ZXY, XYZ, YZX, ZYX, YXZ and XZY, a
// moving root and one non-root joint whose translation moves (position
// channels below the root, as some exporters write).
Motion synthetic_motion(int frames = 24) {
  Skeleton s;
  s.joints.push_back({"Hips", -1, {0, 95, 0}, kRootChannels});
  s.joints.push_back({"Spine", 0, {0, 12, -1}, rotations("XYZ")});
  s.joints.push_back({"Head", 1, {0, 45, 2}, rotations("YZX"), true, {0, 18, 0}});
  s.joints.push_back({"LeftArm", 1, {18, 38, 0}, rotations("ZYX")});
  s.joints.push_back({"LeftHand", 3, {52, 0, 0}, rotations("YXZ"), true, {9, 0, 0}});
  std::vector<Channel> slide{Channel::Xposition, Channel::Yposition, Channel::Zposition};
  for (Channel c : rotations("XZY")) slide.push_back(c);
  s.joints.push_back({"RightArm", 1, {-18, 38, 0}, slide});
  s.joints.push_back({"RightLeg", 0, {-9, -4, 0}, rotations("ZXY")});
  s.joints.push_back({"RightFoot", 6, {0, -88, 3}, rotations("ZXY"), true, {0, -4, 14}});
  Motion m = make_rest_motion(s, frames, 1.0f / 30.0f);
  for (int f = 0; f < frames; ++f) {
    const float t = f / 30.0f;
    m.translation(f, 0) = {40.0f * t, 95.0f + 3.0f * std::sin(6.0f * t), -20.0f * t};
    m.translation(f, 5) =
        s.joints[5].offset + Eigen::Vector3f(0, 2.0f * std::sin(5.0f * t), 1.0f * t);
    for (int j = 0; j < s.joint_count(); ++j) {
      const float a = 35.0f * std::sin(2.0f * t + j), b = 50.0f * std::cos(3.0f * t + 0.5f * j),
                  c = 170.0f * std::sin(1.3f * t + 0.2f * j);
      m.rotation(f, j) = euler_to_quat({a, b, c}, s.rotation_order(j));
    }
  }
  return m;
}

void check_positions_match(const Motion& source, float scale, const Motion& loaded, float tol) {
  REQUIRE(loaded.frames == source.frames);
  REQUIRE(loaded.joint_count() == source.joint_count());
  const auto want = world_positions(source);
  const auto got = world_positions(loaded);
  float worst = 0;
  for (size_t i = 0; i < want.size(); ++i)
    worst = std::max(worst, (want[i] * scale - got[i]).norm());
  INFO("largest joint position error " << worst << " m");
  CHECK(worst < tol);
}

// BVH text -> glTF -> BVH text, through files, with the lossless BVH layout
// (the conventional one flattens varying non-root translations on purpose).
Motion bvh_gltf_bvh(const Motion& src, const std::filesystem::path& dir, const std::string& stem) {
  const std::string glb = (dir / (stem + ".glb")).string();
  save_gltf(glb, src);
  BvhWriteOptions keep;
  keep.keep_varying_positions = true;
  const std::string bvh = (dir / (stem + "-back.bvh")).string();
  save_bvh(bvh, load_gltf(glb), keep);
  return load_bvh(bvh).motion;
}

float end_site_error(const Motion& src, float scale, const Motion& back) {
  float worst = 0;
  std::vector<Eigen::Vector3f> p1, p2;
  std::vector<Eigen::Quaternionf> r1, r2;
  for (int f = 0; f < src.frames; ++f) {
    forward_kinematics(src, f, p1, &r1);
    forward_kinematics(back, f, p2, &r2);
    for (int j = 0; j < src.joint_count(); ++j)
      if (src.skeleton.joints[j].has_end_site)
        worst = std::max(
            worst, (end_site_position(src, j, p1, r1) * scale - end_site_position(back, j, p2, r2))
                       .norm());
  }
  return worst;
}

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

// Binary data for hand-written files: little-endian floats.
struct Bin {
  std::string bytes;
  size_t add(const std::vector<float>& v) {
    const size_t at = bytes.size();
    bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
    return at;
  }
};

using test::node_tools_missing;
using test::run_node;

}  // namespace

TEST_CASE("glTF units come from the skeleton's size or the scale given", "[gltf]") {
  const Motion m = synthetic_motion(2);
  CHECK(skeleton_extent(m.skeleton) == Approx(45 + 18 + 12 + 4 + 88 + 4).margin(1e-3));
  CHECK(detect_source_units(m.skeleton).name == "centimetres");
  CHECK(detect_source_units(m.skeleton).scale == Approx(0.01f));
  Skeleton metres = m.skeleton;
  for (Joint& j : metres.joints) j.offset *= 0.01f, j.end_site *= 0.01f;
  CHECK(detect_source_units(metres).name == "metres");
  CHECK(units_for_scale(0.0254f).name == "inches");
  CHECK(units_for_scale(0.5f).name == "custom");
}

TEST_CASE("glTF export has a skin, an animation and a skinned body as the spec requires",
          "[gltf]") {
  const Motion m = synthetic_motion();
  const auto dir = test::scratch_dir("gltf-structure");
  const std::string path = (dir / "clip.gltf").string();
  save_gltf(path, m);
  const json g = json::parse(read_file(path));
  const int J = m.joint_count();

  CHECK(g["asset"]["version"] == "2.0");
  CHECK(g["asset"]["extras"]["source_units"] == "centimetres");
  CHECK(g["asset"]["extras"]["scale"].get<double>() == Approx(0.01));
  const std::string uri = g["buffers"][0]["uri"];
  CHECK(uri.rfind("data:application/octet-stream;base64,", 0) == 0);

  // Joints are nodes 0..J-1 in the rest pose, in metres, with the BVH layout in extras.
  REQUIRE(g["skins"].size() == 1);
  CHECK(g["skins"][0]["joints"].size() == static_cast<size_t>(J));
  CHECK(g["nodes"][4]["name"] == "LeftHand");
  CHECK(g["nodes"][4]["translation"][0].get<double>() == Approx(0.52));
  CHECK(g["nodes"][4]["extras"]["bvh"]["end_site"][0].get<double>() == Approx(0.09));
  CHECK(g["nodes"][2]["extras"]["bvh"]["channels"][0] == "Yrotation");

  // One animation: rotation on every joint, translation on the root and on
  // RightArm (the one joint whose translation moves), times 0..(F-1)/30 s.
  REQUIRE(g["animations"].size() == 1);
  int rotations = 0;
  std::vector<int> moved;
  for (const auto& ch : g["animations"][0]["channels"]) {
    if (ch["target"]["path"] == "rotation") ++rotations;
    if (ch["target"]["path"] == "translation") moved.push_back(ch["target"]["node"]);
  }
  CHECK(rotations == J);
  CHECK(moved == std::vector<int>{0, 5});
  const auto& sampler = g["animations"][0]["samplers"][0];
  CHECK(sampler["interpolation"] == "LINEAR");
  const auto& times = g["accessors"][sampler["input"].get<int>()];
  CHECK(times["count"] == m.frames);
  CHECK(times["min"][0].get<double>() == 0.0);
  CHECK(times["max"][0].get<double>() == Approx((m.frames - 1) / 30.0).epsilon(1e-6));

  // The body mesh: a few hundred vertices with skinning attributes and bounds.
  const auto& prim = g["meshes"][0]["primitives"][0];
  for (const char* a : {"POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"})
    CHECK(prim["attributes"].contains(a));
  const auto& position = g["accessors"][prim["attributes"]["POSITION"].get<int>()];
  CHECK(position["count"].get<int>() > 100);
  CHECK(position["count"].get<int>() < 1000);
  // The rest pose spans the foot End Site (-1 cm) to the head End Site (1.70 m).
  CHECK(position["min"][1].get<double>() == Approx(-0.01).margin(1e-6));
  CHECK(position["max"][1].get<double>() == Approx(1.70).margin(1e-6));
  CHECK(g["nodes"][J]["skin"] == 0);
  CHECK(g["nodes"][J]["mesh"] == 0);
}

TEST_CASE("glTF export then import keeps every joint's world position, as GLB and as JSON",
          "[gltf]") {
  const Motion m = synthetic_motion();
  const auto dir = test::scratch_dir("gltf-roundtrip");
  for (const char* name : {"clip.glb", "clip.gltf"}) {
    INFO(name);
    const std::string path = (dir / name).string();
    save_gltf(path, m);
    const Motion back = load_gltf(path);
    check_positions_match(m, 0.01f, back, 1e-5f);
    CHECK(back.frame_time == Approx(m.frame_time).epsilon(1e-6));
    // The BVH layout, names and End Sites come back (in metres).
    for (int j = 0; j < m.joint_count(); ++j) {
      CHECK(back.skeleton.joints[j].name == m.skeleton.joints[j].name);
      CHECK(back.skeleton.joints[j].parent == m.skeleton.joints[j].parent);
      CHECK(back.skeleton.joints[j].channels == m.skeleton.joints[j].channels);
      CHECK(back.skeleton.joints[j].has_end_site == m.skeleton.joints[j].has_end_site);
      CHECK((back.skeleton.joints[j].end_site - 0.01f * m.skeleton.joints[j].end_site).norm() <
            1e-6f);
    }
  }
  // An explicit scale wins over detection, and is stated in the file.
  const std::string inches = (dir / "inches.glb").string();
  save_gltf(inches, m, {.scale = 0.0254f});
  check_positions_match(m, 0.0254f, load_gltf(inches), 1e-5f);
  CHECK(inspect_gltf(inches).source_units == "inches");
}

TEST_CASE("glTF import samples LINEAR, STEP and CUBICSPLINE tracks and bakes an Armature node",
          "[gltf]") {
  // A Blender-like file written by hand: an "Armature" node (moved, turned 90
  // degrees about X, scaled to centimetres) above a hip -> knee -> foot skin.
  const auto dir = test::scratch_dir("gltf-sampling");
  Bin bin;
  std::vector<float> t11, hip_t;
  for (int k = 0; k <= 10; ++k) {
    t11.push_back(k * 0.1f);
    hip_t.insert(hip_t.end(), {10.0f * k * 0.1f, 100.0f, 0.0f});
  }
  const float h = std::sqrt(0.5f);
  const size_t o_t11 = bin.add(t11), o_hip_t = bin.add(hip_t);
  const size_t o_t2 = bin.add({0.0f, 0.5f}), o_hip_r = bin.add({0, 0, 0, 1, 0, h, 0, h});
  const size_t o_t01 = bin.add({0.0f, 1.0f});
  // CUBICSPLINE keys: (in-tangent, value, out-tangent) each; zero tangents.
  const size_t o_knee_r =
      bin.add({0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, h, 0, 0, h, 0, 0, 0, 0});
  // A CUBICSPLINE translation over 2 s with non-zero tangents (scaled by the
  // key interval, per the spec).
  const size_t o_t02 = bin.add({0.0f, 2.0f});
  const size_t o_knee_t = bin.add({0, 0, 0, 0, -50, 0, 10, 0, 0, 0, 0, -20, 0, -50, 0, 0, 0, 0});
  write_bytes(dir / "anim.bin", bin.bytes);
  auto view = [](size_t offset, size_t bytes) {
    return json{{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}};
  };
  auto acc = [](int v, int count, const char* type, double last_time = -1) {
    json a{{"bufferView", v}, {"componentType", 5126}, {"count", count}, {"type", type}};
    if (last_time >= 0) a["min"] = {0.0}, a["max"] = {last_time};  // key times need bounds
    return a;
  };
  json g = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes",
       {{{"name", "Armature"},
         {"translation", {1, 0, 0}},
         {"rotation", {h, 0, 0, h}},
         {"scale", {0.01, 0.01, 0.01}},
         {"children", {1}}},
        {{"name", "hip"}, {"translation", {0, 100, 0}}, {"children", {2}}},
        {{"name", "knee"}, {"translation", {0, -50, 0}}, {"children", {3}}},
        {{"name", "foot"}, {"translation", {0, 0, 20}}}}},
      {"skins", {{{"joints", {1, 2, 3}}}}},
      {"buffers", {{{"uri", "anim.bin"}, {"byteLength", bin.bytes.size()}}}},
      {"bufferViews",
       {view(o_t11, 44), view(o_hip_t, 132), view(o_t2, 8), view(o_hip_r, 32), view(o_t01, 8),
        view(o_knee_r, 96), view(o_t02, 8), view(o_knee_t, 72)}},
      {"accessors",
       {acc(0, 11, "SCALAR", 1.0), acc(1, 11, "VEC3"), acc(2, 2, "SCALAR", 0.5), acc(3, 2, "VEC4"),
        acc(4, 2, "SCALAR", 1.0), acc(5, 6, "VEC4"), acc(6, 2, "SCALAR", 2.0), acc(7, 6, "VEC3")}},
      {"animations",
       {{{"channels",
          {{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}},
           {{"sampler", 1}, {"target", {{"node", 1}, {"path", "rotation"}}}},
           {{"sampler", 2}, {"target", {{"node", 2}, {"path", "rotation"}}}},
           {{"sampler", 3}, {"target", {{"node", 2}, {"path", "translation"}}}}}},
         {"samplers",
          {{{"input", 0}, {"output", 1}, {"interpolation", "LINEAR"}},
           {{"input", 2}, {"output", 3}, {"interpolation", "STEP"}},
           {{"input", 4}, {"output", 5}, {"interpolation", "CUBICSPLINE"}},
           {{"input", 6}, {"output", 7}, {"interpolation", "CUBICSPLINE"}}}}}}}};
  write_bytes(dir / "walk.gltf", g.dump());
  const Motion m = load_gltf((dir / "walk.gltf").string());

  REQUIRE(m.joint_count() == 3);
  CHECK(m.skeleton.joints[0].name == "hip");
  CHECK(m.skeleton.joints[2].parent == 1);
  CHECK(m.frames == 21);  // keys every 0.1 s -> 10 fps, over 2 s
  CHECK(m.fps() == Approx(10.0f));
  const Eigen::Quaterniond arm(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  std::vector<Eigen::Vector3f> pos;
  for (int f = 0; f < m.frames; ++f) {
    const double t = f * 0.1;
    const Eigen::Vector3d hip_local(10.0 * std::min(t, 1.0), 100, 0);  // held after its last key
    // Hermite basis on u = t / 2 with tangents times the 2 s interval.
    const double u = t / 2;
    const Eigen::Vector3d knee_local = Eigen::Vector3d(0, -50, 0) +
                                       (u * u * u - 2 * u * u + u) * 2 * Eigen::Vector3d(10, 0, 0) +
                                       (u * u * u - u * u) * 2 * Eigen::Vector3d(0, 0, -20);
    const Eigen::Quaterniond hip_rot =
        t >= 0.5 ? Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()))
                 : Eigen::Quaterniond::Identity();
    // Hermite with zero tangents: weight 3u^2 - 2u^3 on the second key, then normalised.
    const double tc = std::min(t, 1.0);
    const double w = 3 * tc * tc - 2 * tc * tc * tc;
    Eigen::Quaterniond knee_rot(1 - w + w * h, w * h, 0, 0);
    knee_rot.normalize();
    const Eigen::Vector3d knee = hip_local + hip_rot * knee_local;
    const Eigen::Vector3d foot = knee + hip_rot * (knee_rot * Eigen::Vector3d(0, 0, 20));
    auto world = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
      return Eigen::Vector3d(1, 0, 0) + 0.01 * (arm * p);
    };
    forward_kinematics(m, f, pos);
    INFO("frame " << f);
    CHECK((pos[0].cast<double>() - world(hip_local)).norm() < 1e-5);
    CHECK((pos[1].cast<double>() - world(knee)).norm() < 1e-5);
    CHECK((pos[2].cast<double>() - world(foot)).norm() < 1e-5);
  }
  // A given rate resamples the same curves.
  const Motion m40 = load_gltf((dir / "walk.gltf").string(), {.fps = 40});
  CHECK(m40.frames == 81);
  forward_kinematics(m40, 4, pos);  // t = 0.1 s, hip at x = 1 cm before the Armature
  CHECK((pos[0].cast<double>() -
         (Eigen::Vector3d(1, 0, 0) + 0.01 * (arm * Eigen::Vector3d(1, 100, 0))))
            .norm() < 1e-5);
}

TEST_CASE("glTF import refuses bad files with a message naming the file", "[gltf]") {
  const auto dir = test::scratch_dir("gltf-bad");
  const std::string good = (dir / "good.glb").string();
  save_gltf(good, synthetic_motion(4));
  const std::string bytes = read_file(good);
  auto refused = [&](const std::string& name, const std::string& content, const std::string& says) {
    const std::string path = (dir / name).string();
    write_bytes(path, content);
    const std::string e = error_of([&] { load_gltf(path); });
    INFO(e);
    CHECK(e.find(path) != std::string::npos);
    CHECK(e.find(says) != std::string::npos);
  };
  refused("truncated.glb", bytes.substr(0, bytes.size() / 2), "truncated GLB");
  refused("cut-short.glb", bytes.substr(0, 10), "truncated GLB");
  refused("magic.glb", "glTX" + bytes.substr(4), "magic");
  refused("json.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [",
          "not a readable glTF file");
  refused("empty.gltf", "", "empty");
  // GLB with a BIN chunk shorter than the buffer it declares.
  std::string short_bin = bytes;
  const std::uint32_t json_len = static_cast<unsigned char>(bytes[12]) |
                                 (static_cast<unsigned char>(bytes[13]) << 8) |
                                 (static_cast<unsigned char>(bytes[14]) << 16);
  short_bin.resize(20 + json_len);  // drop the BIN chunk entirely
  const std::uint32_t total = static_cast<std::uint32_t>(short_bin.size());
  for (int k = 0; k < 4; ++k) short_bin[8 + k] = static_cast<char>((total >> (8 * k)) & 0xff);
  refused("nobin.glb", short_bin, "not a readable glTF file");

  const json asset = {{"version", "2.0"}};
  const json nodes = {{{"name", "a"}, {"children", {1}}},
                      {{"name", "b"}, {"translation", {0, 1, 0}}}};
  refused(
      "missing-buffer.gltf",
      json{{"asset", asset}, {"buffers", {{{"uri", "nowhere.bin"}, {"byteLength", 64}}}}}.dump(),
      "not a readable glTF file");
  refused("static.gltf", json{{"asset", asset}, {"nodes", nodes}}.dump(), "no skin");
  refused("no-anim.gltf",
          json{{"asset", asset}, {"nodes", nodes}, {"skins", {{{"joints", {0, 1}}}}}}.dump(),
          "no animation");
  // An accessor that claims more keys than its bufferView holds.
  Bin bin;
  bin.add({0.0f, 1.0f});
  bin.add({0, 0, 0, 1, 0, 0, 0, 1});
  write_bytes(dir / "short.bin", bin.bytes);
  const json anim = {
      {"channels", {{{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}}}},
      {"samplers", {{{"input", 0}, {"output", 1}}}}};
  refused("overrun.gltf",
          json{{"asset", asset},
               {"nodes", nodes},
               {"skins", {{{"joints", {0, 1}}}}},
               {"buffers", {{{"uri", "short.bin"}, {"byteLength", 40}}}},
               {"bufferViews",
                {{{"buffer", 0}, {"byteLength", 8}},
                 {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 32}}}},
               {"accessors",
                {{{"bufferView", 0},
                  {"componentType", 5126},
                  {"count", 2},
                  {"type", "SCALAR"},
                  {"min", {0}},
                  {"max", {1}}},
                 {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "VEC4"}}}},
               {"animations", {anim}}}
              .dump(),
          "runs past the end");
}

TEST_CASE("glTF export refuses what it cannot write and leaves the old file intact", "[gltf]") {
  const auto dir = test::scratch_dir("gltf-export-bad");
  const std::string path = (dir / "clip.glb").string();
  save_gltf(path, synthetic_motion(3));
  const std::string before = read_file(path);
  Motion empty = synthetic_motion(3);
  empty.frames = 0;
  empty.rotations.clear();
  empty.translations.clear();
  CHECK(error_of([&] { save_gltf(path, empty); }).find("no frames") != std::string::npos);
  CHECK(error_of([&] {
          save_gltf((dir / "clip.fbx").string(), synthetic_motion(3));
        }).find(".glb or .gltf") != std::string::npos);
  CHECK(read_file(path) == before);
  CHECK(std::distance(std::filesystem::directory_iterator(dir),
                      std::filesystem::directory_iterator()) == 1);
}

TEST_CASE("glTF exports pass the Khronos glTF validator with no errors or warnings",
          "[gltf][node]") {
  const std::string missing = node_tools_missing("gltf-validator");
  if (!missing.empty()) SAAE_SKIP(missing);
  const auto dir = test::scratch_dir("gltf-validator");
  const Motion m = synthetic_motion();
  for (const char* name : {"clip.glb", "clip.gltf"}) {
    const auto path = dir / name;
    save_gltf(path.string(), m);
    const json report =
        json::parse(run_node("validate.mjs", path, dir / (std::string(name) + ".json")));
    INFO(name << ": " << report["issues"].dump(2));
    CHECK(report["issues"]["numErrors"] == 0);
    CHECK(report["issues"]["numWarnings"] == 0);
    CHECK(report["info"]["animationCount"] == 1);
    CHECK(report["info"]["hasSkins"] == true);
  }
}

TEST_CASE("three.js GLTFLoader reads an export with every bone, the whole clip and the right pose",
          "[gltf][node]") {
  const std::string missing = node_tools_missing("three");
  if (!missing.empty()) SAAE_SKIP(missing);
  const auto dir = test::scratch_dir("gltf-three");
  const Motion m = synthetic_motion();
  const auto path = dir / "clip.glb";
  save_gltf(path.string(), m);
  // Played to frame 15 (0.5 s), three.js must pose the bones where our
  // forward kinematics puts the joints, and skin every vertex rigidly with
  // its bone: this checks the inverse bind matrices and weights as an engine
  // reads them, which the validator does not.
  const int frame = 15;
  const json r = json::parse(run_node("three-check.mjs", path, dir / "three.json", "0.5"));
  std::vector<Eigen::Vector3f> pos;
  std::vector<Eigen::Quaternionf> rot;
  forward_kinematics(m, frame, pos, &rot);
  REQUIRE(r["bones_world"].size() == static_cast<size_t>(m.joint_count()));
  for (int j = 0; j < m.joint_count(); ++j) {
    const auto& b = r["bones_world"][j];
    INFO("bone " << j);
    CHECK(
        (Eigen::Vector3f(b[0].get<float>(), b[1].get<float>(), b[2].get<float>()) - 0.01f * pos[j])
            .norm() < 1e-5f);
  }
  const BoneMesh mesh = make_bone_mesh(m.skeleton, 0.01f, skeleton_extent(m.skeleton));
  const auto rest = rest_world_positions(m.skeleton, 0.01f);
  REQUIRE(r["skinned"].size() == mesh.positions.size());
  float worst = 0;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const int j = mesh.joints[i][0];
    const Eigen::Vector3f want = rot[j] * (mesh.positions[i] - rest[j]) + 0.01f * pos[j];
    const auto& v = r["skinned"][i];
    worst = std::max(
        worst,
        (Eigen::Vector3f(v[0].get<float>(), v[1].get<float>(), v[2].get<float>()) - want).norm());
  }
  CHECK(worst < 1e-5f);
  CHECK(r["bones"] == m.joint_count());
  CHECK(r["bone_names"][4] == "LeftHand");
  CHECK(r["clips"] == 1);
  CHECK(r["duration"].get<double>() == Approx((m.frames - 1) * m.frame_time).epsilon(1e-5));
  CHECK(r["tracks"] == m.joint_count() + 2);  // a rotation per joint, two translations
  CHECK(r["keys"] == m.frames);
  CHECK(r["vertices"].get<int>() > 100);
}

TEST_CASE("BVH -> glTF -> BVH keeps world positions in metres for every rotation order and dialect",
          "[gltf][bvh]") {
  const auto dir = test::scratch_dir("gltf-bvh-roundtrip");
  std::vector<test::DialectOptions> variants(3);
  variants[1].root_positions = false;
  variants[1].end_sites = false;
  variants[2].frame_time = ".0083333";
  variants[2].frames = 9;
  for (size_t i = 0; i < variants.size(); ++i) {
    INFO("dialect variant " << i);
    const Motion src = parse_bvh(test::dialect_bvh(variants[i]), "dialect.bvh").motion;
    const float scale = detect_source_units(src.skeleton).scale;
    const Motion back = bvh_gltf_bvh(src, dir, "dialect" + std::to_string(i));
    check_positions_match(src, scale, back, 1e-3f);
    CHECK(end_site_error(src, scale, back) < 1e-3f);
    CHECK(back.frame_time == Approx(src.frame_time).epsilon(1e-6));
    for (int j = 0; j < src.joint_count(); ++j)
      CHECK(back.skeleton.rotation_order(j) == src.skeleton.rotation_order(j));
  }
  // The centimetre body with six rotation orders, written as BVH first.
  BvhWriteOptions keep;
  keep.keep_varying_positions = true;
  const Motion body = parse_bvh(write_bvh(synthetic_motion(), keep).text, "body.bvh").motion;
  const Motion back = bvh_gltf_bvh(body, dir, "body");
  check_positions_match(body, 0.01f, back, 1e-3f);
  CHECK(end_site_error(body, 0.01f, back) < 1e-3f);
}

TEST_CASE("BVH -> glTF -> BVH on real Bandai-Namco clips keeps positions within a millimetre",
          "[gltf][bvh][shared]") {
  if (!test::have_bandai()) SAAE_SKIP("../shared/data/bandai-namco is absent");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(test::bandai_dir(1) / "data"))
    if (e.path().extension() == ".bvh") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 2);
  const auto dir = test::scratch_dir("gltf-bandai");
  for (size_t i : {size_t(0), files.size() - 1}) {
    INFO(files[i].string());
    const Motion src = load_bvh(files[i].string()).motion;
    CHECK(detect_source_units(src.skeleton).name == "centimetres");
    const Motion back = bvh_gltf_bvh(src, dir, "clip" + std::to_string(i));
    check_positions_match(src, 0.01f, back, 1e-3f);
    CHECK(back.frame_time == src.frame_time);
  }
}

TEST_CASE("bone mesh: an outward-facing octahedron per bone, rigidly weighted, no giant root bone",
          "[gltf]") {
  Skeleton s;
  s.joints.push_back({"ground", -1, {0, 0, 0}, kRootChannels});
  s.joints.push_back(
      {"Hips", 0, {0, 94, -452}, kRootChannels});  // a root far from the body, as in Bandai-Namco
  s.joints.push_back({"Spine", 1, {0, 40, 0}, rotations("ZXY")});
  s.joints.push_back({"Head", 2, {0, 30, 0}, rotations("ZXY"), true, {0, 20, 0}});
  s.joints.push_back({"Leg", 1, {10, -90, 0}, rotations("ZXY"), true, {0, 0, 0}});  // zero End Site
  const BoneMesh mesh = make_bone_mesh(s, 0.01f, skeleton_extent(s));
  // Hips->Spine, Spine->Head, Hips->Leg and Head's End Site; not ground->Hips.
  REQUIRE(mesh.positions.size() == 4 * 24);
  CHECK(mesh.indices.size() == mesh.positions.size());
  const auto rest = rest_world_positions(s, 0.01f);
  CHECK(rest[3].y() == Approx(1.64f));
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    CHECK(mesh.weights[i] == std::array<float, 4>{1, 0, 0, 0});
    CHECK(mesh.joints[i][0] >= 1);  // every bone hangs from Hips or below
    CHECK(std::abs(mesh.normals[i].norm() - 1.0f) < 1e-5f);
  }
  // Counter-clockwise winding seen from outside: the geometric normal of
  // every triangle agrees with its stored normal and leaves the bone's axis.
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    const Eigen::Vector3f& a = mesh.positions[mesh.indices[t]];
    const Eigen::Vector3f& b = mesh.positions[mesh.indices[t + 1]];
    const Eigen::Vector3f& c = mesh.positions[mesh.indices[t + 2]];
    const Eigen::Vector3f n = (b - a).cross(c - a).normalized();
    CHECK(n.dot(mesh.normals[mesh.indices[t]]) > 0.999f);
    // Each bone is 24 vertices in a row; their mean lies inside the convex bone.
    Eigen::Vector3f inside = Eigen::Vector3f::Zero();
    for (size_t k = t / 24 * 24; k < t / 24 * 24 + 24; ++k) inside += mesh.positions[k] / 24.0f;
    CHECK(n.dot((a + b + c) / 3.0f - inside) > 0);
  }
}

TEST_CASE(
    "glTF import takes the nodes between skin joints, in parent-first order, and decomposes "
    "matrices",
    "[gltf]") {
  // The skin lists the foot before the hip and leaves out the knee between
  // them; the hip's rest transform is a matrix (90 degrees about Z, moved).
  const auto dir = test::scratch_dir("gltf-closure");
  Bin bin;
  bin.add({0.0f, 1.0f});
  bin.add({0, 0, 0, 1, 0, 0, 0, 1});
  write_bytes(dir / "pose.bin", bin.bytes);
  const json hip_matrix = {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0.5, 1.0, 0, 1};  // column-major
  const json g = {
      {"asset", {{"version", "2.0"}}},
      {"nodes",
       {{{"name", "hip"}, {"matrix", hip_matrix}, {"children", {1}}},
        {{"name", "knee"}, {"translation", {0.4, 0, 0}}, {"children", {2}}},
        {{"name", "foot"}, {"translation", {0.4, 0, 0}}},
        {{"name", "body"}, {"children", {0}}}}},
      {"skins", {{{"joints", {2, 0}}}}},
      {"buffers", {{{"uri", "pose.bin"}, {"byteLength", 40}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteLength", 8}},
        {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 32}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 2},
         {"type", "SCALAR"},
         {"min", {0}},
         {"max", {1}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", 2}, {"type", "VEC4"}}}},
      {"animations",
       {{{"channels", {{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}}}},
         {"samplers", {{{"input", 0}, {"output", 1}}}}}}}};
  write_bytes(dir / "legs.gltf", g.dump());
  const Motion m = load_gltf((dir / "legs.gltf").string());
  REQUIRE(m.joint_count() == 3);
  CHECK(m.skeleton.joints[0].name == "hip");
  CHECK(m.skeleton.joints[1].name == "knee");
  CHECK(m.skeleton.joints[2].name == "foot");
  CHECK(m.skeleton.joints[2].parent == 1);
  std::vector<Eigen::Vector3f> pos;
  forward_kinematics(m, m.frames - 1, pos);
  // The hip's +X points along world +Y: the knee is 0.4 m above it.
  CHECK((pos[0] - Eigen::Vector3f(0.5f, 1.0f, 0)).norm() < 1e-6f);
  CHECK((pos[1] - Eigen::Vector3f(0.5f, 1.4f, 0)).norm() < 1e-6f);
  CHECK((pos[2] - Eigen::Vector3f(0.5f, 1.8f, 0)).norm() < 1e-6f);
}

namespace {

// Blender on PATH and tools/blender/check_gltf.py run on `file` with the
// scene at `fps` and the pose sampled at `times`; the script's JSON report.
json run_blender_check(const std::filesystem::path& file, int fps,
                       const std::vector<double>& times) {
  std::string list;
  for (double t : times) list += (list.empty() ? "" : ",") + std::to_string(t);
  const auto out = file.parent_path() / "blender.json";
  const auto log = file.parent_path() / "blender.log";
  const std::string cmd =
      "blender -b --factory-startup --python '" +
      (std::filesystem::path(SAAE_SOURCE_DIR) / "tools/blender/check_gltf.py").string() + "' -- '" +
      file.string() + "' '" + out.string() + "' --fps " + std::to_string(fps) + " --times " + list +
      " > '" + log.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  INFO(cmd << "\n" << read_file(log.string()));
  REQUIRE(rc == 0);
  return json::parse(read_file(out.string()));
}

// What Blender's importer shows of an export of `m` (in `scale` metres per
// unit): every joint a bone, the clip's frames on whole frames 0..F-1 at its
// rate, and bone heads where our forward kinematics puts the joints at the
// first, a middle and the last frame, skinning with our joints' rotations
// (so the rest pose, bone roll and scale Blender chose change nothing a mesh
// shows). Blender is Z up: a glTF point (x, y, z) is (x, -z, y) there.
void check_in_blender(const Motion& m, float scale, const std::filesystem::path& file) {
  const int fps = static_cast<int>(std::lround(1.0 / m.frame_time));
  REQUIRE(std::abs(fps * m.frame_time - 1.0) < 1e-3);
  const std::vector<int> frames{0, m.frames / 2, m.frames - 1};
  std::vector<double> times;
  for (int f : frames) times.push_back(f / static_cast<double>(fps));
  const json r = run_blender_check(file, fps, times);
  CHECK(r["bones"] == m.joint_count());
  REQUIRE(r["bone_names"].size() == static_cast<size_t>(m.joint_count()));
  for (int j = 0; j < m.joint_count(); ++j) CHECK(r["bone_names"][j] == m.skeleton.joints[j].name);
  CHECK(r["fps"].get<double>() == fps);
  CHECK(r["actions"] == 1);
  // Key times are f * frame_time in float, so a frame lands within a
  // hundredth of a frame of its whole number.
  CHECK(r["frame_range"][0].get<double>() == Approx(0.0).margin(0.01));
  CHECK(r["frame_range"][1].get<double>() == Approx(m.frames - 1).margin(0.01));
  // The axis change as a rotation: Blender's (x, y, z) = C * glTF's.
  Eigen::Matrix3f C;
  C << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  float worst = 0, worst_rot = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    std::vector<Eigen::Vector3f> pos;
    std::vector<Eigen::Quaternionf> rot;
    forward_kinematics(m, frames[k], pos, &rot);
    const json& heads = r["samples"][k]["heads"];
    const json& deforms = r["samples"][k]["deform_rotations"];
    REQUIRE(heads.size() == pos.size());
    REQUIRE(deforms.size() == pos.size());
    for (size_t j = 0; j < pos.size(); ++j) {
      const Eigen::Vector3f want = C * (scale * pos[j]);
      const Eigen::Vector3f got(heads[j][0].get<float>(), heads[j][1].get<float>(),
                                heads[j][2].get<float>());
      worst = std::max(worst, (got - want).norm());
      // Our rest pose has no rotations, so a bone's skinning rotation is its
      // joint's world rotation, seen in Blender's axes.
      const Eigen::Matrix3f want_rot = C * rot[j].toRotationMatrix() * C.transpose();
      Eigen::Matrix3f got_rot;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) got_rot(a, b) = deforms[j][a][b].get<float>();
      worst_rot = std::max(worst_rot, (got_rot - want_rot).cwiseAbs().maxCoeff());
    }
  }
  // The skinned body as Blender shows it on the middle frame: every vertex of
  // ours where Blender has one (the importer may order or split vertices
  // differently, so each is matched to Blender's nearest).
  float worst_vertex = 0;
  {
    const int f = frames[1];
    std::vector<Eigen::Vector3f> pos;
    std::vector<Eigen::Quaternionf> rot;
    forward_kinematics(m, f, pos, &rot);
    const BoneMesh mesh = make_bone_mesh(m.skeleton, scale, skeleton_extent(m.skeleton));
    const auto rest = rest_world_positions(m.skeleton, scale);
    std::vector<Eigen::Vector3f> got;
    for (const auto& v : r["samples"][1]["vertices"])
      got.emplace_back(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
    CHECK(got.size() >= mesh.positions.size() / 2);
    REQUIRE(!got.empty());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      const int j = mesh.joints[i][0];
      const Eigen::Vector3f want = C * (rot[j] * (mesh.positions[i] - rest[j]) + scale * pos[j]);
      float nearest = std::numeric_limits<float>::max();
      for (const Eigen::Vector3f& g : got) nearest = std::min(nearest, (g - want).norm());
      worst_vertex = std::max(worst_vertex, nearest);
    }
  }
  INFO("largest bone head error in Blender " << worst << " m, largest deform rotation entry error "
                                             << worst_rot << ", largest skinned vertex error "
                                             << worst_vertex << " m");
  WARN("Blender " << r["blender"].get<std::string>() << ": " << r["bones"] << " bones, frames "
                  << r["frame_range"][0] << ".." << r["frame_range"][1] << " at " << fps
                  << " fps, largest bone head error " << worst
                  << " m, largest deform rotation entry error " << worst_rot
                  << ", largest skinned vertex error " << worst_vertex << " m, "
                  << r["samples"][1]["vertices"].size() << " vertices");
  CHECK(worst < 1e-3f);
  CHECK(worst_rot < 1e-4f);
  CHECK(worst_vertex < 1e-3f);
}

bool have_blender() {
  return std::system("blender --version > /dev/null 2>&1") == 0;
}

}  // namespace

TEST_CASE(
    "Blender's glTF importer reads every bone, the clip's frames and our pose (synthetic body)",
    "[gltf][blender]") {
  if (!have_blender())
    SAAE_SKIP("blender is not on PATH (apt-get install blender to run this check)");
  const auto dir = test::scratch_dir("gltf-blender-body");
  const Motion m = synthetic_motion(31);
  const auto path = dir / "body.glb";
  save_gltf(path.string(), m);
  check_in_blender(m, 0.01f, path);
}

TEST_CASE("Blender's glTF importer reads every bone, the clip's frames and our pose (Bandai clip)",
          "[gltf][blender][shared]") {
  if (!have_blender())
    SAAE_SKIP("blender is not on PATH (apt-get install blender to run this check)");
  if (!test::have_bandai()) SAAE_SKIP("../shared/data/bandai-namco is absent");
  const auto dir = test::scratch_dir("gltf-blender-bandai");
  const Motion m =
      load_bvh((test::bandai_dir(1) / "data/dataset-1_bow_active_001.bvh").string()).motion;
  const auto path = dir / "bow.glb";
  save_gltf(path.string(), m);
  check_in_blender(m, 0.01f, path);
}
