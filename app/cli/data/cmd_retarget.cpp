// saae retarget SRC --to TARGET -o OUT: a clip (or a folder of clips) on
// another skeleton. SRC and OUT are BVH or glTF in any combination; TARGET
// is a .glb/.gltf with a skin or a .bvh. The joint map is found
// automatically (--print-map shows it, --save-map writes it, --map reads a
// corrected one). A folder SRC is a dataset folder in any layout: every clip
// is written under OUT with its name kept (so take numbers survive) and
// OUT/labels.csv lists their labels, so corpora on different rigs can be
// trained together.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <string>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "app/cli/data/character_output.h"
#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/character/character.h"
#include "core/data/dataset.h"
#include "core/formats/bvh.h"
#include "core/formats/gltf.h"

namespace saae::app {

namespace {

namespace fs = std::filesystem;

// A clip and the rest pose it stands in: a glTF clip's bind pose comes from
// its skin, a BVH's is its offsets.
struct SourceClip {
  Motion motion;
  RestPose rest;
};

SourceClip read_source(const std::string& path) {
  SourceClip s;
  if (is_gltf_path(path)) {
    s.motion = load_gltf(path);
    const Character rig = load_character(path);
    if (rig.joint_count() != s.motion.joint_count())
      throw Error(path + ": the animation's skeleton and the skin's differ in joints");
    s.rest.rotations = rig.rest_rotations;
  } else {
    BvhReadResult r = load_bvh(path);
    for (const auto& w : r.warnings)
      std::fprintf(stderr, "saae retarget: warning: %s\n", w.c_str());
    s.motion = std::move(r.motion);
    s.rest = identity_rest(s.motion.skeleton);
  }
  return s;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

int cmd_retarget(int argc, char** argv) {
  CLI::App cli{
      "Put a clip, or a folder of labelled clips, on another skeleton: BVH and glTF in any "
      "combination. Joints are matched by name and by the shape of the rig; rest poses may differ "
      "(T against A); the hips' travel is scaled by the legs' ratio and the feet planted again."};
  cli.name("saae retarget");
  std::string src, out, print_map_to;
  CharacterArgs args;
  bool print_map = false;
  std::string format = "bvh";
  cli.add_option("SRC", src, "A BVH or glTF clip, or a dataset folder")->required();
  cli.add_option("--to", args.character, "The target: a .glb/.gltf with a skin, or a .bvh skeleton")
      ->required();
  cli.add_option("-o,--out", out,
                 "The file to write (.bvh, .glb, .gltf), or a folder for a folder SRC");
  add_character_options(cli, args, /*with_character=*/false);
  cli.add_flag("--print-map", print_map,
               "Print the joint map as JSON on stdout (and nothing else unless -o)");
  cli.add_option("--format", format, "For a folder SRC: write each clip as bvh or glb")
      ->check(CLI::IsMember({"bvh", "glb"}));
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  if (out.empty() && !print_map) {
    std::fprintf(stderr, "saae retarget: error: give -o OUT (or --print-map)\n");
    return 2;
  }
  try {
    const Character target = load_character(args.character);
    if (!fs::is_directory(src)) {
      const SourceClip s = read_source(src);
      RetargetOptions o = retarget_options(args, s.motion.skeleton, target.skeleton);
      RetargetReport rep;
      const Motion m = retarget(s.motion, s.rest, target, o, &rep);
      for (const Body* b : {&rep.source_body, &rep.target_body})
        for (const auto& n : b->notes)
          std::fprintf(stderr, "saae retarget: note: %s: %s\n",
                       b == &rep.source_body ? src.c_str() : args.character.c_str(), n.c_str());
      if (print_map)
        std::fputs(joint_map_json(rep.map, s.motion.skeleton, target.skeleton).c_str(), stdout);
      if (!args.save_map.empty())
        save_joint_map(args.save_map, rep.map, s.motion.skeleton, target.skeleton);
      if (!out.empty()) {
        write_motion_file("retarget", out, m, &target);
        std::fprintf(stderr,
                     "saae retarget: %s -> %s: %d frames on %d joints (%zu matched), travel x%.3f, "
                     "%d of 2 feet "
                     "planted\n",
                     src.c_str(), out.c_str(), m.frames, m.joint_count(), rep.map.pairs.size(),
                     rep.travel_scale, rep.feet.legs);
      }
      return 0;
    }

    // A folder: every clip it lists, with its labels.
    const DatasetListing list = list_dataset_folder(src);
    if (out.empty()) throw Error("a folder SRC needs -o OUT_FOLDER");
    fs::create_directories(out);
    std::string csv = "file,activity,emotion\n";
    std::optional<JointMap> map;
    int done = 0;
    for (const auto& e : list.entries) {
      const SourceClip s = read_source(e.path);
      RetargetOptions o = retarget_options(args, s.motion.skeleton, target.skeleton);
      if (!o.map && map) o.map = map;  // one rig, one map: found once
      RetargetReport rep;
      const Motion m = retarget(s.motion, s.rest, target, o, &rep);
      if (!map) {
        map = rep.map;
        if (print_map)
          std::fputs(joint_map_json(rep.map, s.motion.skeleton, target.skeleton).c_str(), stdout);
        if (!args.save_map.empty())
          save_joint_map(args.save_map, rep.map, s.motion.skeleton, target.skeleton);
      }
      const std::string name = fs::path(e.path).stem().string() + "." + format;
      write_motion_file("retarget", (fs::path(out) / name).string(), m, &target);
      csv += csv_field(name) + "," + csv_field(list.activities[e.activity]) + "," +
             csv_field(list.emotions[e.emotion]) + "\n";
      ++done;
      std::fprintf(stderr, "\rsaae retarget: %d of %zu clips", done, list.entries.size());
    }
    std::fprintf(stderr, "\n");
    write_file_atomic((fs::path(out) / "labels.csv").string(), csv);
    std::fprintf(stderr, "saae retarget: wrote %d clips and labels.csv to %s\n", done, out.c_str());
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "saae retarget: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace saae::app
