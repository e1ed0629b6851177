// fuzz/write_seeds.cpp: writes the fuzzers' seed corpora, `fuzz_write_seeds
// DIR` -> DIR/{bvh,labels_csv,safetensors,gltf,character}/. The seeds are valid files
// of every dialect the readers accept (the BVH dialects of the tests, a demo
// clip as the writer exports it, labels files with quotes, CRLF and a byte
// order mark, a small model-like safetensors file, GLB and glTF JSON), so
// that the fuzzers start from deep inside each format instead of at its
// first keyword. Everything is generated; nothing is copied from ../shared.
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/base/atomic_file.h"
#include "core/formats/bvh.h"
#include "core/data/demo_corpus.h"
#include "core/base/error.h"
#include "core/formats/gltf.h"
#include "core/base/safetensors.h"
#include "tests/core/bvh_fixtures.h"

namespace {

namespace fs = std::filesystem;

// The first `frames` frames of the demo corpus's first clip: small seeds
// keep the fuzzers fast, and a few frames exercise every per-frame path.
saae::Motion short_demo_clip(int frames) {
  saae::DemoCorpusOptions o;
  o.takes = 1;
  o.seconds = 1.0f;
  saae::Motion m = std::move(saae::demo_motions(o).front().motion);
  const int J = m.joint_count();
  m.frames = std::min(m.frames, frames);
  m.rotations.resize(static_cast<size_t>(m.frames) * J);
  m.translations.resize(static_cast<size_t>(m.frames) * J);
  return m;
}

void put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  saae::write_file_atomic((dir / name).string(), bytes);
}

void write_bvh_seeds(const fs::path& dir) {
  using saae::test::DialectOptions;
  auto with = [](auto edit) {
    DialectOptions o;
    o.frames = 3;
    edit(o);
    return saae::test::dialect_bvh(o);
  };
  put(dir, "plain.bvh", with([](DialectOptions&) {}));
  put(dir, "crlf.bvh", with([](DialectOptions& o) { o.eol = "\r\n"; }));
  put(dir, "mixed.bvh", with([](DialectOptions& o) { o.eol = "mixed"; o.trailing_spaces = true; }));
  put(dir, "tabs-exponents.bvh", with([](DialectOptions& o) { o.sep = "\t"; o.exponents = true; }));
  put(dir, "no-root-positions.bvh", with([](DialectOptions& o) { o.root_positions = false; o.end_sites = false; }));
  put(dir, "no-final-newline-extra.bvh", with([](DialectOptions& o) { o.final_newline = false; o.extra_lines = 2; }));
  put(dir, "demo.bvh", saae::write_bvh(short_demo_clip(4)).text);
}

void write_labels_seeds(const fs::path& dir) {
  put(dir, "plain.csv", "file,activity,emotion\nwalk/a.bvh,walk,happy\nrun_b.bvh,run,sad\n");
  put(dir, "crlf-bom-quotes.csv",
      "\xEF\xBB\xBF" "File,Activity,Emotion\r\n\"with, comma.bvh\",walk,\"say \"\"hi\"\"\"\r\n\r\nb.bvh, run , tired\r\n");
}

void write_safetensors_seeds(const fs::path& dir) {
  // Shaped like a model file: weight matrices, bias vectors, a scalar and
  // metadata with the configuration as text.
  saae::SafetensorsData d;
  d.tensors["encoder.w"] = {{3, 4}, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}};
  d.tensors["encoder.b"] = {{4}, {0.5f, -0.5f, 0.25f, 0}};
  d.tensors["norm.mean"] = {{2}, {0.1f, 0.2f}};
  d.tensors["step"] = {{}, {42}};
  d.tensors["empty"] = {{0, 3}, {}};
  d.metadata["saae.format"] = "saae-model";
  d.metadata["saae.config"] = "{\"hidden\": 4, \"latent\": 2}";
  put(dir, "model-like.safetensors", saae::safetensors_to_bytes(d));
  saae::SafetensorsData one;
  one.tensors["x"] = {{1}, {3.5f}};
  put(dir, "one.safetensors", saae::safetensors_to_bytes(one));
}

void write_gltf_seeds(const fs::path& dir) {
  const saae::Motion m = short_demo_clip(3);
  saae::GltfExportOptions bare;
  bare.mesh = false;
  put(dir, "demo.glb", saae::write_gltf(m, bare, true));
  put(dir, "demo.gltf", saae::write_gltf(m, bare, false));
  put(dir, "demo-mesh.glb", saae::write_gltf(short_demo_clip(2), {}, true));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_write_seeds DIR\n");
    return 2;
  }
  try {
    const fs::path out(argv[1]);
    write_bvh_seeds(out / "bvh");
    write_labels_seeds(out / "labels_csv");
    write_safetensors_seeds(out / "safetensors");
    write_gltf_seeds(out / "gltf");
    // The character loader reads the same files (a skin, a mesh), so the
    // glTF seeds serve it too.
    write_gltf_seeds(out / "character");
  } catch (const saae::Error& e) {
    std::fprintf(stderr, "fuzz_write_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
