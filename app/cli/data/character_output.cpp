// app/cli/data/character_output.cpp: see app/cli/data/character_output.h.
#include "app/cli/data/character_output.h"

#include <cstdio>

#include "core/base/error.h"
#include "core/character/character_export.h"
#include "core/formats/bvh.h"
#include "core/formats/gltf.h"

namespace saae::app {

void add_character_options(CLI::App& cli, CharacterArgs& args, bool with_character) {
  if (with_character)
    cli.add_option("--character", args.character,
                   "Write the motion on this character: a .glb/.gltf with a skin (the output .glb "
                   "then carries "
                   "its mesh and materials) or a .bvh skeleton; joints are matched automatically "
                   "(--map to fix)");
  cli.add_option("--map", args.map,
                 "Joint map file (JSON, as --save-map or `saae retarget --print-map` writes it)");
  cli.add_option("--save-map", args.save_map,
                 "Write the joint map used to this file, to correct and reuse");
  cli.add_option(
         "--root-motion", args.root_motion,
         "keep: the hips carry the travel; in-place: it moves onto the root joint above the hips "
         "(engines' root motion), or is dropped where the rig has none")
      ->check(CLI::IsMember({"keep", "in-place"}));
  cli.add_flag("--no-retarget-foot-lock", args.no_foot_lock,
               "Do not plant the character's feet again");
}

RetargetOptions retarget_options(const CharacterArgs& args, const Skeleton& source,
                                 const Skeleton& target) {
  RetargetOptions o;
  if (!args.map.empty()) o.map = load_joint_map(args.map, source, target);
  o.root_motion = args.root_motion == "in-place" ? RootMotion::InPlace : RootMotion::Keep;
  o.lock_feet = !args.no_foot_lock;
  return o;
}

Motion onto_character(const char* cmd, const Motion& motion, const Character& character,
                      const CharacterArgs& args, RetargetReport* report) {
  RetargetReport rep;
  Motion out = retarget(motion, character,
                        retarget_options(args, motion.skeleton, character.skeleton), &rep);
  for (const Body* b : {&rep.source_body, &rep.target_body})
    for (const auto& n : b->notes)
      std::fprintf(stderr, "saae %s: note: %s: %s\n", cmd,
                   b == &rep.source_body ? "source" : character.path.c_str(), n.c_str());
  if (!args.save_map.empty()) {
    save_joint_map(args.save_map, rep.map, motion.skeleton, character.skeleton);
    std::fprintf(stderr, "saae %s: wrote the joint map (%zu pairs) to %s\n", cmd,
                 rep.map.pairs.size(), args.save_map.c_str());
  }
  if (report) *report = std::move(rep);
  return out;
}

void write_motion_file(const char* cmd, const std::string& path, const Motion& motion,
                       const Character* character) {
  if (is_gltf_path(path)) {
    if (character && character->has_mesh())
      save_character_gltf(path, *character, motion);
    else
      save_gltf(path, motion);
    return;
  }
  for (const auto& w : save_bvh(path, motion))
    std::fprintf(stderr, "saae %s: warning: %s\n", cmd, w.c_str());
}

Motion write_clip(const char* cmd, const std::string& path, const Motion& motion,
                  const CharacterArgs& args) {
  if (args.character.empty()) {
    write_motion_file(cmd, path, motion);
    return motion;
  }
  const Character character = load_character(args.character);
  const Motion on = onto_character(cmd, motion, character, args);
  write_motion_file(cmd, path, on, &character);
  return on;
}

}  // namespace saae::app
