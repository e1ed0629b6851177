// fuzz/fuzz_character.cpp: libFuzzer target for the character loader
// (parse_character in core/character/character.h): a glTF rig with its
// meshes, skin weights, materials and images. Any input must load or throw
// saae::Error, and what loads must be consistent enough to skin: every
// vertex's joints inside the rig, weights summing to one, triangle indices
// inside the mesh. External buffers and images resolve against a folder that
// does not exist, so the fuzzer never reads the machine's files.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/base/error.h"
#include "core/character/character.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const saae::Character c = saae::parse_character(bytes, "fuzz.glb", "/nonexistent-saae-fuzz");
    const int J = c.joint_count();
    if (J < 1 || static_cast<int>(c.rest_rotations.size()) != J ||
        static_cast<int>(c.inverse_bind.size()) != J)
      std::abort();
    for (const auto& m : c.meshes) {
      const std::size_t V = m.positions.size();
      if (m.normals.size() != V || m.joints.size() != V || m.weights.size() != V) std::abort();
      for (std::uint32_t i : m.indices)
        if (i >= V) std::abort();
      for (std::size_t v = 0; v < V; ++v) {
        for (int k = 0; k < 4; ++k)
          if (m.joints[v][k] >= J) std::abort();
        if (!(std::abs(m.weights[v].sum() - 1.0f) < 1e-3f)) std::abort();
      }
      if (m.material >= static_cast<int>(c.materials.size())) std::abort();
    }
    std::vector<Eigen::Matrix4f> skin;
    saae::skinning_matrices(c, saae::rest_motion(c), 0, skin);
    for (const auto& m : c.meshes) (void)saae::skin_positions(m, skin);
  } catch (const saae::Error&) {
  }
  return 0;
}
