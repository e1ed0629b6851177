// The user's character in the studio: loaded from the Character menu (or a
// drop), what plays retargeted onto it once per clip and drawn on it, bad
// files refused with the current character kept, and the recent list kept
// in the settings.
#include <catch2/catch.hpp>
#include <filesystem>

#include "app/studio/studio_app.h"
#include "core/data/demo_corpus.h"
#include "core/formats/bvh.h"
#include "tests/render/palette_pixels.h"
#include "tests/test_paths.h"
#include "tests/ui/studio_fixtures.h"

using namespace saae;
namespace fs = std::filesystem;

namespace {

// A BVH character: the demo corpus's skeleton, standing, 1.5 times as big.
std::string write_bvh_character(const fs::path& dir) {
  Motion m = demo_motions().front().motion;
  Skeleton s = m.skeleton;
  for (Joint& j : s.joints) j.offset *= 1.5f, j.end_site *= 1.5f;
  const std::string path = (dir / "big.bvh").string();
  save_bvh(path, make_rest_motion(s, 1, m.frame_time));
  return path;
}

long count_changed(const Image& a, const Image& b) {
  return compare_images(a, b, 20).differing_pixels;
}

}  // namespace

TEST_CASE("a loaded character plays every clip, retargeted once per clip", "[ui][app][character]") {
  auto o = test::headless("app-character");
  const std::string character = write_bvh_character(o.config_dir);
  app::App app(o);
  app.apply(ui::cmd::SelectClip{3});
  test::frames(app, 1);
  const std::optional<Image> before = app.render_view(160, 120);
  REQUIRE(before);
  CHECK_FALSE(app.view.character.loaded);

  app.apply(ui::cmd::LoadCharacter{character});
  REQUIRE(app.view.character.loaded);
  CHECK(app.view.character.error.empty());
  CHECK(app.view.character.name == "big");
  CHECK(app.view.character.joints == app.generated.joint_count());
  CHECK(app.view.character.triangles == 0);  // a skeleton: drawn as capsules
  CHECK(app.view.character.recent.at(0) == fs::absolute(character).string());
  const std::optional<Image> on = app.render_view(160, 120);
  REQUIRE(on);
  CHECK(count_changed(*before, *on) > 200);  // another body
  REQUIRE(app.character.dressed.size() == 1);
  // Frames go by, the same clip plays: nothing is retargeted again.
  for (int i = 0; i < 5; ++i) {
    test::frames(app, 1);
    REQUIRE(app.render_view(160, 120));
  }
  CHECK(app.character.dressed.size() == 1);
  // Another clip is retargeted once.
  app.apply(ui::cmd::SelectClip{7});
  test::frames(app, 1);
  REQUIRE(app.render_view(160, 120));
  REQUIRE(app.render_view(160, 120));
  CHECK(app.character.dressed.size() == 2);

  // A file that cannot be read: said in the menu, the character stays.
  app.apply(ui::cmd::LoadCharacter{(fs::path(o.config_dir) / "missing.glb").string()});
  CHECK(app.view.character.error.find("missing.glb") != std::string::npos);
  CHECK(app.view.character.loaded);
  CHECK(app.view.character.name == "big");
  std::string damaged = "BVH? no";
  {
    const std::string path = (fs::path(o.config_dir) / "damaged.bvh").string();
    FILE* f = std::fopen(path.c_str(), "wb");
    std::fputs(damaged.c_str(), f);
    std::fclose(f);
    app.apply(ui::cmd::LoadCharacter{path});
    CHECK(app.view.character.error.find("damaged.bvh") != std::string::npos);
    CHECK(app.view.character.name == "big");
  }

  // Back to the clip's own skeleton, paused so that the frame stays: the
  // drawing changes, and loading the character again gives the same image.
  app.apply(ui::cmd::Play{false});
  test::frames(app, 1);
  const std::optional<Image> with = app.render_view(160, 120);
  REQUIRE(with);
  app.apply(ui::cmd::ClearCharacter{});
  CHECK_FALSE(app.view.character.loaded);
  const std::optional<Image> without = app.render_view(160, 120);
  REQUIRE(without);
  CHECK(count_changed(*with, *without) > 200);
  app.apply(ui::cmd::LoadCharacter{character});
  const std::optional<Image> again = app.render_view(160, 120);
  REQUIRE(again);
  CHECK(count_changed(*with, *again) == 0);
}

TEST_CASE("the character and its recent list are kept for the next session",
          "[ui][app][character]") {
  auto o = test::headless("app-character-settings");
  o.save_settings = true;
  const std::string character = write_bvh_character(o.config_dir);
  {
    app::App app(o);
    app.apply(ui::cmd::LoadCharacter{character});
    REQUIRE(app.view.character.loaded);
    app.ui.character_skeleton = true;
  }
  app::App again(o);
  CHECK(again.view.character.loaded);
  CHECK(again.view.character.path == fs::absolute(character).string());
  REQUIRE_FALSE(again.view.character.recent.empty());
  CHECK(again.view.character.recent[0] == fs::absolute(character).string());
  CHECK(again.ui.character_skeleton);
}

TEST_CASE("a dropped character without animations is drawn as its skinned mesh",
          "[ui][app][character]") {
  const fs::path gltf = test::shared_dir() / "characters/kaykit_mannequin/manny_med_mod.gltf";
  if (!fs::exists(gltf)) SAAE_SKIP("no shared characters at " << gltf);
  auto o = test::headless("app-character-mesh");
  app::App app(o);
  app.apply(ui::cmd::SelectClip{3});
  test::frames(app, 1);
  const std::optional<Image> capsules = app.render_view(200, 160);
  REQUIRE(capsules);
  app.apply(ui::cmd::DropFiles{{gltf.string()}});
  REQUIRE(app.view.character.loaded);
  CHECK(app.view.character.error.empty());
  CHECK(app.view.character.triangles > 5000);
  // The demo clip still plays (a character is not a clip).
  CHECK(app.view.play.title.find("manny") == std::string::npos);
  const std::optional<Image> mesh = app.render_view(200, 160);
  REQUIRE(mesh);
  CHECK(count_changed(*capsules, *mesh) > 1000);
  // The skeleton over it, in the playing clip's orange.
  app.ui.character_skeleton = true;
  const std::optional<Image> overlay = app.render_view(200, 160);
  REQUIRE(overlay);
  auto orange = [](const Image& img) {
    long n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        n += test::palette_class(img.pixel(x, y), {actor_color(0)}) == 0;
    return n;
  };
  CHECK(orange(*overlay) > orange(*mesh) + 50);
}
