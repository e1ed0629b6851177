// saae render --character and saae bench character, in-process: a BVH
// skeleton as the character (always), and the shared folder's skinned
// mannequin where it exists.
#include <catch2/catch.hpp>

#if SAAE_HAVE_RENDER
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "core/formats/bvh.h"
#include "render/image.h"
#include "render/motion_scene.h"
#include "tests/app/run_command.h"
#include "tests/render/palette_pixels.h"
#include "tests/render/test_motions.h"
#include "tests/test_paths.h"

namespace fs = std::filesystem;

namespace {

int run(saae::app::CommandFn fn, std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return fn(static_cast<int>(args.size()), argv.data());
}

long changed(const std::string& a, const std::string& b) {
  return saae::compare_images(saae::read_png(a), saae::read_png(b), 20).differing_pixels;
}

// Pixels of the first input's colour (the capsules, or the skeleton overlay).
long orange(const std::string& png) {
  const saae::Image img = saae::read_png(png);
  long n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      n += saae::test::palette_class(img.pixel(x, y), {saae::actor_color(0)}) == 0;
  return n;
}

}  // namespace

TEST_CASE("saae render --character draws the clip on another skeleton",
          "[cli][render][character]") {
  const auto dir = saae::test::scratch_dir("cli-render-character");
  const std::string walk = (dir / "walk.bvh").string(), big = (dir / "big.bvh").string();
  saae::save_bvh(walk, saae::test::humanoid_walk(1.0f, 45));
  // The character: the same rig with legs half as long again, standing.
  saae::Skeleton s = saae::test::humanoid_skeleton(1.0f);
  for (saae::Joint& j : s.joints)
    if (j.name.find("Leg") != std::string::npos) j.offset *= 1.5f;
  s.joints[0].offset.y() *= 1.5f;
  saae::save_bvh(big, saae::make_rest_motion(s, 1, 1.0f / 30.0f));
  const std::string plain = (dir / "plain.png").string(), on = (dir / "on.png").string();
  REQUIRE(run(saae::app::cmd_render,
              {"render", walk, "-o", plain, "--frame", "10", "--size", "160x160"}) == 0);
  REQUIRE(run(saae::app::cmd_render, {"render", walk, "-o", on, "--frame", "10", "--size",
                                      "160x160", "--character", big}) == 0);
  CHECK(changed(plain, on) > 100);
  // A character that cannot be read: said, naming it, and nothing written.
  const std::string none = (dir / "none.png").string(), missing = (dir / "missing.glb").string();
  CHECK(run(saae::app::cmd_render, {"render", walk, "-o", none, "--character", missing}) == 1);
  CHECK_FALSE(fs::exists(none));
  // --skeleton needs --character.
  CHECK(run(saae::app::cmd_render, {"render", walk, "-o", none, "--skeleton"}) != 0);
  CHECK_FALSE(fs::exists(none));
}

TEST_CASE("saae render --character draws the shared mannequin's mesh in stills, sheets and videos",
          "[cli][render][character][shared]") {
  const fs::path glb = saae::test::shared_dir() / "characters/mannequiny.glb";
  if (!fs::exists(glb)) SAAE_SKIP("no shared characters at " << glb);
  const auto dir = saae::test::scratch_dir("cli-render-mannequiny");
  const std::string capsules = (dir / "capsules.png").string(), mesh = (dir / "mesh.png").string();
  const std::string overlay = (dir / "overlay.png").string();
  const std::vector<std::string> clip{"render", "--data",  "demo",    "--clip", "walk_neutral_1",
                                      "--size", "200x200", "--frame", "12"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = clip;
    a.insert(a.end(), extra.begin(), extra.end());
    return run(saae::app::cmd_render, a);
  };
  REQUIRE(with({"-o", capsules}) == 0);
  REQUIRE(with({"-o", mesh, "--character", glb.string()}) == 0);
  REQUIRE(with({"-o", overlay, "--character", glb.string(), "--skeleton"}) == 0);
  // The capsules are orange; the mannequin's own materials are not, and its
  // skeleton over it is again.
  CHECK(orange(capsules) > 500);
  CHECK(orange(mesh) < orange(capsules) / 10);
  CHECK(orange(overlay) > orange(mesh) + 100);
  CHECK(changed(capsules, mesh) > 1000);
  const std::string sheet = (dir / "sheet.png").string(), gif = (dir / "walk.gif").string();
  REQUIRE(run(saae::app::cmd_render,
              {"render", "--data", "demo", "--clip", "walk_neutral_1", "--character", glb.string(),
               "--sheet", "3", "--columns", "3", "--size", "96x96", "-o", sheet}) == 0);
  CHECK(saae::read_png(sheet).width == 3 * 96);
  REQUIRE(run(saae::app::cmd_render,
              {"render", "--data", "demo", "--clip", "walk_neutral_1", "--character", glb.string(),
               "--size", "64x64", "--fps", "5", "--video", gif}) == 0);
  CHECK(fs::file_size(gif) > 1000);
}

TEST_CASE("saae bench character reports the viewport's frame times with the mannequin playing",
          "[cli][render][character][bench][shared]") {
  const fs::path glb = saae::test::shared_dir() / "characters/mannequiny.glb";
  if (!fs::exists(glb)) SAAE_SKIP("no shared characters at " << glb);
  const auto dir = saae::test::scratch_dir("cli-bench-character");
  const saae::test::Run r = saae::test::run(
      saae::app::cmd_bench_character,
      {"bench character", glb.string(), "--frames", "10", "--size", "96x96", "--json"}, dir);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["joints"] == 45);
  CHECK(j["triangles"].get<int>() > 13000);
  CHECK(j["frame_ms_p95"].get<double>() >= j["frame_ms_p50"].get<double>());
  CHECK(j["frame_ms_p50"].get<double>() > 0);
  CHECK(j["capsules_frame_ms_p95"].get<double>() > 0);
}

#endif
