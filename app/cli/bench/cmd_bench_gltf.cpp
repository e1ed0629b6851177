// saae bench gltf [--data DIR]: glTF export and import speed. Clips are the
// .bvh files under DIR (the first --limit of them, read and parsed before
// timing) or, without --data, one synthetic 3000-frame clip of 25 joints.
// Export is timed to GLB bytes in memory (no disk), import from those bytes,
// so the figures are the converter's own; the fastest of --repeat passes counts.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "core/formats/bvh.h"
#include "core/base/error.h"
#include "core/formats/gltf.h"

namespace saae::app {

namespace {

// A body of 25 joints in centimetres, four chains of six from the root,
// every joint turning.
Motion synthetic_clip(int frames) {
  Skeleton s;
  s.joints.push_back({"root", -1, {0, 90, 0}, {Channel::Xposition, Channel::Yposition, Channel::Zposition,
                                              Channel::Zrotation, Channel::Xrotation, Channel::Yrotation}});
  for (int j = 1; j < 25; ++j)
    s.joints.push_back({"j" + std::to_string(j), j % 6 == 1 ? 0 : j - 1,
                        {static_cast<float>(j % 3), 10.0f, static_cast<float>(j % 5)},
                        {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation}});
  Motion m = make_rest_motion(s, frames, 1.0f / 30.0f);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < 25; ++j) {
      const float t = f / 30.0f;
      m.rotation(f, j) = Eigen::Quaternionf(Eigen::AngleAxisf(std::sin(t + j), Eigen::Vector3f(1, 2, 3).normalized()));
      if (j == 0) m.translation(f, 0) = {10 * t, 90, 0};
    }
  return m;
}

}  // namespace

int cmd_bench_gltf(int argc, char** argv) {
  CLI::App cli{"Time glTF (GLB) export and import, in memory, of BVH clips under a folder or a synthetic clip."};
  cli.name("saae bench gltf");
  std::string dir;
  bool json = false;
  int repeat = 3, limit = 20;
  cli.add_option("--data", dir, "Folder searched recursively for .bvh files (default: a synthetic clip)");
  cli.add_option("--limit", limit, "Use at most this many clips")->check(CLI::Range(1, 100000));
  cli.add_option("--repeat", repeat, "Passes; the fastest counts")->check(CLI::Range(1, 1000));
  cli.add_flag("--json", json, "Print the figures as JSON");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;
  using clock = std::chrono::steady_clock;
  auto seconds = [](clock::time_point a, clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  std::vector<Motion> clips;
  try {
    if (dir.empty()) {
      clips.push_back(synthetic_clip(3000));
    } else {
      std::vector<std::string> paths;
      std::error_code ec;
      for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
           !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec))
        if (it->is_regular_file() && it->path().extension() == ".bvh") paths.push_back(it->path().string());
      if (ec || paths.empty()) {
        std::fprintf(stderr, "saae bench gltf: error: no .bvh files under %s\n", dir.c_str());
        return 1;
      }
      std::sort(paths.begin(), paths.end());
      if (static_cast<int>(paths.size()) > limit) paths.resize(limit);
      for (const auto& p : paths) clips.push_back(load_bvh(p).motion);
    }
    long long frames = 0;
    for (const Motion& m : clips) frames += m.frames;
    std::vector<std::string> glbs(clips.size());
    double best_export = 1e300, best_import = 1e300;
    size_t bytes = 0;
    for (int rep = 0; rep < repeat; ++rep) {
      const auto t0 = clock::now();
      for (size_t i = 0; i < clips.size(); ++i) glbs[i] = write_gltf(clips[i], {}, /*binary=*/true);
      const auto t1 = clock::now();
      long long back = 0;
      for (size_t i = 0; i < glbs.size(); ++i) back += parse_gltf(glbs[i], "clip.glb", ".").frames;
      const auto t2 = clock::now();
      if (back != frames) throw Error("import returned " + std::to_string(back) + " frames, export had " + std::to_string(frames));
      best_export = std::min(best_export, seconds(t0, t1));
      best_import = std::min(best_import, seconds(t1, t2));
    }
    for (const auto& g : glbs) bytes += g.size();
    if (json) {
      nlohmann::json j;
      j["clips"] = clips.size();
      j["frames"] = frames;
      j["glb_bytes"] = bytes;
      j["export_s"] = best_export;
      j["import_s"] = best_import;
      j["export_frames_per_s"] = frames / best_export;
      j["import_frames_per_s"] = frames / best_import;
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("glTF: %zu clip(s), %lld frames, %.2f MB of GLB\n", clips.size(), frames, bytes / 1e6);
      std::printf("export: %.4f s (%.0f frames/s)\nimport: %.4f s (%.0f frames/s)\n", best_export,
                  frames / best_export, best_import, frames / best_import);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "saae bench gltf: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace saae::app
