// app/cli/data/character_output.h: writing a command's motion onto the
// user's character (`--character`, `--map`, `--root-motion`), the options
// that `saae retarget`, `generate`, `restyle` and `render` share.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "core/character/character.h"
#include "core/motion/motion.h"
#include "core/retarget/retarget.h"

namespace saae::app {

struct CharacterArgs {
  std::string character;  // .glb/.gltf with a skin, or .bvh; empty: none
  std::string map;        // a joint map file to use instead of the automatic one
  std::string save_map;   // where to write the map used
  std::string root_motion = "keep";
  bool no_foot_lock = false;
};

// Adds --character (unless `with_character` is false: retarget takes it as
// --to), --map, --save-map, --root-motion and --no-retarget-foot-lock.
void add_character_options(CLI::App& cli, CharacterArgs& args, bool with_character = true);

// The options as the core takes them; the map is read against both
// skeletons (throws saae::Error naming the map file).
RetargetOptions retarget_options(const CharacterArgs& args, const Skeleton& source,
                                 const Skeleton& target);

// `motion` (on any skeleton whose rest has no rotation: BVH, a model's
// clip) onto `character`, with the options; prints the map's notes and
// writes --save-map when asked. `cmd` names the command in messages.
Motion onto_character(const char* cmd, const Motion& motion, const Character& character,
                      const CharacterArgs& args, RetargetReport* report = nullptr);

// Writes a motion as BVH or glTF by the file's extension: on a character
// read from glTF, glTF keeps its mesh, skin and materials. Prints
// warnings with the command's name.
void write_motion_file(const char* cmd, const std::string& path, const Motion& motion,
                       const Character* character = nullptr);

// What `generate` and `restyle` do with their clip: onto --character when
// given, then written by write_motion_file. Returns the motion written.
Motion write_clip(const char* cmd, const std::string& path, const Motion& motion,
                  const CharacterArgs& args);

}  // namespace saae::app
