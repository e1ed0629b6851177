// fuzz/fuzz_gltf.cpp: libFuzzer target for the glTF importer (parse_gltf in
// core/formats/gltf.h), GLB and JSON alike (the magic decides). Any input must parse
// or throw saae::Error. External buffer URIs resolve against a folder that
// does not exist, so the fuzzer never reads the machine's files.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/base/error.h"
#include "core/formats/gltf.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const saae::Motion m = saae::parse_gltf(bytes, "fuzz.gltf", "/nonexistent-saae-fuzz");
    const std::size_t n = static_cast<std::size_t>(m.frames) * static_cast<std::size_t>(m.joint_count());
    if (m.frames < 1 || m.rotations.size() != n || m.translations.size() != n) std::abort();
  } catch (const saae::Error&) {
  }
  return 0;
}
