// core/formats/gltf.h: glTF 2.0 export and import of skeletal motion (tinygltf).
//
// Export writes what Blender, three.js and game engines open as they are: the
// skeleton as a node hierarchy with a skin (every joint, inverse bind matrices
// from the rest pose), one animation (a rotation channel on every joint, a
// translation channel on the root and on any joint whose translation leaves
// its offset, LINEAR, times in seconds from 0) and a small body mesh of one
// octahedral "bone" per bone skinned to it, so a viewer shows a figure. glTF
// is in metres and Y up: the source is scaled to metres (its units detected
// from the skeleton's size or given), and the units and scale are stated in
// the asset's extras. Each joint node also carries its BVH channel layout and
// End Site in its extras, so BVH -> glTF -> BVH keeps the file's shape.
//
// Import reads the first skin's joints (with any nodes between them) and the
// first animation, samples it at a frame rate inferred from the key times (or
// given), with LINEAR, STEP or CUBICSPLINE interpolation, and returns a Motion
// in metres. Static nodes above the skeleton (Blender's "Armature") are baked
// into the root. Every failure throws saae::Error naming the file.
#pragma once

#include <string>
#include <string_view>

#include "core/motion/motion.h"

namespace saae {

struct SourceUnits {
  std::string name;    // "metres", "centimetres", "millimetres", "inches" or "custom"
  float scale = 1.0f;  // metres per source unit
};

// The largest extent of the rest pose (joints and End Sites, the root joint
// itself left out, since BVH roots often sit far from the body).
float skeleton_extent(const Skeleton& skeleton);
// Centimetres when the skeleton is taller than 3 units (no person is 3 m
// tall), metres otherwise.
SourceUnits detect_source_units(const Skeleton& skeleton);
// The conventional name of a given scale (0.01 -> "centimetres"), or "custom".
SourceUnits units_for_scale(float scale);

struct GltfExportOptions {
  float scale = 0.0f;      // metres per source unit; 0 detects it (detect_source_units)
  bool mesh = true;        // the skinned body mesh
  std::string name = "";   // animation name; empty: "motion"
};

// The file's bytes: GLB when `binary`, else glTF JSON with the buffer embedded
// as a base64 data URI. Throws saae::Error on a motion glTF cannot hold.
std::string write_gltf(const Motion& motion, const GltfExportOptions& options, bool binary);
// write_gltf to a file, atomically: .glb is binary, .gltf is JSON; any other
// extension is refused.
void save_gltf(const std::string& path, const Motion& motion, const GltfExportOptions& options = {});

struct GltfImportOptions {
  float fps = 0.0f;  // sampling rate; 0 infers it from the key times
};

// Parse glTF JSON or GLB bytes (detected by the magic). `name` is used in
// messages; `base_dir` resolves external buffer URIs.
Motion parse_gltf(std::string_view bytes, const std::string& name, const std::string& base_dir,
                  const GltfImportOptions& options = {});
Motion load_gltf(const std::string& path, const GltfImportOptions& options = {});

// What `saae info` shows of a glTF file beyond its motion.
struct GltfInfo {
  Motion motion;             // as load_gltf returns it
  std::string generator;     // asset.generator
  std::string source_units;  // from the asset's extras, when SAAE wrote it
  float source_scale = 0.0f; // ditto; 0 when absent
  int nodes = 0, skins = 0, meshes = 0, animations = 0;
  int channels = 0;          // of the first animation
  int vertices = 0;          // POSITION count over all primitives
  std::string interpolation; // of the first animation's samplers, e.g. "LINEAR" or "LINEAR+STEP"
};
GltfInfo inspect_gltf(const std::string& path, const GltfImportOptions& options = {});

// True for a path ending in .glb or .gltf (any case).
bool is_gltf_path(const std::string& path);

}  // namespace saae
