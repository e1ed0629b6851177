// app/studio/session/studio_session.cpp: the session on disk.
//
// Sections:
//   1. The session folder, its record and the writer's thread
//   2. The App's autosave, recovery and end of session
#include "app/studio/session/studio_session.h"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/studio/studio_app.h"
#include "core/base/atomic_file.h"
#include "core/base/error.h"

namespace saae::app {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------- 1. The session folder

namespace {

constexpr int kSessionVersion = 1;

json curves_json(const std::vector<ui::LossSeries>& curves) {
  json a = json::array();
  for (const ui::LossSeries& c : curves) a.push_back({{"name", c.name}, {"x", c.x}, {"y", c.y}});
  return a;
}

std::vector<ui::LossSeries> curves_from(const json& a) {
  std::vector<ui::LossSeries> out;
  if (!a.is_array()) return out;
  for (const json& c : a) {
    ui::LossSeries s{c.at("name").get<std::string>(), c.at("x").get<std::vector<float>>(),
                     c.at("y").get<std::vector<float>>()};
    if (s.x.size() == s.y.size()) out.push_back(std::move(s));
  }
  return out;
}

// 1320 -> "1,320".
std::string grouped(long n) {
  std::string digits = std::to_string(n < 0 ? -n : n), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return n < 0 ? "-" + out : out;
}

std::string local_time_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[16];
  std::strftime(buf, sizeof buf, "%H:%M", &tm);
  return buf;
}

// The N of "model-N.safetensors", or -1.
int model_number(const std::string& name) {
  const std::string head = "model-", tail = ".safetensors";
  if (name.size() <= head.size() + tail.size() || name.rfind(head, 0) != 0 ||
      name.compare(name.size() - tail.size(), tail.size(), tail) != 0)
    return -1;
  const std::string n = name.substr(head.size(), name.size() - head.size() - tail.size());
  if (n.empty() || n.size() > 9 || n.find_first_not_of("0123456789") != std::string::npos)
    return -1;
  return std::stoi(n);
}

}  // namespace

std::string session_dir(const std::string& config) {
  return (fs::path(config) / "session").string();
}

std::string session_checkpoint_path(const std::string& config) {
  return (fs::path(session_dir(config)) / "training.ckpt").string();
}

std::optional<SessionRecord> read_session(const std::string& config, std::string& warning) {
  warning.clear();
  const fs::path dir = session_dir(config);
  const std::string path = (dir / "session.json").string();
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  SessionRecord r;
  try {
    const json j = json::parse(read_file(path));
    if (j.at("format").get<std::string>() != "saae-studio-session")
      throw Error("it is not a studio session");
    if (j.at("version").get<int>() != kSessionVersion)
      throw Error("it is of version " + std::to_string(j.at("version").get<int>()));
    r.saved_at = j.at("saved_at").get<std::string>();
    r.data = j.at("data").get<std::string>();
    std::string settings_warning;
    r.settings = parse_settings(j.at("settings").dump(), path, settings_warning);
    if (!settings_warning.empty()) throw Error(settings_warning);
    if (const json& m = j.at("model"); m.is_string()) {
      const std::string name = m.get<std::string>();
      if (model_number(name) < 0)
        throw Error("its model file name '" + name + "' is not one of a session");
      r.model_path = (dir / name).string();
      r.has_model = fs::exists(r.model_path, ec);
    }
    r.model_unsaved = j.at("model_unsaved").get<bool>();
    r.model_kind = j.at("model_kind").get<std::string>();
    r.model_source = j.at("model_source").get<std::string>();
    r.model_steps = j.at("model_steps").get<long>();
    r.training = j.at("training").get<bool>() && fs::exists(session_checkpoint_path(config), ec);
    r.train_curves = curves_from(j.at("train_curves"));
    r.val_curves = curves_from(j.at("val_curves"));
  } catch (const std::exception& e) {
    warning = path + ": the last session could not be recovered (" + e.what() + ")";
    return std::nullopt;
  }
  return r;
}

std::string recovery_message(const SessionRecord& r) {
  std::string what;
  if (r.has_model && r.model_unsaved)
    what =
        "a " + r.model_kind + " trained " + grouped(r.model_steps) + " steps, not saved to a file";
  else if (r.has_model)
    what = "the model " + fs::path(r.settings.last.model).filename().string();
  else
    what = "the sequence and the settings";
  if (!r.settings.sequence.empty())
    what += ", a sequence of " + std::to_string(r.settings.sequence.size()) + " segment" +
            (r.settings.sequence.size() == 1 ? "" : "s");
  std::string msg = "Recovered the session of " + r.saved_at + ": " + what;
  if (r.training) msg += "; its training can go on (Resume)";
  return msg;
}

SessionWriter::SessionWriter(std::string config) : config_(std::move(config)) {
  // Model files go on from the newest number on disk, so that a new file
  // never replaces the one the session on disk names.
  std::error_code ec;
  for (fs::directory_iterator it(session_dir(config_), ec), end; !ec && it != end; it.increment(ec))
    model_number_ = std::max(model_number_, model_number(it->path().filename().string()));
  thread_ = std::thread([this] { run(); });
}

SessionWriter::~SessionWriter() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void SessionWriter::post(SessionRecord record, std::shared_ptr<const ModelBundle> model) {
  {
    std::lock_guard lock(mutex_);
    // A model handed over with a record that is then replaced is still
    // written with the newer one, unless it brings its own.
    if (!model && pending_) model = pending_->model;
    pending_ = Job{std::move(record), std::move(model)};
    discard_ = false;
  }
  cv_.notify_all();
}

void SessionWriter::flush() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return !pending_ && !discard_ && !busy_; });
}

void SessionWriter::discard() {
  {
    std::lock_guard lock(mutex_);
    pending_.reset();
    discard_ = true;
  }
  cv_.notify_all();
  flush();
}

std::string SessionWriter::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

long SessionWriter::written() const {
  std::lock_guard lock(mutex_);
  return written_;
}

void SessionWriter::run() {
  const fs::path dir = session_dir(config_);
  std::unique_lock lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return pending_ || discard_ || quit_; });
    if (discard_) {
      discard_ = false;
      busy_ = true;
      lock.unlock();
      std::error_code ec;
      fs::remove_all(dir, ec);
      model_name_.clear();
      lock.lock();
      busy_ = false;
      error_ = ec ? dir.string() + ": the session could not be removed: " + ec.message() : "";
      cv_.notify_all();
      continue;
    }
    if (pending_) {
      Job job = std::move(*pending_);
      pending_.reset();
      busy_ = true;
      lock.unlock();
      std::string err;
      try {
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec) throw Error(dir.string() + ": cannot create the session folder: " + ec.message());
        // The model first, under a name of its own: the session on disk
        // still names the previous one until session.json is replaced.
        if (job.model) {
          const std::string name = "model-" + std::to_string(model_number_ + 1) + ".safetensors";
          save_model_file((dir / name).string(), *job.model);
          ++model_number_;
          model_name_ = name;
        }
        const SessionRecord& r = job.record;
        json settings = json::parse(settings_text(r.settings));
        const json j = {
            {"format", "saae-studio-session"},
            {"version", kSessionVersion},
            {"saved_at", local_time_now()},
            {"data", r.data},
            {"settings", settings},
            {"model", r.has_model && !model_name_.empty() ? json(model_name_) : json(nullptr)},
            {"model_unsaved", r.model_unsaved},
            {"model_kind", r.model_kind},
            {"model_source", r.model_source},
            {"model_steps", r.model_steps},
            {"training", r.training},
            {"train_curves", curves_json(r.train_curves)},
            {"val_curves", curves_json(r.val_curves)}};
        write_file_atomic((dir / "session.json").string(), j.dump() + "\n");
        // Older model files are named by no session now.
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
          const std::string name = it->path().filename().string();
          if (model_number(name) >= 0 && name != model_name_) {
            std::error_code rm;
            fs::remove(it->path(), rm);
          }
        }
      } catch (const std::exception& e) {
        err = std::string("autosave failed, the studio goes on: ") + e.what();
      }
      lock.lock();
      busy_ = false;
      error_ = err;
      if (err.empty()) ++written_;
      cv_.notify_all();
      continue;
    }
    if (quit_) return;
  }
}

// ---------------------------------------------------------------- 2. The App's session

namespace {
bool under_way(const Trainer* t) {
  return t && (t->state() == TrainerState::running || t->state() == TrainerState::paused ||
               t->state() == TrainerState::idle);
}
}  // namespace

SessionRecord App::session_record() const {
  SessionRecord r;
  r.data = settings.last_data;
  r.settings = settings;
  r.settings.ui = ui;
  r.settings.recent = view.data.recent;
  r.settings.sequence = view.sequence.segments;
  r.settings.transition_s = view.sequence.transition_s;
  const ui::GenerateView& g = view.gen;
  std::error_code ec;
  const std::string file =
      bundle_file.empty() ? std::string() : fs::absolute(bundle_file, ec).string();
  r.settings.last = {file, g.activity, g.emotion_a, g.emotion_b, g.emotion_mix, g.z, g.origin};
  r.has_model = bundle.has_value();
  r.model_unsaved = bundle && bundle_file.empty();
  r.model_kind = bundle ? std::string(model_kind_name(bundle->model.config.kind)) : std::string();
  r.model_source = model_source;
  // The figures of the model on disk, which, while training, is not the
  // newest snapshot but the one of the last model autosave.
  r.model_steps = autosave_steps;
  r.train_curves = autosave_train_curves;
  r.val_curves = autosave_val_curves;
  r.training = under_way(trainer.get()) || training_prep.valid() || !resume_checkpoint.empty();
  return r;
}

void App::autosave(double dt, bool force) {
  if (!session) return;
  autosave_age += dt;
  autosave_model_age += dt;
  if (!force && autosave_age < 1.0) return;
  autosave_age = 0;
  if (const std::string err = session->error(); err != view.training.error && !err.empty())
    view.training.error = err;
  const bool training = under_way(trainer.get());
  // A model in training changes at every snapshot: it is autosaved as often
  // as its run is checkpointed; any other at once.
  const bool model_changed = bundle && model_version != autosave_model;
  const bool write_model =
      model_changed && (force || !training || autosave_model_age >= options.checkpoint_seconds);
  std::shared_ptr<const ModelBundle> model;
  if (write_model) {
    model = std::make_shared<const ModelBundle>(*bundle);
    autosave_model = model_version;
    autosave_model_age = 0;
    autosave_steps = model_steps();
    autosave_train_curves = view.training.train_curves;
    autosave_val_curves = view.training.val_curves;
  }
  if (!bundle) autosave_steps = 0;
  SessionRecord r = session_record();
  const std::string key = settings_text(r.settings) + "|" + r.data + "|" + r.model_source + "|" +
                          std::to_string(r.has_model) + std::to_string(r.model_unsaved) +
                          std::to_string(r.training) + "|" + std::to_string(r.model_steps);
  if (!model && key == autosave_key) return;
  autosave_key = key;
  session->post(std::move(r), std::move(model));
}

void App::recover(const SessionRecord& r) {
  ui::TrainingView& t = view.training;
  if (r.has_model) {
    try {
      ModelBundle b = load_model_file(r.model_path);
      model_source = r.model_source;
      // A model trained here follows its run again once Resume continues it.
      set_model(std::move(b), r.model_unsaved);
      bundle_file = r.model_unsaved ? std::string() : r.settings.last.model;
      t.model_path = bundle_file;
    } catch (const std::exception& e) {
      t.error = std::string("the recovered model could not be read: ") + e.what();
    }
  }
  const LastGenerated& last = r.settings.last;
  if (bundle && last.z.size() == static_cast<std::size_t>(bundle->model.config.Z)) {
    const ModelConfig& cfg = bundle->model.config;
    ui::GenerateView& g = view.gen;
    g.activity = std::clamp(last.activity, 0, std::max(cfg.A - 1, 0));
    g.emotion_a = std::clamp(last.emotion_a, 0, std::max(cfg.E - 1, 0));
    g.emotion_b = std::clamp(last.emotion_b, 0, std::max(cfg.E - 1, 0));
    g.emotion_mix = std::clamp(last.mix, 0.0f, 1.0f);
    g.z = last.z;
    g.origin = last.origin;
    regenerate = true;
  }
  view.sequence.segments = r.settings.sequence;
  view.sequence.transition_s = r.settings.transition_s;
  t.train_curves = r.train_curves;
  t.val_curves = r.val_curves;
  t.step = r.model_steps;
  if (r.training) {
    resume_checkpoint = session_checkpoint_path(config);
    t.state = ui::TrainState::Paused;
  }
  recovered = recovery_message(r);
  t.status = recovered;
  std::fprintf(stderr, "saae-studio: %s\n", recovered.c_str());
  // What was recovered is the session now, model and all.
  autosave_steps = r.model_steps;
  autosave_train_curves = r.train_curves;
  autosave_val_curves = r.val_curves;
}

void App::end_session() {
  // A run under way stops here, so that its checkpoint holds its last step.
  wait_for_training_start();
  const bool training = under_way(trainer.get()) || !resume_checkpoint.empty();
  if (under_way(trainer.get())) {
    trainer->stop();
    trainer->join();
    resume_checkpoint = session_checkpoint_path(config);
  }
  // Nothing that is not in a file already (or the user chose to drop it):
  // the next launch starts afresh from the settings.
  const bool keep =
      session_end == SessionEnd::keep ||
      (session_end == SessionEnd::automatic && (training || (bundle && bundle_file.empty())));
  if (!keep) {
    session->discard();
    return;
  }
  autosave(0, /*force=*/true);
  session->flush();
}

}  // namespace saae::app
