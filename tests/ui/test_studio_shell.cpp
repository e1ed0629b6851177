#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "app/studio/studio_settings.h"
#include "core/base/atomic_file.h"
#include "core/model/saae_model.h"
#include "core/model/trainer.h"
#include "tests/test_paths.h"
#include "ui/soft_raster.h"
#include "tests/ui/ui_harness.h"

using namespace saae;

TEST_CASE("the software rasteriser draws ImGui's rectangles and text where ImGui put them", "[ui]") {
  test::ImGuiHarness h(200, 100);
  h.mouse(-1, -1, false);
  h.raw_frame([] {
    ImGui::GetBackgroundDrawList()->AddRectFilled(ImVec2(10, 20), ImVec2(60, 50), IM_COL32(255, 0, 0, 255));
    ImGui::GetBackgroundDrawList()->AddRectFilled(ImVec2(100, 20), ImVec2(150, 50), IM_COL32(0, 0, 255, 128));
    ImGui::GetBackgroundDrawList()->AddText(ImVec2(10, 70), IM_COL32(255, 255, 255, 255), "MMMM");
  });
  ImGuiIO& io = ImGui::GetIO();
  unsigned char* px = nullptr;
  int fw = 0, fh = 0;
  io.Fonts->GetTexDataAsRGBA32(&px, &fw, &fh);
  ui::RgbaImage font{fw, fh, std::vector<std::uint8_t>(px, px + fw * fh * 4)};
  ui::RgbaImage img{200, 100, std::vector<std::uint8_t>(200 * 100 * 4, 0)};
  ui::rasterise(*ImGui::GetDrawData(), font, io.Fonts->TexID, img);
  auto at = [&](int x, int y, int c) { return int(img.pixels[(y * 200 + x) * 4 + c]); };
  CHECK(at(30, 30, 0) == 255);  // inside the red rectangle
  CHECK(at(30, 30, 2) == 0);
  CHECK(at(9, 30, 0) == 0);     // just left of it
  CHECK(at(61, 30, 0) == 0);    // just right of it
  CHECK(at(120, 30, 2) == Approx(128).margin(1));  // half-transparent blue over black
  int lit = 0;  // the text covers part of its box, not all of it
  for (int y = 70; y < 83; ++y)
    for (int x = 10; x < 40; ++x) lit += at(x, y, 1) > 128;
  CHECK(lit > 30);
  CHECK(lit < 300);
}

TEST_CASE("studio settings survive a round trip and a damaged file gives the defaults", "[ui]") {
  const auto dir = test::scratch_dir("studio-settings").string();
  app::StudioSettings s;
  s.recent = {"demo", "/data/clips"};
  s.last_data = "/data/clips";
  s.ui.model_path = "m.safetensors";
  s.ui.train.kind = ui::ModelKind::Seq2Seq;
  s.ui.train.epochs = 7;
  s.ui.train.velocity_loss = 10;
  s.ui.train.amplitude_loss = 0.5f;
  s.ui.log_scale = false;
  s.ui.camera.zoom = 2.5f;
  app::save_settings(dir, s);
  std::string warning;
  const app::StudioSettings back = app::load_settings(dir, warning);
  CHECK(warning.empty());
  CHECK(back.recent == s.recent);
  CHECK(back.last_data == "/data/clips");
  CHECK(back.ui.model_path == "m.safetensors");
  CHECK(back.ui.train.kind == ui::ModelKind::Seq2Seq);
  CHECK(back.ui.train.epochs == 7);
  CHECK(back.ui.train.velocity_loss == 10);
  CHECK(back.ui.train.amplitude_loss == 0.5f);
  CHECK_FALSE(back.ui.log_scale);
  CHECK(back.ui.camera.zoom == Approx(2.5f));

  write_file_atomic(dir + "/settings.json", "{\"recent\": [1, 2");
  const app::StudioSettings bad = app::load_settings(dir, warning);
  CHECK(warning.find("settings.json") != std::string::npos);
  CHECK(bad.recent.empty());
  CHECK(bad.ui.train.epochs == ui::TrainSettings{}.epochs);

  std::vector<std::string> recent{"a", "b", "c"};
  app::remember_recent(recent, "b");
  CHECK(recent == std::vector<std::string>{"b", "a", "c"});
}

TEST_CASE("the studio trains with saae train's defaults, also over settings saved before them", "[ui]") {
  const ui::TrainSettings t = app::default_train_settings();
  CHECK(t.epochs == kTrainingDefaults.epochs);
  CHECK(t.min_steps == kTrainingDefaults.min_steps);
  CHECK(t.lr == kTrainingDefaults.lr);
  CHECK(t.cosine == (kTrainingDefaults.schedule == LrSchedule::cosine));
  const ModelConfig net = model_preset("default", ModelKind::csaae, 10, 2, 2);
  CHECK(t.hidden == net.H);
  CHECK(t.window == net.T);
  // A settings file of an older studio (epochs 30, lr 1e-3, no step budget)
  // is read for everything but its training recipe.
  const auto dir = test::scratch_dir("studio-settings-old").string();
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir + "/settings.json");
    f << R"({"model_path": "old.safetensors", "train": {"kind": 2, "epochs": 30, "lr": 0.001, "hidden": 64}})";
  }
  std::string warning;
  const app::StudioSettings back = app::load_settings(dir, warning);
  CHECK(warning.empty());
  CHECK(back.ui.model_path == "old.safetensors");
  CHECK(back.ui.train.epochs == kTrainingDefaults.epochs);
  CHECK(back.ui.train.hidden == net.H);
  CHECK(back.ui.train.lr == kTrainingDefaults.lr);
}
