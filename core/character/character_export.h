// core/character/character_export.h: a character, animated, as a file a game
// engine or Blender opens as it is.
//
// glTF: the character's own file (its nodes, mesh, skin, materials and
// textures, as the artist made them) with its animations replaced by one,
// the motion, written on its joint nodes in their own local frames (the
// nodes above the skeleton, a Z_UP or Armature node, are taken back out of
// the root). Every buffer and image ends up inside the one output file, so a
// .gltf with an external .bin and a .png becomes one self-contained .glb
// (or .gltf with data URIs). A character read from a BVH has no mesh: its
// motion is written as core/formats/gltf.h writes any motion.
#pragma once

#include <string>

#include "core/character/character.h"
#include "core/motion/motion.h"

namespace saae {

struct CharacterExportOptions {
  std::string animation_name = "motion";
};

// The file's bytes: GLB when `binary`, else glTF JSON. `motion` is a motion
// on character.skeleton (as retarget returns it). Throws saae::Error naming
// the character's file where it cannot be read again.
std::string write_character_gltf(const Character& character, const Motion& motion,
                                 const CharacterExportOptions& options, bool binary);
// write_character_gltf to a file, atomically; .glb binary, .gltf JSON.
void save_character_gltf(const std::string& path, const Character& character, const Motion& motion,
                         const CharacterExportOptions& options = {});

}  // namespace saae
