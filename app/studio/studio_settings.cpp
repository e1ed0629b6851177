#include "app/studio/studio_settings.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/model/saae_model.h"
#include "core/model/trainer.h"
#include "ui/ui_scale.h"

namespace saae::app {

namespace fs = std::filesystem;
using nlohmann::json;

std::string config_dir(const std::string& flag) {
  if (!flag.empty()) return flag;
  if (const char* d = std::getenv("SAAE_STUDIO_CONFIG_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x) return (fs::path(x) / "saae-studio").string();
  if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".config" / "saae-studio").string();
  return (fs::current_path() / ".saae-studio").string();
}

namespace {

template <class T>
void read(const json& j, const char* key, T& value) {
  if (auto it = j.find(key); it != j.end() && !it->is_null()) value = it->get<T>();
}

}  // namespace

ui::TrainSettings default_train_settings() {
  const ModelConfig net = model_preset("default", ModelKind::csaae, 1, 1, 1);
  ui::TrainSettings t;
  t.epochs = kTrainingDefaults.epochs;
  t.min_steps = static_cast<int>(kTrainingDefaults.min_steps);
  t.cosine = kTrainingDefaults.schedule == LrSchedule::cosine;
  t.lr = kTrainingDefaults.lr;
  t.batch = kTrainingDefaults.batch;
  t.window = net.T;
  t.hidden = net.H;
  t.latent = net.Z;
  return t;
}

namespace {
StudioSettings default_settings() {
  StudioSettings s;
  s.ui.train = default_train_settings();
  return s;
}
}  // namespace

StudioSettings load_settings(const std::string& dir, std::string& warning) {
  warning.clear();
  const std::string path = (fs::path(dir) / "settings.json").string();
  if (!fs::exists(path)) return default_settings();
  try {
    return parse_settings(read_file(path), path, warning);
  } catch (const std::exception& e) {
    warning = path + ": ignored (" + e.what() + ")";
    return default_settings();
  }
}

StudioSettings parse_settings(const std::string& text, const std::string& name,
                              std::string& warning) {
  StudioSettings s = default_settings();
  warning.clear();
  try {
    const json j = json::parse(text);
    read(j, "recent", s.recent);
    read(j, "last_data", s.last_data);
    read(j, "character_recent", s.character_recent);
    read(j, "character", s.character);
    read(j, "character_path", s.ui.character_path);
    read(j, "character_skeleton", s.ui.character_skeleton);
    if (auto l = j.find("last_generated"); l != j.end() && l->is_object()) {
      read(*l, "model", s.last.model);
      read(*l, "activity", s.last.activity);
      read(*l, "emotion_a", s.last.emotion_a);
      read(*l, "emotion_b", s.last.emotion_b);
      read(*l, "mix", s.last.mix);
      read(*l, "z", s.last.z);
      read(*l, "origin", s.last.origin);
    }
    if (auto q = j.find("sequence"); q != j.end() && q->is_object()) {
      read(*q, "transition_s", s.transition_s);
      if (auto segs = q->find("segments"); segs != q->end() && segs->is_array())
        for (const json& e : *segs) {
          ui::SegmentView v;
          read(e, "activity", v.activity);
          read(e, "emotion_a", v.emotion_a);
          read(e, "emotion_b", v.emotion_b);
          read(e, "mix", v.mix);
          read(e, "seconds", v.seconds);
          read(e, "transition", v.transition);
          s.sequence.push_back(v);
        }
    }
    ui::UiState& u = s.ui;
    read(j, "data_path", u.data_path);
    read(j, "model_path", u.model_path);
    read(j, "export_path", u.export_path);
    read(j, "video_path", u.video_path);
    read(j, "export_fps", u.export_fps);
    read(j, "log_scale", u.log_scale);
    read(j, "show_validation", u.show_validation);
    read(j, "side_by_side", u.side_by_side);
    read(j, "foot_lock", u.foot_lock);
    read(j, "detail", u.detail);
    read(j, "loop_clip", u.loop_clip);
    if (auto c = j.find("compare"); c != j.end() && c->is_object()) {
      ui::CompareSettings& cs = u.compare;
      read(*c, "on", cs.on);
      for (int r = 0; r < ui::kCompareRoles; ++r)
        read(*c, ui::compare_role_name(static_cast<ui::CompareRole>(r)), cs.show[static_cast<std::size_t>(r)]);
      read(*c, "overlaid", cs.overlaid);
      read(*c, "contacts", cs.contacts);
      read(*c, "trails", cs.trails);
      read(*c, "trail_frames", cs.trail_frames);
      cs.trail_frames = std::clamp(cs.trail_frames, 2, 240);
    }
    read(j, "export_seconds", u.export_seconds);
    read(j, "seed", u.seed);
    int mode = static_cast<int>(u.slider_mode), by = static_cast<int>(u.colour_by);
    read(j, "slider_mode", mode);
    read(j, "colour_by", by);
    u.slider_mode = mode == 1 ? ui::SliderMode::Raw : ui::SliderMode::Principal;
    u.colour_by = by == 0 ? ui::ColourBy::Activity : ui::ColourBy::Emotion;
    // Training settings saved before the training defaults had a step
    // budget and a schedule (no "min_steps") were the defaults of their day,
    // which trained a statue: the current defaults replace them.
    if (auto t = j.find("train"); t != j.end() && t->is_object() && t->contains("min_steps")) {
      int kind = static_cast<int>(u.train.kind);
      read(*t, "kind", kind);
      u.train.kind = static_cast<ui::ModelKind>(std::clamp(kind, 0, 2));
      read(*t, "epochs", u.train.epochs);
      read(*t, "min_steps", u.train.min_steps);
      read(*t, "cosine", u.train.cosine);
      read(*t, "batch", u.train.batch);
      read(*t, "window", u.train.window);
      read(*t, "hidden", u.train.hidden);
      read(*t, "latent", u.train.latent);
      read(*t, "lr", u.train.lr);
      read(*t, "seed", u.train.seed);
      read(*t, "velocity_loss", u.train.velocity_loss);
      if (!(u.train.velocity_loss >= 0 && u.train.velocity_loss <= max_velocity_loss))
        u.train.velocity_loss = 0;
      read(*t, "amplitude_loss", u.train.amplitude_loss);
      if (!(u.train.amplitude_loss >= 0 && u.train.amplitude_loss <= max_amplitude_loss))
        u.train.amplitude_loss = 0;
    }
    if (auto l = j.find("layout"); l != j.end() && l->is_object()) {
      read(*l, "ui_size", u.layout.ui_size);
      u.layout.ui_size = ui::clamp_ui_size(u.layout.ui_size);
      read(*l, "arranged", u.layout.arranged);
      read(*l, "arrangement", u.layout.arrangement);
      u.layout.arrangement = std::clamp(u.layout.arrangement, 0, 2);
    }
    if (auto c = j.find("camera"); c != j.end() && c->is_object()) {
      read(*c, "yaw_deg", u.camera.yaw_deg);
      read(*c, "pitch_deg", u.camera.pitch_deg);
      read(*c, "zoom", u.camera.zoom);
      read(*c, "follow", u.camera.follow);
    }
  } catch (const std::exception& e) {
    warning = name + ": ignored (" + e.what() + ")";
    return default_settings();
  }
  return s;
}

void save_settings(const std::string& dir, const StudioSettings& s) {
  const std::string text = settings_text(s);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the settings folder: " + ec.message());
  write_file_atomic((fs::path(dir) / "settings.json").string(), text);
}

std::string settings_text(const StudioSettings& s) {
  const ui::UiState& u = s.ui;
  json segments = json::array();
  for (const ui::SegmentView& v : s.sequence)
    segments.push_back({{"activity", v.activity},
                        {"emotion_a", v.emotion_a},
                        {"emotion_b", v.emotion_b},
                        {"mix", v.mix},
                        {"seconds", v.seconds},
                        {"transition", v.transition}});
  json j = {{"recent", s.recent},
            {"last_data", s.last_data},
            {"character_recent", s.character_recent},
            {"character", s.character},
            {"character_path", u.character_path},
            {"character_skeleton", u.character_skeleton},
            {"last_generated",
             {{"model", s.last.model},
              {"activity", s.last.activity},
              {"emotion_a", s.last.emotion_a},
              {"emotion_b", s.last.emotion_b},
              {"mix", s.last.mix},
              {"z", s.last.z},
              {"origin", s.last.origin}}},
            {"sequence", {{"transition_s", s.transition_s}, {"segments", segments}}},
            {"data_path", u.data_path},
            {"model_path", u.model_path},
            {"export_path", u.export_path},
            {"video_path", u.video_path},
            {"export_fps", u.export_fps},
            {"log_scale", u.log_scale},
            {"show_validation", u.show_validation},
            {"side_by_side", u.side_by_side},
            {"foot_lock", u.foot_lock},
            {"detail", u.detail},
            {"loop_clip", u.loop_clip},
            {"compare",
             {{"on", u.compare.on},
              {"real", u.compare.show[0]},
              {"reconstruction", u.compare.show[1]},
              {"restyle", u.compare.show[2]},
              {"generated", u.compare.show[3]},
              {"overlaid", u.compare.overlaid},
              {"contacts", u.compare.contacts},
              {"trails", u.compare.trails},
              {"trail_frames", u.compare.trail_frames}}},
            {"export_seconds", u.export_seconds},
            {"seed", u.seed},
            {"slider_mode", static_cast<int>(u.slider_mode)},
            {"colour_by", static_cast<int>(u.colour_by)},
            {"train",
             {{"kind", static_cast<int>(u.train.kind)},
              {"epochs", u.train.epochs},
              {"min_steps", u.train.min_steps},
              {"cosine", u.train.cosine},
              {"batch", u.train.batch},
              {"window", u.train.window},
              {"hidden", u.train.hidden},
              {"latent", u.train.latent},
              {"lr", u.train.lr},
              {"seed", u.train.seed},
              {"velocity_loss", u.train.velocity_loss},
              {"amplitude_loss", u.train.amplitude_loss}}},
            {"layout",
             {{"ui_size", u.layout.ui_size},
              {"arranged", u.layout.arranged},
              {"arrangement", u.layout.arrangement}}},
            {"camera",
             {{"yaw_deg", u.camera.yaw_deg},
              {"pitch_deg", u.camera.pitch_deg},
              {"zoom", u.camera.zoom},
              {"follow", u.camera.follow}}}};
  return j.dump(2) + "\n";
}

void remember_recent(std::vector<std::string>& recent, const std::string& path) {
  if (path.empty()) return;
  recent.erase(std::remove(recent.begin(), recent.end(), path), recent.end());
  recent.insert(recent.begin(), path);
  if (recent.size() > 8) recent.resize(8);
}

}  // namespace saae::app
