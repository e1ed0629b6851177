#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/base/safetensors.h"
#include "tests/test_paths.h"

using namespace saae;

namespace {

SafetensorsData sample() {
  SafetensorsData d;
  FloatTensor w;
  w.shape = {2, 3};
  w.data = {1.5f, -2.25f, 3.0f, 0.125f, 1e-7f, -4e5f};
  d.tensors["enc.weight_ih_l0"] = w;
  FloatTensor b;
  b.shape = {3};
  b.data = {0.5f, 0.25f, -0.75f};
  d.tensors["enc.bias_ih_l0"] = b;
  FloatTensor s;  // a scalar: empty shape, one value
  s.data = {42.0f};
  d.tensors["scalar"] = s;
  d.metadata["model_kind"] = "saae";
  d.metadata["note"] = "a \"quoted\" value";
  return d;
}

std::uint64_t header_length(const std::string& bytes) {
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i)
    n |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  return n;
}

std::string error_of(const std::string& bytes, bool require_checksum = true) {
  try {
    parse_safetensors(bytes, "model.safetensors", require_checksum);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("safetensors round trip keeps names, shapes, values and metadata", "[safetensors]") {
  const SafetensorsData d = sample();
  const std::string bytes = safetensors_to_bytes(d);
  const std::uint64_t n = header_length(bytes);
  CHECK((8 + n) % 8 == 0);
  CHECK(bytes.size() == 8 + n + (6 + 3 + 1) * 4);
  CHECK(bytes[8] == '{');

  const auto dir = test::scratch_dir("safetensors_round_trip");
  const std::string path = (dir / "m.safetensors").string();
  save_safetensors(path, d);
  const SafetensorsData r = load_safetensors(path, true);
  REQUIRE(r.tensors.size() == 3);
  for (const auto& [name, t] : d.tensors) {
    REQUIRE(r.tensors.count(name) == 1);
    CHECK(r.tensors.at(name).shape == t.shape);
    CHECK(r.tensors.at(name).data == t.data);
  }
  CHECK(r.metadata.at("model_kind") == "saae");
  CHECK(r.metadata.at("note") == "a \"quoted\" value");
  CHECK(r.metadata.at(kSafetensorsChecksumKey).rfind("fnv1a64:", 0) == 0);
  // Writing what was read gives the same bytes: nothing is lost or reordered.
  CHECK(safetensors_to_bytes(r) == bytes);
}

TEST_CASE("safetensors writer refuses a tensor whose shape does not match its data",
          "[safetensors]") {
  SafetensorsData d = sample();
  d.tensors["enc.bias_ih_l0"].shape = {4};
  CHECK_THROWS_AS(safetensors_to_bytes(d), Error);
}

TEST_CASE("safetensors files are readable from Python with json and the standard library",
          "[safetensors][python]") {
  if (std::system("/usr/bin/python3 -c 'import json, struct' >/dev/null 2>&1") != 0)
    SAAE_SKIP("no /usr/bin/python3 on this machine");
  const auto dir = test::scratch_dir("safetensors_python");
  const std::string path = (dir / "m.safetensors").string();
  save_safetensors(path, sample());
  // What a PyTorch user would write without the safetensors package: numpy's
  // frombuffer where numpy is installed, the array module otherwise.
  const std::string script = (dir / "read.py").string();
  {
    std::ofstream py(script);
    py << "import json, struct, sys\n"
          "raw = open(sys.argv[1], 'rb').read()\n"
          "n = struct.unpack('<Q', raw[:8])[0]\n"
          "header = json.loads(raw[8:8 + n])\n"
          "data = raw[8 + n:]\n"
          "try:\n"
          "    import numpy\n"
          "    def floats(b): return [float(v) for v in numpy.frombuffer(b, dtype='<f4')]\n"
          "except ImportError:\n"
          "    import array\n"
          "    def floats(b):\n"
          "        a = array.array('f'); a.frombytes(b); return list(a)\n"
          "out = open(sys.argv[2], 'w')\n"
          "out.write('meta %s\\n' % header['__metadata__']['model_kind'])\n"
          "for name in sorted(k for k in header if k != '__metadata__'):\n"
          "    e = header[name]\n"
          "    b, t = e['data_offsets']\n"
          "    out.write('%s %s %s %s\\n' % (name, e['dtype'], 'x'.join(map(str, e['shape'])),\n"
          "              ' '.join(repr(v) for v in floats(data[b:t]))))\n";
  }
  const std::string out = (dir / "out.txt").string();
  REQUIRE(std::system(("/usr/bin/python3 " + script + " " + path + " " + out).c_str()) == 0);
  const std::string text = read_file(out);
  CHECK(text ==
        "meta saae\n"
        "enc.bias_ih_l0 F32 3 0.5 0.25 -0.75\n"
        "enc.weight_ih_l0 F32 2x3 1.5 -2.25 3.0 0.125 1.0000000116860974e-07 -400000.0\n"
        "scalar F32  42.0\n");
}

TEST_CASE("safetensors reader refuses every truncation of a file", "[safetensors][damage]") {
  const std::string bytes = safetensors_to_bytes(sample());
  for (std::size_t len = 0; len < bytes.size(); ++len) {
    const std::string msg = error_of(bytes.substr(0, len));
    INFO("truncated to " << len << " bytes");
    REQUIRE(!msg.empty());
    CHECK(msg.find("model.safetensors") != std::string::npos);
  }
  CHECK(error_of(bytes).empty());
  CHECK(error_of("").find("shorter than the 8-byte header length") != std::string::npos);
  CHECK(error_of(bytes.substr(0, bytes.size() - 4)).find("truncated") != std::string::npos);
}

TEST_CASE("safetensors reader finds every single bit flip", "[safetensors][damage]") {
  const std::string bytes = safetensors_to_bytes(sample());
  const std::size_t data_start = 8 + header_length(bytes);
  int checksum_failures = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string damaged = bytes;
      damaged[i] = static_cast<char>(damaged[i] ^ (1 << bit));
      const std::string msg = error_of(damaged);
      INFO("byte " << i << " bit " << bit);
      REQUIRE(!msg.empty());
      if (msg.find("checksum mismatch: the file is damaged") != std::string::npos)
        ++checksum_failures;
    }
  }
  // Every flip in the tensor data is a checksum failure, so there are at least
  // as many as data bits.
  CHECK(checksum_failures >= static_cast<int>((bytes.size() - data_start) * 8));
}

TEST_CASE("safetensors reader refuses empty, random and foreign files", "[safetensors][damage]") {
  CHECK(!error_of("").empty());
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::string junk(static_cast<std::size_t>(rng() % 300), '\0');
    for (auto& c : junk) c = static_cast<char>(rng());
    CHECK(!error_of(junk, false).empty());
  }
  // A JSON document is not safetensors: its first 8 bytes read as an absurd length.
  CHECK(error_of("{\"name\": \"a foreign JSON file\", \"values\": [1, 2, 3]}\n", false)
            .find("exceeds the file size") != std::string::npos);
  const auto dir = test::scratch_dir("safetensors_foreign");
  CHECK_THROWS_WITH(load_safetensors((dir / "missing.safetensors").string()),
                    Catch::Contains("missing.safetensors"));
}

TEST_CASE("safetensors reader names each kind of header defect", "[safetensors][damage]") {
  auto file = [](const std::string& header, const std::string& body) {
    std::string h = header;
    while ((8 + h.size()) % 8) h.push_back(' ');
    std::string out;
    const std::uint64_t n = h.size();
    for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
    return out + h + body;
  };
  const std::string eight(8, '\0');
  auto err = [&](const std::string& header, const std::string& body = std::string(8, '\0')) {
    return error_of(file(header, body), false);
  };
  CHECK(err(R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]}})").empty());
  CHECK_THAT(err(R"({"a": {"shape": [2], "data_offsets": [0, 8]}})"),
             Catch::Contains("has no dtype"));
  CHECK_THAT(err(R"({"a": {"dtype": "Q7", "shape": [2], "data_offsets": [0, 8]}})"),
             Catch::Contains("unknown dtype 'Q7'"));
  CHECK_THAT(err(R"({"a": {"dtype": "F64", "shape": [1], "data_offsets": [0, 8]}})"),
             Catch::Contains("only F32"));
  CHECK_THAT(err(R"({"a": {"dtype": "F32", "shape": [3], "data_offsets": [0, 8]}})"),
             Catch::Contains("shape holds 3 floats"));
  CHECK_THAT(err(R"({"a": {"dtype": "F32", "shape": [4294967296, 4294967296, 16], "data_offsets": [0, 8]}})"),
             Catch::Contains("shape holds too many"));
  CHECK_THAT(err(R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [0, 16]}})"),
             Catch::Contains("run past the end"));
  CHECK_THAT(err(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]},
                     "b": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]}})"),
             Catch::Contains("overlaps"));
  CHECK_THAT(err(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [4, 8]}})"),
             Catch::Contains("unused bytes"));
  CHECK_THAT(err(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]}})"),
             Catch::Contains("cover 4 of the 8"));
  CHECK_THAT(err(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]},
                     "a": {"dtype": "F32", "shape": [1], "data_offsets": [4, 8]}})"),
             Catch::Contains("appears twice"));
  CHECK_THAT(err(R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]})"),
             Catch::Contains("not valid JSON"));
  CHECK_THAT(err(R"({"__metadata__": {"k": 3}})", ""), Catch::Contains("is not a string"));
  CHECK_THAT(err(R"([1, 2])", ""), Catch::Contains("does not start with a JSON object"));
  CHECK_THAT(err(R"({"a": {"dtype": "F32", "shape": [-2], "data_offsets": [0, 8]}})"),
             Catch::Contains("non-negative integer"));
  // A valid file without a checksum is accepted by the generic reader but not
  // where one is required (model files).
  CHECK_THAT(error_of(file(R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]}})",
                           eight),
                      true),
             Catch::Contains("no checksum"));
}
