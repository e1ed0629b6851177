// The App driven headless: commands applied as the panels would emit them,
// and synthetic mouse input through whole frames.
#include <imgui.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/studio/studio_app.h"
#include "core/base/atomic_file.h"
#include "core/data/demo_corpus.h"
#include "core/eval/metrics.h"
#include "core/formats/bvh.h"
#include "core/formats/gltf.h"
#include "core/model/training_data.h"
#include "core/synthesis/clip_plan.h"
#include "tests/test_paths.h"
#include "tests/ui/studio_fixtures.h"
#include "ui/panels.h"

using namespace saae;

using test::frames;
using test::headless;
using test::motion_difference;
using test::write_model;

TEST_CASE("the studio opens the demo corpus at first start and plays a picked clip", "[ui][app]") {
  app::App app(headless("app-demo"));
  REQUIRE(app.view.data.loaded);
  CHECK(app.view.data.clips.size() == app.dataset->clips.size());
  CHECK(app.view.data.activities.size() == 6);
  // Something plays at once: a walk of the demo corpus, and the caption says so.
  REQUIRE(app.view.play.has_motion);
  CHECK(app.view.play.title.find("walk") != std::string::npos);
  CHECK(app.view.play.title.find("demo corpus") != std::string::npos);
  app.apply(ui::cmd::SelectClip{5});
  CHECK(app.view.play.title.find(app.dataset->clips[5].name) != std::string::npos);
  frames(app, 10);
  CHECK(app.view.play.has_motion);
  CHECK(app.view.play.frames == app.dataset->clips[5].frames);
  CHECK(app.view.play.frame > 0);  // it plays
  app.apply(ui::cmd::OpenDataset{"/no/such/folder"});
  CHECK(app.view.data.loading == "/no/such/folder");  // read in the background
  app.wait_for_dataset();
  CHECK(app.view.data.loading.empty());
  CHECK_FALSE(app.view.data.error.empty());
  CHECK(app.view.data.loaded);  // the demo stays open
  CHECK(app.view.data.clips.size() == app.dataset->clips.size());
  // A good one read in the background replaces it; frames run meanwhile.
  const Dataset* before = app.dataset.get();
  app.apply(ui::cmd::OpenDataset{"demo"});
  CHECK_FALSE(app.view.data.loading.empty());
  app.apply(ui::cmd::OpenDataset{"/no/such/folder"});  // ignored: one read at a time
  frames(app, 3);
  app.wait_for_dataset();
  CHECK(app.view.data.error.empty());
  CHECK(app.dataset.get() != before);
  CHECK(app.view.data.clips.size() == 108);
}

TEST_CASE("changing the emotion changes the decoded clip", "[ui][app]") {
  auto o = headless("app-emotion");
  o.model = write_model(o.config_dir, 3);
  app::App app(o);
  REQUIRE(app.bundle);
  REQUIRE(app.view.model.emotions.size() == 6);
  app.apply(ui::cmd::SetLabels{0, 0, 0, 0});
  frames(app, 1);
  const Motion neutral = app.generated;
  REQUIRE(neutral.frames > 0);
  app.apply(ui::cmd::SetFootLock{false});
  frames(app, 1);
  const Motion raw_neutral = app.generated;
  app.apply(ui::cmd::SetFootLock{true});
  frames(app, 1);
  app.apply(ui::cmd::SetLabels{0, 2, 2, 0});  // sad
  frames(app, 1);
  const Motion sad = app.generated;
  CHECK(motion_difference(neutral, sad) > 1e-3);
  // Half sad, half angry lies between neither end.
  app.apply(ui::cmd::SetLabels{0, 2, 3, 0.5f});
  frames(app, 1);
  CHECK(motion_difference(app.generated, sad) > 1e-4);
  // Back to neutral gives the first motion again. The code has moved with
  // the labels there and back, which leaves it a rounding away from where
  // it was, and whole-frame choices over a 10 s clip can turn on that: the
  // foot lock's (where a contact starts, where a long one is cut for a
  // step) and the joins' (how many frames a window skips to meet the one
  // before in step, core/synthesis/synthesis.h). So the model's raw output
  // is checked against the first's, and the clip as the view shows it
  // against what the plan of these labels and this code decodes.
  app.apply(ui::cmd::SetLabels{0, 0, 0, 0});
  frames(app, 1);
  ClipPlan plan;
  plan.activity = 0;
  plan.emotion = 0;
  plan.code = app.view.gen.z;
  plan.frames = app.generated.frames;
  plan.foot_lock = app.ui.foot_lock;
  CHECK(motion_difference(app.generated, make_clip(*app.bundle, app::rig_of(*app.bundle), plan)) < 1e-6);
  app.apply(ui::cmd::SetFootLock{false});
  frames(app, 1);
  CHECK(motion_difference(app.generated, raw_neutral) < 0.01 * motion_difference(neutral, sad));
}

TEST_CASE("the detail checkbox shows a model's clip with its detail or the decoder's mean",
          "[ui][app]") {
  auto o = headless("app-detail");
  o.model = write_model(o.config_dir, 3);
  {
    // Every feature of every pair shakes a little (an AR(1) of 0.05).
    ModelBundle b = load_model_file(o.model);
    DetailNoise d = empty_detail(static_cast<int>(b.activities.size()),
                                 static_cast<int>(b.emotions.size()), b.model.config.D);
    for (size_t i = 0; i < d.ar.size(); i += kDetailStride)
      d.ar[i] = 0.5f, d.ar[i + kDetailOrder] = 0.05f;
    b.detail = d;
    save_model_file(o.model, b);
  }
  app::App app(o);
  REQUIRE(app.bundle);
  REQUIRE(app.bundle->detail);
  CHECK(app.ui.detail);
  app.apply(ui::cmd::SetLabels{0, 0, 0, 0});
  frames(app, 1);
  ClipPlan plan;
  plan.code = app.view.gen.z;
  plan.frames = app.generated.frames;
  CHECK(motion_difference(app.generated, make_clip(*app.bundle, app::rig_of(*app.bundle), plan)) <
        1e-6);
  plan.detail = false;
  const Motion mean = make_clip(*app.bundle, app::rig_of(*app.bundle), plan);
  CHECK(motion_difference(app.generated, mean) > 1e-4);
  app.apply(ui::cmd::SetDetail{false});
  frames(app, 1);
  CHECK_FALSE(app.ui.detail);
  CHECK(motion_difference(app.generated, mean) < 1e-6);
}

TEST_CASE("dragging the latent map point in a studio frame changes z and the motion", "[ui][app]") {
  auto o = headless("app-drag");
  o.model = write_model(o.config_dir, 4);
  app::App app(o);
  REQUIRE(app.bundle);
  REQUIRE(app.view.model.map.size() == app.dataset->clips.size());
  frames(app, 2);
  const std::vector<float> z0 = app.view.gen.z;
  const Motion m0 = app.generated;
  const ui::Rect map = ui::studio_layout(1280, 800, 1).rect_of(ui::Panel::LatentMap);
  // Press inside the map (below the colour toggle), then drag with the button held.
  const float x = map.x + map.w * 0.4f, y = map.y + map.h * 0.6f;
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = ImVec2(x, y);
  io.MouseDown[0] = false;
  frames(app, 1);
  io.MouseDown[0] = true;
  frames(app, 1);
  io.MousePos = ImVec2(x + 50, y - 30);
  frames(app, 2);
  io.MouseDown[0] = false;
  frames(app, 1);
  REQUIRE(app.view.gen.z.size() == z0.size());
  double moved = 0;
  for (std::size_t i = 0; i < z0.size(); ++i) moved += std::abs(app.view.gen.z[i] - z0[i]);
  CHECK(moved > 1e-3);
  CHECK(motion_difference(app.generated, m0) > 1e-5);
}

TEST_CASE("Start then Stop leaves a consistent trainer and a usable model", "[ui][app]") {
  app::App app(headless("app-train"));
  ui::TrainSettings s;
  s.kind = ui::ModelKind::ConditionalSaae;
  s.epochs = 200;  // far more than the test waits for
  s.batch = 8;
  s.window = 16;
  s.hidden = 16;
  s.latent = 4;
  s.velocity_loss = 10;
  s.amplitude_loss = 0.5f;
  app.apply(ui::cmd::StartTraining{s});
  // The windows are cut on a thread of their own; the trainer starts on a
  // later frame.
  REQUIRE(app.view.training.error.empty());
  app.wait_for_training_start();
  REQUIRE(app.view.training.error.empty());
  REQUIRE(app.trainer);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (app.view.training.step < 20 && std::chrono::steady_clock::now() < deadline) {
    app.frame(1.0 / 60);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  REQUIRE(app.view.training.step >= 20);
  CHECK(app.view.training.state == ui::TrainState::Running);
  // A second Start while running is refused, not a second trainer.
  app.apply(ui::cmd::StartTraining{s});
  CHECK_FALSE(app.view.training.error.empty());
  app.apply(ui::cmd::StopTraining{});
  while (app.trainer && std::chrono::steady_clock::now() < deadline) {
    app.frame(1.0 / 60);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  REQUIRE_FALSE(app.trainer);  // joined and released
  CHECK(app.view.training.state == ui::TrainState::Finished);
  // The caption says how the model that plays was made, and from which centre.
  frames(app, 1);
  CHECK(app.view.play.title.find("trained here") != std::string::npos);
  if (app.bundle && app.bundle->label_latents) CHECK(app.view.play.title.find("the labels' centre") != std::string::npos);
  CHECK(app.view.play.title.find("prior's centre") == std::string::npos);
  REQUIRE(app.bundle);
  CHECK(app.bundle->model.config.Z == 4);
  // The network is saae train's: a csaae's discriminator sees the labels, so
  // its first layer reads z and both one-hots, Z + A + E inputs.
  CHECK(app.bundle->model.config.disc_labels);
  const int labels =
      static_cast<int>(app.dataset->activities.size() + app.dataset->emotions.size());
  std::vector<int> first_layer;
  for (const NamedTensor& t : named_tensors(app.bundle->model))
    if (t.name == "disc.0.weight") first_layer = t.shape;
  REQUIRE(first_layer.size() == 2);
  CHECK(first_layer[1] == 4 + labels);
  // and its encoder reads the frames both ways, its decoder a clock.
  CHECK(app.bundle->model.config.bidirectional_encoder);
  CHECK_FALSE(app.bundle->model.config.reverse_encoder);
  CHECK(app.bundle->model.config.decoder_clock == 5);
  REQUIRE_FALSE(app.view.training.train_curves.empty());
  const ui::LossSeries& rec = app.view.training.train_curves[0];
  CHECK(rec.x.size() >= 20);
  CHECK(rec.x.back() <= static_cast<float>(app.view.training.step));
  CHECK(std::isfinite(rec.y.back()));
  CHECK(app.view.gen.z.size() == 4);
  CHECK(app.view.play.has_motion);
  // The stopped model can be saved, and training can start again.
  const std::string path = test::scratch_dir("app-train-save").string() + "/m.safetensors";
  app.apply(ui::cmd::SaveModel{path});
  CHECK(app.view.training.error.empty());
  CHECK(load_model_file(path).model.config.Z == 4);
  CHECK(load_model_file(path).model.config.disc_labels);
  CHECK(load_model_file(path).model.config.decoder_clock == 5);
  // The panel's velocity and amplitude weights are the model's, as
  // --velocity-loss and --amplitude-loss are.
  CHECK(app.bundle->model.config.velocity_loss == 10);
  CHECK(load_model_file(path).model.config.velocity_loss == 10);
  CHECK(app.bundle->model.config.amplitude_loss == 0.5f);
  CHECK(load_model_file(path).model.config.amplitude_loss == 0.5f);
  s.epochs = 1;
  app.apply(ui::cmd::StartTraining{s});
  app.wait_for_training_start();
  CHECK(app.trainer);
  // A window longer than every clip: the error comes back from the
  // preparing thread into the Training panel, and no trainer starts.
  app.apply(ui::cmd::StopTraining{});
  while (app.trainer && std::chrono::steady_clock::now() < deadline + std::chrono::seconds(60)) {
    app.frame(1.0 / 60);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  REQUIRE_FALSE(app.trainer);
  s.window = 100000;
  app.apply(ui::cmd::StartTraining{s});
  app.wait_for_training_start();
  CHECK_FALSE(app.trainer);
  CHECK(app.view.training.error.find("frames a window needs") != std::string::npos);
}

TEST_CASE(
    "the Training panel's width, step budget and loss weights follow the open dataset while they "
    "are a default",
    "[ui][app]") {
  auto o = headless("app-sizing");
  app::App app(o);
  REQUIRE(app.dataset);
  const ModelConfig preset = model_preset("default", ModelKind::csaae, 1, 1, 1);
  // The demo corpus is small: saae train's narrower network, trained longer.
  const long demo_windows = training_window_count(*app.dataset, 64, 16, app.ui.train.seed);
  CHECK(demo_windows == make_training_data(*app.dataset, 64, 16, app.ui.train.seed).train.count());
  REQUIRE(small_corpus(demo_windows));
  const auto small_defaults = [&] {
    CHECK(app.ui.train.hidden == kTrainingDefaults.small_corpus_hidden);
    CHECK(app.ui.train.min_steps == kTrainingDefaults.small_corpus_min_steps);
    CHECK(app.ui.train.velocity_loss == kTrainingDefaults.small_corpus_velocity_loss);
    CHECK(app.ui.train.amplitude_loss == kTrainingDefaults.small_corpus_amplitude_loss);
  };
  const auto large_defaults = [&] {
    CHECK(app.ui.train.hidden == preset.H);
    CHECK(app.ui.train.min_steps == kTrainingDefaults.min_steps);
    CHECK(app.ui.train.velocity_loss == 0.0f);
    CHECK(app.ui.train.amplitude_loss == 0.0f);
  };
  REQUIRE(kTrainingDefaults.small_corpus_velocity_loss > 0.0f);
  small_defaults();
  // Windows of 16 frames cut the same clips into more windows than a small
  // corpus has: the sizes and the loss follow the window length as it is
  // typed, and come back with it.
  REQUIRE_FALSE(small_corpus(training_window_count(*app.dataset, 16, 4, app.ui.train.seed)));
  app.ui.train.window = 16;
  frames(app, 1);
  large_defaults();
  app.ui.train.window = 64;
  frames(app, 1);
  small_defaults();
  // A loss weight of the user's own stays while the width follows; so does
  // a width of the user's own while the weights follow.
  app.ui.train.velocity_loss = 3;
  app.ui.train.window = 16;
  frames(app, 1);
  CHECK(app.ui.train.hidden == preset.H);
  CHECK(app.ui.train.velocity_loss == 3.0f);
  app.ui.train.velocity_loss = 0;
  app.ui.train.amplitude_loss = 0;  // the reference loss: a default again
  app.ui.train.hidden = 96;
  app.ui.train.window = 64;
  frames(app, 1);
  CHECK(app.ui.train.hidden == 96);
  CHECK(app.ui.train.velocity_loss == kTrainingDefaults.small_corpus_velocity_loss);
  CHECK(app.ui.train.amplitude_loss == kTrainingDefaults.small_corpus_amplitude_loss);
  app.ui.train.hidden = kTrainingDefaults.small_corpus_hidden;
  app.ui.train.min_steps = static_cast<int>(kTrainingDefaults.small_corpus_min_steps);
  // Five takes of every pair are no small corpus: the preset's width, step
  // budget and the reference loss come back.
  DemoCorpusOptions takes;
  takes.takes = 5;
  const std::filesystem::path folder = std::filesystem::path(o.config_dir) / "five-takes";
  for (const LabelledMotion& m : demo_motions(takes)) {
    const std::filesystem::path d =
        folder / demo_activities().at(m.activity) / demo_emotions().at(m.emotion);
    std::filesystem::create_directories(d);
    save_bvh((d / (m.name + ".bvh")).string(), m.motion);
  }
  app.apply(ui::cmd::OpenDataset{folder.string()});
  app.wait_for_dataset();
  REQUIRE(app.dataset->clips.size() == 180);
  CHECK_FALSE(small_corpus(training_window_count(*app.dataset, 64, 16, app.ui.train.seed)));
  large_defaults();
  // A width of the user's own stays, whatever opens.
  app.ui.train.hidden = 96;
  app.apply(ui::cmd::OpenDataset{"demo"});
  app.wait_for_dataset();
  REQUIRE(app.dataset->clips.size() == 108);
  CHECK(app.ui.train.hidden == 96);
  CHECK(app.ui.train.min_steps == kTrainingDefaults.min_steps);
}

TEST_CASE("loading a corrupt model shows an error and keeps the previous model", "[ui][app]") {
  auto o = headless("app-corrupt");
  o.model = write_model(o.config_dir, 5);
  app::App app(o);
  REQUIRE(app.bundle);
  app.apply(ui::cmd::Randomise{9});
  frames(app, 1);
  const auto weights = app.bundle->model.dec;
  const std::vector<float> z = app.view.gen.z;
  const Motion before = app.generated;
  std::string bytes = read_file(o.model);
  bytes.resize(bytes.size() / 2);
  const std::string bad = o.config_dir + "/truncated.safetensors";
  write_file_atomic(bad, bytes);
  app.apply(ui::cmd::LoadModel{bad});
  frames(app, 1);
  CHECK(app.view.training.error.find("truncated.safetensors") != std::string::npos);
  REQUIRE(app.bundle);
  CHECK(app.bundle->model.dec == weights);
  CHECK(app.view.gen.z == z);
  CHECK(motion_difference(app.generated, before) < 1e-6);
  app.apply(ui::cmd::LoadModel{o.config_dir + "/missing.safetensors"});
  CHECK(app.view.training.error.find("missing.safetensors") != std::string::npos);
  CHECK(app.bundle->model.dec == weights);
}

TEST_CASE("export writes the generated motion as BVH with the frames and rate asked", "[ui][app]") {
  auto o = headless("app-export");
  o.model = write_model(o.config_dir, 6);
  app::App app(o);
  app.apply(ui::cmd::Randomise{2});
  frames(app, 1);
  const std::string path = o.config_dir + "/out.bvh";
  app.apply(ui::cmd::ExportBvh{path, 45, 24});
  CHECK(app.view.exporting.error.empty());
  const BvhReadResult r = load_bvh(path);
  CHECK(r.motion.frames == 45);
  CHECK(r.motion.frame_time == Approx(1.0 / 24).epsilon(1e-4));
  CHECK(r.motion.joint_count() == app.dataset->joints());
  // A loop clip exports as a loop at the model's rate and at any other:
  // resampled, its seam runs into the first frame instead of holding the last.
  app.apply(ui::cmd::SetLoopClip{true});
  frames(app, 1);
  double model_rate_gap = 0;
  for (float fps : {30.0f, 24.0f}) {
    CAPTURE(fps);
    app.apply(ui::cmd::ExportBvh{path, 45, fps});
    CHECK(app.view.exporting.error.empty());
    const Motion loop = load_bvh(path).motion;
    CHECK(loop.frames == 45);
    CHECK(motion_stats(loop).loop_gap_over_step < 2);
    if (fps == 30.0f) model_rate_gap = motion_stats(loop).loop_gap_over_step;
  }
  // The open clip's last frame does not flow into its first: its seam is
  // more than twice the loop's.
  CHECK(motion_stats(r.motion).loop_gap_over_step > 2 * model_rate_gap);
  app.apply(ui::cmd::SetLoopClip{false});
  frames(app, 1);
  // glTF beside it, under the same name with its own extension.
  app.apply(ui::cmd::ExportGltf{path, 45, 24});
  CHECK(app.view.exporting.error.empty());
  const Motion g = load_gltf(o.config_dir + "/out.glb");
  CHECK(g.frames == 45);
  CHECK(g.joint_count() == app.dataset->joints());
  app.apply(ui::cmd::ExportBvh{o.config_dir + "/no/such/dir/out.bvh", 0, 30});
  CHECK_FALSE(app.view.exporting.error.empty());
  CHECK(std::filesystem::exists(path));  // the earlier file is untouched
}

TEST_CASE("a headless run writes its statistics and a screenshot of the panels", "[ui][app]") {
  auto o = headless("app-run");
  o.frames = 4;
  o.width = 640;
  o.height = 400;
  o.stats = o.config_dir + "/stats.json";
  o.screenshot = o.config_dir + "/shot.png";
  app::App app(o);
  REQUIRE(app.run() == 0);
  const auto j = nlohmann::json::parse(read_file(o.stats));
  CHECK(j.at("frames").get<int>() == 4);
  CHECK(j.at("frame_ms_p95").get<double>() >= j.at("frame_ms_p50").get<double>());
  CHECK(j.contains("train_steps"));
  const std::string png = read_file(o.screenshot);
  REQUIRE(png.size() > 1000);
  CHECK(png.substr(1, 3) == "PNG");
}

TEST_CASE("with label latents the code follows its labels' centre", "[ui][app][label_latents]") {
  auto o = headless("app-label-latents");
  o.model = write_model(o.config_dir, 4, true);
  app::App app(o);
  REQUIRE(app.bundle);
  REQUIRE(app.bundle->label_latents);
  const int E = 6;
  // A model loaded from a file starts at the centre of its first labels, pair 0.
  CHECK(app.view.gen.origin == "the labels' centre");
  auto all_near = [](const std::vector<float>& z, float v, float tol) {
    for (float x : z)
      if (std::abs(x - v) > tol) return false;
    return !z.empty();
  };
  for (float v : app.view.gen.z) CHECK(v == 0.0f);
  app.apply(ui::cmd::SetLabels{1, 2, 2, 0});  // pair 1 * E + 2 = 8
  CHECK(app.view.gen.z[3] == Approx(8.0f));  // moved with its labels
  app.apply(ui::cmd::ResetZ{});
  CHECK(all_near(app.view.gen.z, 8.0f, 1e-5f));
  // An offset from the centre is kept when the labels change.
  std::vector<float> z = app.view.gen.z;
  z[0] += 0.5f;
  app.apply(ui::cmd::SetZ{z});
  app.apply(ui::cmd::SetLabels{1, 4, 4, 0});  // pair 1 * E + 4 = 10
  CHECK(app.view.gen.z[0] == Approx(10.5f));
  CHECK(app.view.gen.z[1] == Approx(10.0f));
  // Half of emotion 4, half of 5: between the two centres.
  app.apply(ui::cmd::ResetZ{});
  app.apply(ui::cmd::SetLabels{1, 4, 5, 0.5f});
  CHECK(all_near(app.view.gen.z, 10.5f, 1e-4f));
  // Randomise draws within a few spreads of the centre.
  app.apply(ui::cmd::SetLabels{2, 0, 0, 0});
  app.apply(ui::cmd::Randomise{5});
  CHECK(all_near(app.view.gen.z, 2.0f * E, 0.06f));
  CHECK_FALSE(all_near(app.view.gen.z, 2.0f * E, 1e-6f));
  // Frames (and their latent map) leave the file's own latents alone.
  frames(app, 3);
  CHECK(app.bundle->label_latents->mean(8, 0) == 8.0f);

  // A csaae file without them gets them fitted to the latent map's codes.
  auto o2 = headless("app-label-latents-fitted");
  o2.model = write_model(o2.config_dir, 4, false);
  app::App bare(o2);
  frames(bare, 2);
  REQUIRE(bare.bundle->label_latents);
  CHECK(bare.bundle->label_latents->A == 6);
  long counted = 0;
  for (int c : bare.bundle->label_latents->count) counted += c;
  CHECK(counted == static_cast<long>(bare.dataset->clips.size()));  // one code per clip
}

TEST_CASE("the next session opens on the last session's model, labels and code", "[ui][app][first_sight]") {
  auto o = headless("app-last-session");
  o.save_settings = true;
  const std::string model = write_model(o.config_dir, 8, true);
  std::vector<float> z;
  {
    auto first = o;
    first.model = model;
    app::App app(first);
    REQUIRE(app.bundle);
    app.apply(ui::cmd::SetLabels{2, 3, 3, 0});
    z = app.view.gen.z;
    z[1] += 0.25f;
    app.apply(ui::cmd::SetZ{z});
    frames(app, 1);
    CHECK(app.view.play.title.find(std::filesystem::path(model).filename().string()) != std::string::npos);
  }
  app::App app(o);  // no --model: the settings name it
  REQUIRE(app.bundle);
  CHECK(app.view.gen.activity == 2);
  CHECK(app.view.gen.emotion_a == 3);
  CHECK(app.view.gen.z == z);
  frames(app, 1);
  REQUIRE(app.view.play.has_motion);
  const std::string& title = app.view.play.title;
  CHECK(title.find(app.bundle->activities[2] + ", " + app.bundle->emotions[3]) != std::string::npos);
  CHECK(title.find("edited") != std::string::npos);
  CHECK(title.find(std::filesystem::path(model).filename().string()) != std::string::npos);
  // The file gone: the demo clip plays instead.
  std::filesystem::remove(model);
  app::App later(o);
  CHECK_FALSE(later.bundle);
  CHECK(later.view.play.has_motion);
  CHECK(later.view.play.title.find("clip ") == 0);
}

TEST_CASE("a clip shorter than the model's window, down to half of it, is encoded held to one",
          "[ui][app]") {
  const auto dir = test::scratch_dir("studio_short_clip");
  const ModelBundle b = load_model_file(test::write_model(dir.string(), 3));
  const int T = b.model.config.T;
  Dataset d = load_dataset_or_demo("demo");
  // Clip 0 cut to T - 3 frames, clip 1 to under half a window.
  for (auto [c, n] : {std::pair{0, T - 3}, std::pair{1, T / 2 - 1}}) {
    d.clips[c].frames = n;
    d.clips[c].features.conservativeResize(n, Eigen::NoChange);
  }
  Workspace ws;
  const app::EncodedClip e = app::encode_clip(b, d, 0, ws);
  CHECK(e.z.size() == static_cast<std::size_t>(b.model.config.Z));
  // The original shown beside it is the held window: T frames, standing
  // in the clip's first pose before it.
  CHECK(e.original.frames == T);
  CHECK(e.original.rotation(0, 3).isApprox(e.original.rotation(1, 3)));
  CHECK_THROWS_WITH(app::encode_clip(b, d, 1, ws), Catch::Contains("shorter than half"));
  // The latent map has a code for the held clip, none for the shorter one.
  const app::LatentMap map = app::latent_map(b, d);
  CHECK(std::count(map.clips.begin(), map.clips.end(), 0) == 1);
  CHECK(std::count(map.clips.begin(), map.clips.end(), 1) == 0);
}
