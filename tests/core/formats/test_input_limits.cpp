// Limits that keep a hostile input from exhausting memory: every reader
// checks the sizes a file claims against what it may hold (and against the
// bytes it actually has) before it allocates, and refuses with a message.
#include <catch2/catch.hpp>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "core/formats/bvh.h"
#include "core/data/dataset.h"
#include "core/base/error.h"
#include "core/formats/gltf.h"
#include "core/motion/motion.h"

namespace {

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const saae::Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string base64(const std::string& in) {
  constexpr const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    if (i + 2 < in.size()) v |= static_cast<unsigned char>(in[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}

// A rest motion of a three-joint chain, exported as glTF JSON.
nlohmann::json small_gltf() {
  saae::Skeleton s;
  s.joints.push_back({"Hips", -1, {0, 1, 0}, {}});
  s.joints.push_back({"Spine", 0, {0, 0.2f, 0}, {}});
  s.joints.push_back({"Head", 1, {0, 0.3f, 0}, {}});
  saae::GltfExportOptions o;
  o.mesh = false;
  o.scale = 1.0f;
  return nlohmann::json::parse(saae::write_gltf(saae::make_rest_motion(s, 4, 1.0f / 30.0f), o, false));
}

// Index of a rotation channel's sampler in the first animation.
int rotation_sampler(const nlohmann::json& g) {
  for (const auto& ch : g["animations"][0]["channels"])
    if (ch["target"]["path"] == "rotation") return ch["sampler"].get<int>();
  FAIL("no rotation channel");
  return -1;
}

}  // namespace

TEST_CASE("BVH reader refuses a frame count whose joints would exceed the motion size limit", "[bvh][limits]") {
  // 300 joints but a single channel: a frame costs 2 bytes of text and 300
  // samples of memory, so the text-size check alone would let it through.
  std::string text = "HIERARCHY\nROOT J0\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n";
  for (int j = 1; j < 300; ++j) text += "JOINT J" + std::to_string(j) + "\n{\n OFFSET 0 1 0\n CHANNELS 0\n";
  for (int j = 1; j < 300; ++j) text += "}\n";
  text += "}\nMOTION\nFrames: 60000\nFrame Time: 0.01\n";
  for (int f = 0; f < 60000; ++f) text += "1\n";
  const std::string err = error_of([&] { saae::parse_bvh(text, "wide.bvh"); });
  CHECK_THAT(err, Catch::StartsWith("wide.bvh:") && Catch::Contains("frame-joint samples"));
  saae::BvhReadOptions lenient;
  lenient.lenient = true;
  CHECK_THAT(error_of([&] { saae::parse_bvh(text, "wide.bvh", lenient); }), Catch::Contains("frame-joint samples"));
  // The same file with fewer frames is fine: the limit is what refused it.
  const std::string head = text.substr(0, text.find("Frames:"));
  std::string fewer = head + "Frames: 1000\nFrame Time: 0.01\n";
  for (int f = 0; f < 1000; ++f) fewer += "1\n";
  CHECK(saae::parse_bvh(fewer, "fewer.bvh").motion.frames == 1000);
}

TEST_CASE("glTF importer refuses an accessor count the file cannot justify", "[gltf][limits]") {
  nlohmann::json g = small_gltf();
  REQUIRE_NOTHROW(saae::parse_gltf(g.dump(), "ok.gltf", "."));
  // An accessor without a bufferView costs nothing in the file.
  const int acc = g["animations"][0]["samplers"][rotation_sampler(g)]["output"].get<int>();
  g["accessors"][acc].erase("bufferView");
  g["accessors"][acc]["count"] = 1'000'000'000'000ll;
  CHECK_THAT(error_of([&] { saae::parse_gltf(g.dump(), "huge.gltf", "."); }),
             Catch::StartsWith("huge.gltf: ") && Catch::Contains("claims 1000000000000 elements"));
}

TEST_CASE("glTF importer refuses key times that would sample billions of frames", "[gltf][limits]") {
  nlohmann::json g = small_gltf();
  // Two keys, at 0 and 1e30 seconds, with identity rotations.
  std::string bin;
  auto put = [&](float v) { bin.append(reinterpret_cast<const char*>(&v), 4); };
  put(0.0f);
  put(1e30f);
  for (int k = 0; k < 2; ++k) {
    put(0), put(0), put(0), put(1);
  }
  const int buffer = static_cast<int>(g["buffers"].size());
  g["buffers"].push_back({{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}});
  const int view = static_cast<int>(g["bufferViews"].size());
  g["bufferViews"].push_back({{"buffer", buffer}, {"byteOffset", 0}, {"byteLength", bin.size()}});
  const int times = static_cast<int>(g["accessors"].size());
  g["accessors"].push_back({{"bufferView", view}, {"byteOffset", 0}, {"componentType", 5126}, {"count", 2},
                            {"type", "SCALAR"}, {"min", {0.0}}, {"max", {1e30}}});
  g["accessors"].push_back({{"bufferView", view}, {"byteOffset", 8}, {"componentType", 5126}, {"count", 2},
                            {"type", "VEC4"}});
  auto& sampler = g["animations"][0]["samplers"][rotation_sampler(g)];
  sampler["input"] = times;
  sampler["output"] = times + 1;
  CHECK_THAT(error_of([&] { saae::parse_gltf(g.dump(), "long.gltf", "."); }),
             Catch::StartsWith("long.gltf: ") && Catch::Contains("frame-joint samples"));
}

TEST_CASE("labels.csv reader refuses a file over its size limit before splitting it", "[dataset][limits]") {
  std::string text = "file,activity,emotion\na.bvh,walk,sad\n";
  CHECK(saae::parse_labels_csv(text, "labels.csv").size() == 1);
  text.resize(saae::kMaxLabelsCsvBytes + 1, '\n');
  CHECK_THAT(error_of([&] { saae::parse_labels_csv(text, "big/labels.csv"); }),
             Catch::StartsWith("big/labels.csv: ") && Catch::Contains("larger than the 64 MiB"));
}

TEST_CASE("labels.csv text parser names the line of each defect", "[dataset]") {
  const auto rows = saae::parse_labels_csv(
      "\xEF\xBB\xBF" "File,Activity,Emotion\r\n\r\n\"a, b.bvh\",walk,\"say \"\"hi\"\"\"\r\nc.bvh, run , tired\r\n",
      "x/labels.csv");
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].file == "a, b.bvh");
  CHECK(rows[0].emotion == "say \"hi\"");
  CHECK(rows[0].line == 3);
  CHECK(rows[1].activity == "run");
  CHECK(rows[1].line == 4);
  CHECK_THAT(error_of([] { saae::parse_labels_csv("file,activity\n", "l.csv"); }),
             Catch::Contains("l.csv:1: expected the header"));
  CHECK_THAT(error_of([] { saae::parse_labels_csv("file,activity,emotion\na,b\n", "l.csv"); }),
             Catch::Contains("l.csv:2: expected 3 fields"));
  CHECK_THAT(error_of([] { saae::parse_labels_csv("file,activity,emotion\n\"a,b,c\n", "l.csv"); }),
             Catch::Contains("l.csv:2: unterminated"));
  CHECK_THAT(error_of([] { saae::parse_labels_csv("file,activity,emotion\n\n", "l.csv"); }),
             Catch::Contains("no clips listed"));
}
