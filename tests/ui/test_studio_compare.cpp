// The Compare view: up to four characters (the selected clip, its
// reconstruction, its restyle, the generated clip) side by side or overlaid,
// each in its colour, with foot contact markers; checked on the rendered 3D view.
#include <algorithm>
#include <catch2/catch.hpp>

#include "app/studio/studio_app.h"
#include "render/motion_scene.h"
#include "tests/render/palette_pixels.h"
#include "tests/ui/studio_fixtures.h"

using namespace saae;

namespace {

// The colours of the four roles, in CompareRole order, then the contact marker's.
std::vector<glm::vec3> compare_palette(const app::App& app) {
  std::vector<glm::vec3> p(ui::kCompareRoles + 1, glm::vec3(0.5f));
  for (const auto& c : app.compare_cast) p[static_cast<std::size_t>(c.role)] = c.color;
  p.back() = contact_color();
  return p;
}

ui::CompareSettings all_four() {
  ui::CompareSettings s;
  s.on = true;
  return s;
}

// A walk of the demo corpus, selected, paused on its first frame.
app::App& walk_selected(app::App& app) {
  int walk = 0;
  for (int i = 0; i < static_cast<int>(app.dataset->clips.size()); ++i)
    if (app.dataset->activities.at(app.dataset->clips[i].activity) == "walk") {
      walk = i;
      break;
    }
  app.apply(ui::cmd::SelectClip{walk});
  app.apply(ui::cmd::Play{false});
  app.apply(ui::cmd::Seek{0});
  return app;
}

}  // namespace

TEST_CASE("the Compare view puts four characters side by side, each in its own colour",
          "[ui][compare]") {
  auto o = test::headless("compare-four");
  o.model = test::write_model(o.config_dir, 5, true);
  app::App app(o);
  REQUIRE(app.bundle);
  walk_selected(app);
  app.apply(ui::cmd::SetCompare{all_four()});
  test::frames(app, 1);
  REQUIRE(app.compare_cast.size() == 4);
  REQUIRE(app.view.compare.cast.size() == 4);
  CHECK(app.view.compare.note.empty());
  const ui::CompareRole order[] = {ui::CompareRole::Real, ui::CompareRole::Reconstruction,
                                   ui::CompareRole::Restyle, ui::CompareRole::Generated};
  for (int i = 0; i < 4; ++i) {
    CHECK(app.compare_cast[i].role == order[i]);
    CHECK(app.view.compare.cast[i].role == order[i]);
  }
  CHECK(app.view.compare.cast[0].label ==
        "real: " + app.dataset->clips[app.view.data.selected_clip].name);
  // The clip's window, its reconstruction and restyle have the same frames.
  for (const auto& c : app.compare_cast)
    CHECK(c.motion.frames == app.compare_cast[0].motion.frames);
  // Four distinct colours.
  const std::vector<glm::vec3> palette = compare_palette(app);
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j) CHECK(glm::length(palette[i] - palette[j]) > 0.2f);

  const std::optional<Image> side = app.render_view(640, 360);
  REQUIRE(side);
  const auto spans = test::colour_spans(*side, palette);
  for (int i = 0; i < 4; ++i) {
    INFO("role " << i << ": " << spans[i].count << " pixels, x " << spans[i].x_lo << ".."
                 << spans[i].x_hi);
    CHECK(spans[i].count > 150);
  }
  // Left to right in the legend's order, in separate columns.
  for (int i = 0; i + 1 < 4; ++i) {
    INFO("role " << i << " spans " << spans[i].x_lo << ".." << spans[i].x_hi << ", the next "
                 << spans[i + 1].x_lo << ".." << spans[i + 1].x_hi);
    CHECK(spans[i].x_hi < spans[i + 1].x_lo);
  }
  CHECK(spans[4].count == 0);  // no contact markers unless asked for

  // Overlaid, they stand on one spot: every pair of them shares columns.
  ui::CompareSettings s = all_four();
  s.overlaid = true;
  app.apply(ui::cmd::SetCompare{s});
  test::frames(app, 1);
  const std::optional<Image> over = app.render_view(640, 360);
  REQUIRE(over);
  const auto ospans = test::colour_spans(*over, palette);
  const auto sum_width = [](const std::vector<test::ColourSpan>& v) {
    int lo = 1 << 30, hi = -1;
    for (int i = 0; i < 4; ++i)
      if (v[i].count > 20) lo = std::min(lo, v[i].x_lo), hi = std::max(hi, v[i].x_hi);
    return hi - lo;
  };
  int visible = 0;
  for (int i = 0; i < 4; ++i) {
    INFO("overlaid role " << i << ": " << ospans[i].count << " pixels, x " << ospans[i].x_lo << ".."
                          << ospans[i].x_hi);
    if (ospans[i].count <= 20) continue;  // hidden behind one in the same pose
    ++visible;
    for (int j = 0; j < 4; ++j)
      if (ospans[j].count > 20) CHECK(ospans[i].x_lo < ospans[j].x_hi);
  }
  CHECK(visible >= 3);
  CHECK(sum_width(ospans) * 2 < sum_width(spans));
  // The restyle of this random-weight model stands where its reconstruction
  // does, which hides it; with the reconstruction off it shows, in the same place.
  s.show[static_cast<std::size_t>(ui::CompareRole::Reconstruction)] = false;
  app.apply(ui::cmd::SetCompare{s});
  test::frames(app, 1);
  const auto restyle_alone = test::colour_spans(*app.render_view(640, 360), palette);
  const auto& rs = restyle_alone[static_cast<int>(ui::CompareRole::Restyle)];
  CHECK(rs.count > 150);
  CHECK(restyle_alone[static_cast<int>(ui::CompareRole::Reconstruction)].count == 0);
  CHECK(rs.x_lo < restyle_alone[static_cast<int>(ui::CompareRole::Real)].x_hi);
  CHECK(restyle_alone[static_cast<int>(ui::CompareRole::Real)].x_lo < rs.x_hi);

  // A character toggled off leaves the stage and its colour the image.
  s = all_four();
  s.show[static_cast<std::size_t>(ui::CompareRole::Restyle)] = false;
  app.apply(ui::cmd::SetCompare{s});
  test::frames(app, 1);
  CHECK(app.compare_cast.size() == 3);
  CHECK(app.view.compare.cast.size() == 3);
  const auto three = test::colour_spans(*app.render_view(640, 360), palette);
  CHECK(three[static_cast<int>(ui::CompareRole::Restyle)].count == 0);
  CHECK(three[static_cast<int>(ui::CompareRole::Real)].count > 150);
  CHECK(three[static_cast<int>(ui::CompareRole::Generated)].count > 150);

  // Off: the studio's own view again (the clip that plays, in orange).
  app.apply(ui::cmd::SetCompare{ui::CompareSettings{}});
  test::frames(app, 1);
  CHECK(app.compare_cast.empty());
  CHECK(app.view.compare.cast.empty());
}

TEST_CASE("the Compare view marks planted feet and says what it cannot show", "[ui][compare]") {
  auto o = test::headless("compare-contacts");
  app::App app(o);  // no model: only the recorded clip can be shown
  walk_selected(app);
  ui::CompareSettings s = all_four();
  app.apply(ui::cmd::SetCompare{s});
  test::frames(app, 1);
  REQUIRE(app.compare_cast.size() == 1);
  CHECK(app.compare_cast[0].role == ui::CompareRole::Real);
  CHECK(app.view.compare.note.find("model") != std::string::npos);
  // A frame on which a foot of the walk is planted.
  const FootContacts& c = app.compare_cast[0].contacts;
  REQUIRE_FALSE(c.feet.empty());
  int planted = -1;
  for (int f = 0; f < app.compare_cast[0].motion.frames && planted < 0; ++f)
    for (const auto& foot : c.in_contact)
      if (foot[static_cast<std::size_t>(f)]) planted = f;
  REQUIRE(planted >= 0);
  app.apply(ui::cmd::Seek{planted});
  test::frames(app, 1);
  const std::vector<glm::vec3> palette = compare_palette(app);
  const auto without = test::colour_spans(*app.render_view(480, 360), palette);
  s.contacts = true;
  app.apply(ui::cmd::SetCompare{s});
  test::frames(app, 1);
  const auto with = test::colour_spans(*app.render_view(480, 360), palette);
  CHECK(without[4].count == 0);
  CHECK(with[4].count > 30);
  // The marker lies under the character, within its columns.
  CHECK(with[4].x_lo >= with[0].x_lo - 40);
  CHECK(with[4].x_hi <= with[0].x_hi + 40);
}
