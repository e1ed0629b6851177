// app/studio/studio_commands.cpp: what the App does with the panels' commands, and
// the per-frame work on the core side (trainer snapshots, decoding, playback).
//
// Every failure on user input (a bad folder, a corrupt model file, a NaN in
// training, an unwritable export path) lands in the error field of the panel
// that asked, and leaves the previous dataset, model and motion in place.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>

#include "app/studio/studio_app.h"
#include "app/studio/overloaded.h"
#include "core/model/checkpoint/checkpoint.h"
#include "core/model/saae_model.h"
#include "core/motion/foot_contacts.h"
#include "core/motion/foot_lock.h"
#include "core/motion/kinematics.h"
#include "core/motion/resample.h"
#include "core/formats/bvh.h"
#include "core/formats/gltf.h"
#include "core/base/error.h"
#include "render/motion_scene.h"

namespace saae::app {

namespace {

ModelKind core_kind(ui::ModelKind k) {
  switch (k) {
    case ui::ModelKind::Seq2Seq: return ModelKind::seq2seq;
    case ui::ModelKind::Saae: return ModelKind::saae;
    case ui::ModelKind::ConditionalSaae: return ModelKind::csaae;
  }
  return ModelKind::saae;
}

ui::ModelKind ui_kind(ModelKind k) {
  switch (k) {
    case ModelKind::seq2seq: return ui::ModelKind::Seq2Seq;
    case ModelKind::saae: return ui::ModelKind::Saae;
    case ModelKind::csaae: return ui::ModelKind::ConditionalSaae;
  }
  return ui::ModelKind::Saae;
}

ui::TrainState ui_state(TrainerState s) {
  switch (s) {
    case TrainerState::idle: return ui::TrainState::Idle;
    case TrainerState::running: return ui::TrainState::Running;
    case TrainerState::paused: return ui::TrainState::Paused;
    case TrainerState::finished:
    case TrainerState::stopped: return ui::TrainState::Finished;
    case TrainerState::failed: return ui::TrainState::Failed;
  }
  return ui::TrainState::Idle;
}

bool active(const Trainer* t) {
  return t && (t->state() == TrainerState::running || t->state() == TrainerState::paused ||
               t->state() == TrainerState::idle);
}

}  // namespace

// ---------------------------------------------------------------- dataset

namespace {

std::unique_ptr<Dataset> read_dataset(const std::string& path) {
  auto d = std::make_unique<Dataset>(load_dataset_or_demo(path));
  if (d->clips.empty()) throw Error(path + ": the dataset has no clips");
  return d;
}

}  // namespace

void App::open_dataset(const std::string& path) {
  std::unique_ptr<Dataset> d;
  try {
    d = read_dataset(path);
  } catch (const std::exception& e) {
    view.data.error = e.what();
    return;
  }
  install_dataset(std::move(d), path);
}

void App::open_dataset_async(const std::string& path) {
  if (dataset_loading.valid()) return;  // one at a time; the panel's buttons are disabled meanwhile
  dataset_loading_path = path;
  view.data.loading = path == "demo" ? "the demo corpus" : path;
  view.data.error.clear();
  dataset_loading = std::async(std::launch::async, [path] { return read_dataset(path); });
}

void App::poll_dataset() {
  if (!dataset_loading.valid() ||
      dataset_loading.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return;
  view.data.loading.clear();
  try {
    install_dataset(dataset_loading.get(), dataset_loading_path);
  } catch (const std::exception& e) {
    view.data.error = e.what();  // the dataset that was open stays open
  }
}

void App::wait_for_dataset() {
  if (dataset_loading.valid()) dataset_loading.wait();
  poll_dataset();
}

void App::install_dataset(std::unique_ptr<Dataset> d, const std::string& path) {
  // A Start's windows are being cut from the dataset that is open: let them
  // finish (and the trainer, which owns copies, start) before it goes.
  wait_for_training_start();
  // A map of the old dataset's clips is of no use now: let it finish and drop it.
  if (map_job.valid()) map_job.wait();
  map_job = {};
  map_again = false;
  dataset = std::move(d);
  ui::DataView& v = view.data;
  v.error.clear();
  v.loaded = true;
  v.source = dataset->source == "demo" ? "demo corpus (built in)" : dataset->source;
  v.activities = dataset->activities;
  v.emotions = dataset->emotions;
  v.joints = dataset->joints();
  v.total_frames = static_cast<int>(dataset->total_frames());
  v.fps = dataset->clips[0].frame_time > 0 ? 1.0f / dataset->clips[0].frame_time : 0.0f;
  v.clips.clear();
  for (const Clip& c : dataset->clips) v.clips.push_back({c.name, c.activity, c.emotion, c.frames});
  v.selected_clip = -1;
  ui.heat_activity = ui.heat_emotion = -1;
  remember_recent(v.recent, path);
  settings.last_data = path;
  ui.data_path = path == "demo" ? ui.data_path : path;
  map = {};
  map_age = 1e9;
  refresh_map();
  size_training_to_data();
}

// While the Training panel's width and step budget, and apart from them
// its velocity and amplitude weights, are a default of saae train's
// (default_run: a small corpus trains a narrower network for more steps,
// with both terms in its loss), they follow the training windows of the
// dataset that is open, at the panel's window length and seed (which draws
// the split); values of the user's own stay.
void App::size_training_to_data() {
  ui::TrainSettings& t = ui.train;
  sized_for = {t.window, t.seed};
  if (!dataset || t.window < 1) return;
  const int preset_H = model_preset("default", ModelKind::csaae, 1, 1, 1).H;
  const DefaultRun small = default_run(0, preset_H),
                   large = default_run(small_corpus_max_windows() + 1, preset_H);
  const auto sized = [&](const DefaultRun& r) {
    return t.hidden == r.hidden && t.min_steps == r.min_steps;
  };
  const auto weighted = [&](const DefaultRun& r) {
    return t.velocity_loss == r.velocity_loss && t.amplitude_loss == r.amplitude_loss;
  };
  const bool size_follows = sized(small) || sized(large);
  const bool loss_follows = weighted(small) || weighted(large);
  if (!size_follows && !loss_follows) return;
  const DefaultRun run = default_run(
      training_window_count(*dataset, t.window, std::max(1, t.window / 4), t.seed), preset_H);
  if (size_follows) {
    t.hidden = run.hidden;
    t.min_steps = static_cast<int>(run.min_steps);
  }
  if (loss_follows) {
    t.velocity_loss = run.velocity_loss;
    t.amplitude_loss = run.amplitude_loss;
  }
}

// ---------------------------------------------------------------- training

void App::start_training(const ui::TrainSettings& s, bool resume) {
  ui::TrainingView& t = view.training;
  if (!dataset) {
    t.error = "Open a dataset before training.";
    return;
  }
  if (active(trainer.get()) || training_prep.valid()) {
    t.error = "Training is already running: stop it first.";
    return;
  }
  if (trainer) trainer.reset();  // a finished one: joined already
  // The panel shows the run's settings, which a recovered run resumes with.
  if (!resume) ui.train = s;
  // The windows are cut on a thread of their own; poll_training_prep starts
  // the trainer when they are. `dataset` stays in place until then
  // (install_dataset waits for it).
  const Dataset* d = dataset.get();
  // The run is checkpointed into the session, which Resume continues after
  // a crash; a new Start replaces a recovered run.
  const std::string checkpoint = session ? session_checkpoint_path(config) : std::string();
  if (session) {
    // The trainer writes into the session's folder, which the first
    // autosave may not have made yet.
    std::error_code ec;
    std::filesystem::create_directories(session_dir(config), ec);
  }
  const std::string resume_from = resume ? resume_checkpoint : std::string();
  resume_checkpoint.clear();
  const double checkpoint_seconds = options.checkpoint_seconds;
  const std::string data_path = settings.last_data;
  training_prep = std::async(std::launch::async, [d, s, checkpoint, resume_from, checkpoint_seconds,
                                                  data_path] {
    TrainingPrep p;
    // `saae train`'s default network, the panel's sizes on top: what the
    // preset adds to the reference model (a csaae's discriminator that sees
    // the labels, its encoder that reads both ways and its decoder's clock) comes with
    // it, as it does on the command line.
    const int A = static_cast<int>(d->activities.size()), E = static_cast<int>(d->emotions.size());
    ModelConfig& cfg = p.config;
    cfg = model_preset("default", core_kind(s.kind), d->dim(), A, E);
    cfg.B = s.batch;
    cfg.T = s.window;
    cfg.H = s.hidden;
    cfg.Z = s.latent;
    cfg.velocity_loss = s.velocity_loss;
    cfg.amplitude_loss = s.amplitude_loss;
    // The windows `saae train` cuts: the same split, statistics and stride,
    // and the same fallback for a dataset too small to split.
    TrainingData td = make_training_data(*d, cfg.T, std::max(1, cfg.T / 4), s.seed);
    p.train = std::move(td.train);
    p.val = std::move(td.val);
    p.file_template = model_file_template(*d, td.stats);
    TrainerOptions& o = p.options;
    o.epochs = s.epochs;
    o.min_steps = s.min_steps;
    o.lr_schedule = s.cosine ? LrSchedule::cosine : LrSchedule::constant;
    o.seed = s.seed;
    o.threads = 1;  // one core for the trainer, one for the UI
    o.nice = 10;    // and the UI's threads first when they want both
    o.lr = s.lr;
    // As saae train's without --lr-full-steps: the run length sized to the data.
    o.lr_full_steps = default_run(p.train.count(), cfg.H).lr_full_steps;
    o.adversarial_lr_start = kTrainingDefaults.adversarial_lr_start;
    o.adversarial_lr_ratio = kTrainingDefaults.adversarial_lr_ratio;
    o.adversarial_ramp_steps = kTrainingDefaults.adversarial_ramp_steps;
    o.adversarial_ramp_epochs = kTrainingDefaults.adversarial_ramp_epochs;
    o.snapshot_every = 10;
    o.file_template = p.file_template;
    o.checkpoint_path = checkpoint;
    o.checkpoint_seconds = checkpoint_seconds;
    // The Training panel's settings that the model's configuration and the
    // data's fingerprint do not already hold.
    o.run_identity = {{"data", data_path},
                      {"epochs", std::to_string(s.epochs)},
                      {"min steps", std::to_string(s.min_steps)},
                      {"schedule", s.cosine ? "cosine" : "constant"},
                      {"learning rate", std::to_string(s.lr)},
                      {"seed", std::to_string(s.seed)}};
    if (!resume_from.empty())
      o.resume = std::make_shared<TrainerCheckpoint>(load_checkpoint(resume_from));
    // Here, off the UI thread, which constructs the trainer.
    if (!checkpoint.empty()) o.data_fingerprint = windows_fingerprint(p.train, p.val);
    p.status = "training " + std::string(ui::model_kind_name(s.kind)) + " on " + std::to_string(d->clips.size()) +
               " clips";
    return p;
  });
  t.error.clear();
  t.status = "cutting the training windows...";
}

void App::poll_training_prep() {
  if (!training_prep.valid() || training_prep.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return;
  ui::TrainingView& t = view.training;
  try {
    TrainingPrep p = training_prep.get();
    train_template = p.file_template;
    const std::uint64_t seed = p.options.seed;
    trainer = std::make_unique<Trainer>(make_model(p.config, seed), std::move(p.train), std::move(p.val),
                                        std::move(p.options));
    trainer->start();
    seen.reset();
    t.error.clear();
    t.status = p.status;
  } catch (const std::exception& e) {
    trainer.reset();
    t.error = e.what();
    t.status.clear();
  }
}

void App::wait_for_training_start() {
  if (training_prep.valid()) training_prep.wait();
  poll_training_prep();
}

void App::poll_trainer() {
  if (!trainer) return;
  std::shared_ptr<const TrainerSnapshot> snap = trainer->latest();
  ui::TrainingView& t = view.training;
  // Progress from the atomics on the UI's tick (often enough to look live,
  // rarely enough that the panel is not repainted every frame); the rest only
  // when a new snapshot arrived.
  if (tick) {
    t.step = trainer->step();
    t.steps_per_s = trainer->steps_per_second();
  }
  if (!snap || snap == seen) {
    if (t.total_steps > 0 && t.steps_per_s > 0) t.eta_s = (t.total_steps - t.step) / t.steps_per_s;
    return;
  }
  // A new snapshot rebuilds the curves and re-decodes the clip with the new
  // weights; on the tick that looks live, and on software GL repainting the
  // panels at the trainer's pace (15+ snapshots a second) would cost the
  // viewport its frame rate. The end of training is taken in at once.
  const bool ended_now = snap->state == TrainerState::finished || snap->state == TrainerState::stopped ||
                         snap->state == TrainerState::failed;
  if (!ended_now && !tick) return;
  seen = snap;
  t.step = std::max<long long>(t.step, snap->step);
  t.state = ui_state(snap->state);
  t.epoch = snap->epoch;
  t.epochs = snap->epochs_total;
  t.total_steps = snap->steps_per_epoch * snap->epochs_total;
  t.eta_s = t.steps_per_s > 0 ? (t.total_steps - t.step) / t.steps_per_s : 0;
  const LossHistory& h = snap->history;
  ui::LossSeries rec{"reconstruction", {}, {}}, disc{"discriminator", {}, {}}, gen{"generator", {}, {}};
  const bool adversarial = snap->model.config.kind != ModelKind::seq2seq;
  for (std::size_t i = 0; i < h.steps.size(); ++i) {
    const StepRecord& r = h.steps[i];
    const float x = static_cast<float>(r.step);
    rec.x.push_back(x);
    rec.y.push_back(r.L_rec);
    if (adversarial) {
      disc.x.push_back(x);
      disc.y.push_back(r.L_D);
      gen.x.push_back(x);
      gen.y.push_back(r.L_G);
    }
  }
  t.train_curves = {std::move(rec)};
  if (adversarial) {
    t.train_curves.push_back(std::move(disc));
    t.train_curves.push_back(std::move(gen));
  }
  ui::LossSeries val{"reconstruction", {}, {}};
  for (const EpochRecord& e : h.epochs)
    if (e.val_L_rec >= 0) {
      val.x.push_back(static_cast<float>(e.step));
      val.y.push_back(e.val_L_rec);
    }
  t.val_curves.clear();
  if (!val.x.empty()) t.val_curves.push_back(std::move(val));
  if (snap->state == TrainerState::failed) t.error = snap->message;
  else if (!snap->message.empty() && snap->message.rfind("NaN", 0) == 0) t.error = snap->message;

  // The Generate panel follows the training model (unless the user loaded a
  // file since), so the motion visibly improves as it learns.
  const bool ended = snap->state == TrainerState::finished || snap->state == TrainerState::stopped;
  if (ended) {
    trainer->join();
    try {
      ModelBundle result = trainer->result();
      if (bundle_from_trainer || !bundle) {
        model_source = std::string(model_kind_name(result.model.config.kind)) + " trained here, " +
                       std::to_string(snap->step) + " steps, not saved yet";
        set_model(std::move(result), true);
      }
      t.status = std::string(snap->state == TrainerState::finished ? "finished" : "stopped") + " after " +
                 std::to_string(snap->step) + " steps; Save keeps the model";
    } catch (const std::exception& e) {
      t.error = e.what();
    }
    trainer.reset();
    return;
  }
  if (snap->step > 0 && (bundle_from_trainer || !bundle)) {
    model_source = std::string(model_kind_name(snap->model.config.kind)) + " training, step " +
                   std::to_string(snap->step);
    ModelBundle b = train_template;
    b.model = snap->model;
    b.training.steps = snap->step;
    b.training.epochs = snap->epoch;
    set_model(std::move(b), true);
  }
}

// ---------------------------------------------------------------- model

void App::set_model(ModelBundle b, bool from_trainer) {
  const bool same_shape = bundle && bundle->model.config.Z == b.model.config.Z &&
                          bundle->model.config.kind == b.model.config.kind && bundle->activities == b.activities &&
                          bundle->emotions == b.emotions;
  bundle_has_own_label_latents = b.label_latents.has_value();
  // A snapshot has no label latents; keep the last ones until the next map.
  if (from_trainer && same_shape && !b.label_latents) b.label_latents = bundle->label_latents;
  bundle = std::move(b);
  ++model_version;
  bundle_from_trainer = from_trainer;
  ui::ModelView& m = view.model;
  const ModelConfig& cfg = bundle->model.config;
  m.loaded = true;
  m.kind = ui_kind(cfg.kind);
  m.latent = cfg.Z;
  m.activities = cfg.C() > 0 ? bundle->activities : std::vector<std::string>{};
  m.emotions = cfg.C() > 0 ? bundle->emotions : std::vector<std::string>{};
  if (!same_shape) {
    ui::GenerateView& g = view.gen;
    g.activity = g.emotion_a = g.emotion_b = 0;
    g.emotion_mix = 0;
    g.z = label_centre(*bundle, 0, 0, 0, 0.0f);
    g.stored = {};
    g.origin = bundle->label_latents ? "the labels' centre" : "the prior's centre";
    reference.reset();
    map_age = 1e9;
    // The sequence keeps its segments, with labels this model has.
    for (ui::SegmentView& s : view.sequence.segments) {
      s.activity = std::clamp(s.activity, 0, std::max(cfg.A - 1, 0));
      s.emotion_a = std::clamp(s.emotion_a, 0, std::max(cfg.E - 1, 0));
      s.emotion_b = std::clamp(s.emotion_b, 0, std::max(cfg.E - 1, 0));
    }
    // Codes of another shape cannot be restored into this model.
    undo_past.clear();
    undo_future.clear();
    update_edit_view();
  }
  ui.restyle_emotion = std::clamp(ui.restyle_emotion, 0, std::max(0, cfg.E - 1));
  if (from_trainer) bundle_file.clear();
  refresh_map();
  follow_centre();
  regenerate = true;
}

void App::follow_centre() {
  ui::GenerateView& g = view.gen;
  if (!bundle || (g.origin != "the prior's centre" && g.origin != "the labels' centre")) return;
  g.z = label_centre(*bundle, g.activity, g.emotion_a, g.emotion_b, g.emotion_mix);
  g.origin = bundle->label_latents ? "the labels' centre" : "the prior's centre";
  regenerate = true;
}

void App::first_sight() {
  const LastGenerated& last = settings.last;
  std::error_code ec;
  if (!bundle && options.model.empty() && !last.model.empty() && std::filesystem::exists(last.model, ec)) {
    apply(ui::cmd::LoadModel{last.model});
    if (bundle && last.z.size() == static_cast<std::size_t>(bundle->model.config.Z)) {
      const ModelConfig& cfg = bundle->model.config;
      ui::GenerateView& g = view.gen;
      g.activity = std::clamp(last.activity, 0, std::max(cfg.A - 1, 0));
      g.emotion_a = std::clamp(last.emotion_a, 0, std::max(cfg.E - 1, 0));
      g.emotion_b = std::clamp(last.emotion_b, 0, std::max(cfg.E - 1, 0));
      g.emotion_mix = std::clamp(last.mix, 0.0f, 1.0f);
      g.z = last.z;
      g.origin = last.origin.empty() ? "last session's code" : last.origin;
      regenerate = true;
    }
  }
  if (bundle || !dataset || dataset->clips.empty()) return;
  int pick = 0;
  for (int i = 0; i < static_cast<int>(dataset->clips.size()); ++i)
    if (dataset->activities.at(dataset->clips[i].activity) == "walk") {
      pick = i;
      break;
    }
  apply(ui::cmd::SelectClip{pick});
}

void App::refresh_map() {
  ui::ModelView& m = view.model;
  if (!bundle || !dataset || !compatible(*bundle, *dataset)) {
    m.map.clear();
    if (bundle && bundle->pca) {
      m.pc_mean.assign(bundle->pca->mean.data(), bundle->pca->mean.data() + bundle->pca->mean.size());
    }
    return;
  }
  // While training, once a second is plenty.
  if (bundle_from_trainer && map_age < 1.0) return;
  if (map_job.valid()) {
    map_again = true;
    return;
  }
  map_age = 0;
  auto model = std::make_shared<const ModelBundle>(*bundle);
  const Dataset* d = dataset.get();
  const bool fit = !bundle_has_own_label_latents;
  map_job_z = bundle->model.config.Z;
  map_job = std::async(std::launch::async, [model, d, fit] { return latent_map(*model, *d, fit); });
}

void App::poll_map() {
  if (!map_job.valid() || map_job.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
  try {
    LatentMap m = map_job.get();
    // A model of another shape came in meanwhile: its own map follows.
    if (bundle && dataset && bundle->model.config.Z == map_job_z && compatible(*bundle, *dataset))
      install_map(std::move(m));
  } catch (const std::exception& e) {
    view.gen.error = e.what();
  }
  if (map_again) {
    map_again = false;
    map_age = 1e9;
    refresh_map();
  }
}

void App::wait_for_map() {
  while (map_job.valid()) {
    map_job.wait();
    poll_map();
  }
}

void App::install_map(LatentMap computed) {
  ui::ModelView& m = view.model;
  map = std::move(computed);
  if (!bundle_has_own_label_latents && map.label_latents) {
    bundle->label_latents = map.label_latents;
    follow_centre();  // the labels' codes are known now: a centred code moves to them
  }
  const LatentPca& p = map.pca;
  const int Z = bundle->model.config.Z;
  const int K = std::min<int>(static_cast<int>(p.axes.rows()), 8);
  m.pc_mean.assign(p.mean.data(), p.mean.data() + p.mean.size());
  m.pc_axes.assign(static_cast<std::size_t>(K), std::vector<float>(static_cast<std::size_t>(Z)));
  m.pc_sd.assign(static_cast<std::size_t>(K), 1.0f);
  for (int k = 0; k < K; ++k) {
    for (int i = 0; i < Z; ++i) m.pc_axes[k][i] = p.axes(k, i);
    m.pc_sd[k] = std::sqrt(std::max(p.var(k), 1e-12f));
  }
  m.map.clear();
  for (std::size_t n = 0; n < map.clips.size(); ++n) {
    const float* z = map.codes.data() + n * Z;
    float x = 0, y = 0;
    for (int i = 0; i < Z; ++i) {
      x += (z[i] - p.mean(i)) * (K > 0 ? p.axes(0, i) : 0.0f);
      y += (z[i] - p.mean(i)) * (K > 1 ? p.axes(1, i) : 0.0f);
    }
    const Clip& c = dataset->clips[map.clips[n]];
    m.map.push_back({x, y, c.activity, c.emotion, map.clips[n]});
  }
}

void App::decode_current() {
  regenerate = false;
  if (!bundle) return;
  const ui::GenerateView& g = view.gen;
  const ModelConfig& cfg = bundle->model.config;
  try {
    // The clip plan that `saae generate` makes, for the clip's length (the
    // code at every window: the decoder's input is the same at every step,
    // so the windows repeat one motion without drifting) or the sequence.
    const ClipPlan plan = view_plan();
    Motion m = make_clip(*bundle, rig_of(*bundle), plan);
    auto emotion_name = [&](int a, int b, float mix) {
      std::string name = bundle->emotions.at(a);
      if (mix > 0.005f && b != a) {
        char pct[32];
        std::snprintf(pct, sizeof pct, " + %.0f%% ", 100 * mix);
        name += pct + bundle->emotions.at(b);
      }
      return name;
    };
    std::string title = "generated";
    ui::SequenceView& sv = view.sequence;
    sv.starts.clear();
    sv.frames = 0;
    if (!plan.segments.empty()) {
      title = "sequence of " + std::to_string(plan.segments.size()) +
              (plan.segments.size() == 1 ? " segment" : " segments");
      for (const ClipSegment& s : plan.segments) {
        sv.starts.push_back(sv.frames);
        sv.frames += segment_frames(*bundle, s.seconds);
      }
      if (cfg.C() > 0) {
        title += ":";
        for (std::size_t i = 0; i < plan.segments.size() && i < 4; ++i) {
          const ClipSegment& c = plan.segments[i];
          char secs[32];
          std::snprintf(secs, sizeof secs, " %.1f s", c.seconds);
          title += (i ? ", " : " ") + bundle->activities.at(c.activity) + " " +
                   emotion_name(c.emotion, c.emotion_b < 0 ? c.emotion : c.emotion_b, c.mix) + secs;
        }
        if (plan.segments.size() > 4) title += ", ...";
      }
      title += "  (" + (model_source.empty() ? std::string("the model") : model_source) + ")";
    } else {
      if (cfg.C() > 0)
        title = bundle->activities.at(g.activity) + ", " + emotion_name(g.emotion_a, g.emotion_b, g.emotion_mix);
      title += "  (" + g.origin + (model_source.empty() ? std::string() : "; " + model_source) + ")";
    }
    const bool keep_clock = view.play.has_motion;
    const double clock = play_clock;
    // A sequence plays beside nothing: the original of an encoded clip
    // belongs to the Generate panel's clip.
    play(std::move(m), plan.segments.empty() ? reference : std::nullopt, title);
    if (keep_clock) play_clock = std::min(clock, static_cast<double>(generated.duration()));
    view.gen.error.clear();
    sv.error.clear();
  } catch (const std::exception& e) {
    (plays_sequence() ? view.sequence.error : view.gen.error) = e.what();
  }
}

// ---------------------------------------------------------------- compare

namespace {

// The colour of each character of the Compare view: the recording blue, as
// beside a reconstruction elsewhere in the studio, the model's clip orange.
// The name of role_color's colour, for a video's caption.
// Each role's place in the character palette: the generated clip orange,
// as everywhere else, the real clip blue, as beside its reconstruction.
int role_palette_index(ui::CompareRole role) {
  switch (role) {
    case ui::CompareRole::Real: return 1;
    case ui::CompareRole::Reconstruction: return 2;
    case ui::CompareRole::Restyle: return 3;
    case ui::CompareRole::Generated: return 0;
  }
  return 0;
}

glm::vec3 role_color(ui::CompareRole role) { return actor_color(role_palette_index(role)); }

}  // namespace

void App::update_compare() {
  const ui::CompareSettings& s = ui.compare;
  const CompareKey key{s, motion_version, model_version, view.data.selected_clip, ui.restyle_emotion, ui.foot_lock,
                       dataset.get()};
  if (compare_built && *compare_built == key) return;
  compare_built = key;
  ++compare_version;
  compare_cast.clear();
  ui::CompareView& v = view.compare;
  v.cast.clear();
  v.note.clear();
  if (!s.on) return;
  auto shown = [&](ui::CompareRole r) { return s.show[static_cast<std::size_t>(r)]; };
  std::vector<std::string> notes;
  auto add = [&](ui::CompareRole role, Motion m, const std::string& label) {
    if (m.frames <= 0 || m.joint_count() == 0) return;
    CompareActor a;
    a.role = role;
    a.color = role_color(role);
    try {
      a.contacts = find_contacts(m, foot_joints(m.skeleton));
    } catch (const std::exception&) {
      a.contacts = {};  // a rig without feet: drawn without contact markers
    }
    a.motion = std::move(m);
    compare_cast.push_back(std::move(a));
    ui::CompareEntry e;
    e.role = role;
    e.label = label;
    const glm::vec3 c = role_color(role);
    // The renderer's colours are linear, encoded with its gamma of 2 (shaders/common.glsl).
    e.rgb = {std::sqrt(c.r), std::sqrt(c.g), std::sqrt(c.b)};
    v.cast.push_back(std::move(e));
  };
  const int clip = view.data.selected_clip;
  const bool have_clip = dataset && clip >= 0 && clip < static_cast<int>(dataset->clips.size());
  const bool model_roles = shown(ui::CompareRole::Reconstruction) || shown(ui::CompareRole::Restyle);
  try {
    std::optional<EncodedClip> enc;
    if (have_clip && bundle && compatible(*bundle, *dataset)) enc = encode_clip(*bundle, *dataset, clip, ws);
    const Clip* c = have_clip ? &dataset->clips[static_cast<std::size_t>(clip)] : nullptr;
    // As the Generate panel's clip is shown: locked on the model's floor.
    FootLockOptions lock;
    if (bundle) lock.floor = rig_of(*bundle).floor;
    auto decoded = [&](const std::vector<float>& z, int a, int ea, int eb, float mix, int frames) {
      const ModelConfig& cfg = bundle->model.config;
      Motion m = decode_motion(*bundle, z, condition(cfg, a, ea, eb, mix), frames, bundle->frame_time, ws);
      return ui.foot_lock ? foot_lock(m, lock) : m;
    };
    if (shown(ui::CompareRole::Real)) {
      if (!c) notes.push_back("select a clip in the Data panel for the real one");
      else add(ui::CompareRole::Real, enc ? enc->original : clip_motion(*dataset, clip), "real: " + c->name);
    }
    if (!bundle && (model_roles || shown(ui::CompareRole::Generated)))
      notes.push_back("train or load a model for the reconstruction, restyle and generated characters");
    else if (model_roles && !c) notes.push_back("select a clip to reconstruct and restyle");
    else if (model_roles && !enc) notes.push_back("the model was trained on other features or labels than this dataset");
    if (enc && shown(ui::CompareRole::Reconstruction))
      add(ui::CompareRole::Reconstruction,
          decoded(enc->z, c->activity, c->emotion, c->emotion, 0.0f, enc->original.frames), "reconstruction");
    if (enc && shown(ui::CompareRole::Restyle)) {
      const ModelConfig& cfg = bundle->model.config;
      if (cfg.C() == 0) {
        notes.push_back("restyling needs a conditional SAAE");
      } else {
        // As the Restyle button does: the code moves from the clip's labels'
        // centre to the new pair's, where the model knows the centres.
        const int to = std::clamp(ui.restyle_emotion, 0, cfg.E - 1);
        std::vector<float> z = enc->z;
        if (cfg.kind == ModelKind::csaae && bundle->label_latents)
          move_with_labels(z, label_centre(*bundle, c->activity, c->emotion, c->emotion, 0.0f),
                           label_centre(*bundle, c->activity, to, to, 0.0f));
        add(ui::CompareRole::Restyle, decoded(z, c->activity, to, to, 0.0f, enc->original.frames),
            "restyle as " + bundle->emotions.at(static_cast<std::size_t>(to)));
      }
    }
    if (shown(ui::CompareRole::Generated)) {
      const ui::GenerateView& g = view.gen;
      if (bundle && g.z.size() == static_cast<std::size_t>(bundle->model.config.Z)) {
        const ModelConfig& cfg = bundle->model.config;
        std::string label = "generated";
        if (cfg.C() > 0)
          label += ": " + bundle->activities.at(static_cast<std::size_t>(g.activity)) + ", " +
                   bundle->emotions.at(static_cast<std::size_t>(g.emotion_a));
        add(ui::CompareRole::Generated,
            decoded(g.z, g.activity, g.emotion_a, g.emotion_b, g.emotion_mix, enc ? enc->original.frames : 2 * cfg.T),
            label);
      }
    }
  } catch (const std::exception& e) {
    notes.push_back(e.what());
  }
  for (const std::string& n : notes) v.note += (v.note.empty() ? "" : "; ") + n;
}

// ---------------------------------------------------------------- playback

void App::play(Motion m, std::optional<Motion> ref, const std::string& title) {
  generated = std::move(m);
  reference = std::move(ref);
  play_clock = 0;
  ++motion_version;
  ui::PlaybackView& p = view.play;
  p.has_motion = generated.frames > 0;
  p.frames = generated.frames;
  p.fps = generated.fps();
  p.frame = 0;
  p.has_reference = reference.has_value();
  p.title = title;
}

void App::advance(double dt) {
  ui::PlaybackView& p = view.play;
  if (!p.has_motion || p.frames == 0) return;
  if (p.playing) {
    play_clock += dt * p.speed;
    const double length = generated.duration();
    if (play_clock >= length) {
      if (p.loop && length > 0) {
        play_clock = std::fmod(play_clock, length);
      } else {
        play_clock = std::max(0.0, length - generated.frame_time);
        p.playing = false;
      }
    }
  }
  p.frame = std::clamp(static_cast<int>(play_clock / std::max(generated.frame_time, 1e-6f)), 0, p.frames - 1);
}

// ---------------------------------------------------------------- export

void App::export_motion(const std::string& path, int frames, float fps, bool gltf) {
  ui::ExportView& e = view.exporting;
  try {
    if (path.empty()) throw Error("export: give a file name");
    if (!(fps > 0)) throw Error("export: the frame rate must be positive");
    Motion m;
    if (plays_generated()) {
      // The plan that plays, decoded at the model's rate and brought to the
      // rate asked for: a sequence whole, the Generate panel's clip for
      // `frames` frames (0: as long as it plays). At the model's own rate
      // and length this is exactly the motion in view.
      ClipPlan plan = view_plan();
      const double model_rate = model_fps(*bundle);
      const bool same_rate = std::abs(model_rate - fps) < 1e-3 * model_rate;
      if (plan.loop && !same_rate) {
        // A loop at another rate: decoded as long as asked at the model's
        // rate, in whole frames, with its first frame again at the end; the
        // frame time is stretched (by under a frame over the loop) so that
        // it lasts exactly `frames` frames at `fps`, and the resampled seam
        // runs into the first frame instead of holding the last.
        const int playing = plan.frames > 0 ? plan.frames : bundle->model.config.T;
        const int wanted =
            frames > 0 ? frames
                       : std::max(1, static_cast<int>(std::lround(playing / model_rate * fps)));
        plan.frames = std::max(8, static_cast<int>(std::lround(wanted * model_rate / fps)));
        plan.loop_closing_frame = true;
        m = make_clip(*bundle, rig_of(*bundle), plan);
        m.frame_time = static_cast<float>(wanted / (static_cast<double>(fps) * plan.frames));
        m = resample(m, fps);
        frames = wanted;
      } else {
        if (plan.segments.empty() && frames > 0)
          plan.frames =
              same_rate ? frames : static_cast<int>(std::ceil(frames * model_rate / fps)) + 1;
        m = make_clip(*bundle, rig_of(*bundle), plan);
        if (!same_rate) m = resample(m, fps);
      }
      if (plan.segments.empty() && frames > 0 && m.frames > frames) m = motion_frames(m, 0, frames);
      m.frame_time = 1.0f / fps;
    } else {
      // A dataset clip: its frames, the first `frames` of them if asked.
      m = frames > 0 && frames < generated.frames ? motion_frames(generated, 0, frames) : generated;
      m.frame_time = 1.0f / fps;
    }
    std::vector<std::string> warnings;
    std::string out = path;
    if (gltf) {
      // The same file name with a glTF extension (.glb unless .gltf was typed).
      if (!is_gltf_path(out)) out = std::filesystem::path(out).replace_extension(".glb").string();
      save_gltf(out, m);
    } else {
      warnings = save_bvh(out, m);
    }
    e.error.clear();
    e.last_path = out + " (" + std::to_string(m.frames) + " frames at " + std::to_string(static_cast<int>(fps + 0.5f)) +
                  " fps)";
    for (const std::string& w : warnings) std::fprintf(stderr, "saae-studio: %s\n", w.c_str());
  } catch (const std::exception& ex) {
    e.error = ex.what();
  }
}

// ---------------------------------------------------------------- video

void App::start_video(const ui::cmd::ExportVideo& c) {
  ui::ExportView& e = view.exporting;
  try {
    if (video) throw Error("a video is being written already: wait for it or cancel it");
    if (!view.play.has_motion || generated.frames == 0) throw Error("export: nothing plays yet");
    if (c.path.empty()) throw Error("export: give the video a file name");
    if (!(c.fps >= 1 && c.fps <= 60)) throw Error("export: a video's frame rate must be 1 to 60 frames per second");
    VideoJob job;
    if (plays_generated() && (c.seconds > 0 || plays_sequence())) {
      // The plan that plays, at the model's own rate: a sequence whole, the
      // Generate panel's clip for the length asked.
      ClipPlan plan = view_plan();
      if (plan.segments.empty()) plan.frames = segment_frames(*bundle, c.seconds);
      job.motion = make_clip(*bundle, rig_of(*bundle), plan);
    } else {
      // What plays: all of it, or its first `seconds`.
      const int frames =
          c.seconds > 0
              ? std::clamp(static_cast<int>(std::lround(c.seconds / generated.frame_time)), 1,
                           generated.frames)
              : generated.frames;
      job.motion = motion_frames(generated, 0, frames);
    }
    const bool compare = ui.compare.on && !compare_cast.empty();
    const bool pair = !compare && reference && ui.side_by_side && reference->frames > 0;
    if (pair) job.reference = reference;
    job.caption = {view.play.title};
    if (pair) job.caption.push_back("left (blue): the original clip, right (orange): the model's version");
    double seconds = job.motion.duration();
    if (compare) {
      // The Compare view's characters, looping as in the view, for the
      // length asked (0: as long as the longest of them).
      job.cast = compare_cast;
      job.overlaid = ui.compare.overlaid;
      job.marks.trail_frames = ui.compare.trails ? ui.compare.trail_frames : 0;
      job.marks.contacts = ui.compare.contacts;
      std::string legend = job.overlaid ? "overlaid: " : "left to right: ";
      for (std::size_t i = 0; i < view.compare.cast.size(); ++i)
        legend += (i ? ", " : "") + view.compare.cast[i].label + " (" + actor_color_name(role_palette_index(view.compare.cast[i].role)) + ")";
      job.caption = {legend};
      seconds = 0;
      for (const CompareActor& a : job.cast) seconds = std::max(seconds, double(a.motion.duration()));
      if (c.seconds > 0) seconds = c.seconds;
    }
    job.fps = c.fps;
    job.count = std::max(1, static_cast<int>(std::floor(seconds * c.fps)));
    job.writer = std::make_unique<VideoWriter>(c.path, kVideoWidth, kVideoHeight, c.fps);
    video = std::move(job);
    e.error.clear();
    e.video_progress = 0;
  } catch (const std::exception& ex) {
    e.error = ex.what();
  }
}

void App::advance_video(double budget_ms) {
  ui::ExportView& e = view.exporting;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    VideoJob& j = *video;
    std::vector<Actor> actors =
        j.cast.empty() ? clip_actors(j.motion, j.reference ? &*j.reference : nullptr) : compare_actors(j.cast, j.overlaid);
    Renderer& r = image_renderer();
    // On the user's character as the view draws them (retargeted once: the
    // view has seen these clips already).
    dress_actors(character, r, actors, ui.character_skeleton);
    const Stage stage = make_stage(actors);
    const float ft = std::max(j.cast.empty() ? j.motion.frame_time : j.cast.front().motion.frame_time, 1e-6f);
    do {
      const int at = static_cast<int>(std::lround(j.next / j.fps / ft));
      const int f = j.cast.empty() ? std::min(j.motion.frames - 1, at) : at % std::max(stage.frames, 1);
      Camera camera;
      camera.yaw_deg = ui.camera.yaw_deg;
      camera.pitch_deg = ui.camera.pitch_deg;
      frame_camera(camera, actors, stage, ui.camera.follow ? f : 0, float(kVideoWidth) / kVideoHeight);
      camera.distance *= ui.camera.zoom;
      Image shot = r.render_image(make_scene(actors, stage, f, j.marks), camera, kVideoWidth, kVideoHeight);
      draw_caption(shot, j.caption);
      j.writer->add_frame(shot);
      ++j.next;
    } while (j.next < j.count &&
             std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() < budget_ms);
    e.video_progress = static_cast<float>(j.next) / static_cast<float>(j.count);
    if (j.next < j.count) return;
    j.writer->finish();
    char what[96];
    std::snprintf(what, sizeof what, " (%d frames at %.0f fps, %.1f s)", j.count, j.fps, j.count / j.fps);
    e.last_path = j.writer->path + what;
    e.error.clear();
  } catch (const std::exception& ex) {
    e.error = ex.what();
  }
  video.reset();
  e.video_progress = -1;
}

void App::wait_for_video() {
  while (video) advance_video(1e9);
}

// ---------------------------------------------------------------- commands

void App::apply(const ui::Command& command) {
  ui::PlaybackView& play_view = view.play;
  ui::GenerateView& g = view.gen;
  ui::TrainingView& t = view.training;
  auto need_model = [&]() {
    if (!bundle) g.error = "Train or load a model first.";
    return bundle.has_value();
  };
  std::visit(
      overloaded{
          [&](const ui::cmd::OpenDataset& c) { open_dataset_async(c.path); },
          [&](const ui::cmd::Browse& c) { browse(c.dir); },
          [&](const ui::cmd::SelectClip& c) {
            if (!dataset || c.clip < 0 || c.clip >= static_cast<int>(dataset->clips.size())) return;
            view.data.selected_clip = c.clip;
            view.sequence.playing = false;
            try {
              const Clip& clip = dataset->clips[c.clip];
              const std::string from = dataset->source == "demo" ? "the demo corpus"
                                                                 : std::filesystem::path(dataset->source).filename().string();
              play(clip_motion(*dataset, c.clip), std::nullopt,
                   "clip " + clip.name + ": " + dataset->activities.at(clip.activity) + ", " +
                       dataset->emotions.at(clip.emotion) + "  (recorded, from " + from + ")");
              g.origin = "clip " + dataset->clips[c.clip].name;
            } catch (const std::exception& e) {
              view.data.error = e.what();
            }
          },
          [&](const ui::cmd::StartTraining& c) { start_training(c.settings); },
          [&](const ui::cmd::PauseTraining&) {
            if (trainer) trainer->pause();
          },
          [&](const ui::cmd::ResumeTraining&) {
            if (trainer) trainer->resume();
            // A run recovered from the last session goes on from its checkpoint.
            else if (!resume_checkpoint.empty())
              start_training(ui.train, /*resume=*/true);
          },
          [&](const ui::cmd::StopTraining&) {
            if (trainer)
              trainer->stop();
            else if (!resume_checkpoint.empty()) {
              // A recovered run the user will not go on with.
              std::error_code ec;
              std::filesystem::remove(resume_checkpoint, ec);
              resume_checkpoint.clear();
              t.state = ui::TrainState::Finished;
            }
          },
          [&](const ui::cmd::SaveModel& c) {
            try {
              if (!bundle) throw Error("There is no model to save yet.");
              if (c.path.empty()) throw Error("Give the model file a name.");
              save_model_file(c.path, *bundle);
              bundle_file = c.path;
              model_source = "model " + std::filesystem::path(c.path).filename().string();
              if (view.gen.origin.rfind("clip ", 0) != 0)
                regenerate = true;  // the caption names the file now
              t.error.clear();
              t.status = "saved " + c.path;
              t.model_path = c.path;
            } catch (const std::exception& e) {
              t.error = e.what();
            }
          },
          [&](const ui::cmd::LoadModel& c) {
            try {
              ModelBundle b = load_model_file(c.path);
              model_source = "model " + std::filesystem::path(c.path).filename().string();
              set_model(std::move(b), false);
              bundle_file = c.path;
              t.error.clear();
              t.status = "loaded " + c.path;
              t.model_path = c.path;
            } catch (const std::exception& e) {
              t.error = e.what();  // the previous model stays
            }
          },
          [&](const ui::cmd::SetLabels& c) {
            if (!need_model()) return;
            record_edit("labels", c.merge, true);
            view.sequence.playing = false;  // the Generate panel's clip shows its change
            const ModelConfig& cfg = bundle->model.config;
            const std::vector<float> from = label_centre(*bundle, g.activity, g.emotion_a, g.emotion_b, g.emotion_mix);
            g.activity = std::clamp(c.activity, 0, std::max(cfg.A - 1, 0));
            g.emotion_a = std::clamp(c.emotion_a, 0, std::max(cfg.E - 1, 0));
            g.emotion_b = std::clamp(c.emotion_b, 0, std::max(cfg.E - 1, 0));
            g.emotion_mix = std::clamp(c.mix, 0.0f, 1.0f);
            // The code keeps its place relative to its labels' centre: where
            // the model has label latents, new labels move it to theirs.
            if (cfg.kind == ModelKind::csaae && bundle->label_latents)
              move_with_labels(g.z, from, label_centre(*bundle, g.activity, g.emotion_a, g.emotion_b, g.emotion_mix));
            regenerate = true;
          },
          [&](const ui::cmd::SetZ& c) {
            if (!need_model() || static_cast<int>(c.z.size()) != bundle->model.config.Z) return;
            record_edit("latent code", c.merge, true);
            view.sequence.playing = false;  // the Generate panel's clip shows its change
            g.z = c.z;
            if (g.origin.rfind("edited", 0) != 0) g.origin = "edited " + g.origin;
            regenerate = true;
          },
          [&](const ui::cmd::Randomise& c) {
            if (!need_model()) return;
            record_edit("randomise", false, false);
            view.sequence.playing = false;  // the Generate panel's clip shows its change
            g.z = sample_code(*bundle, g.activity, g.emotion_a, g.emotion_b, g.emotion_mix, c.seed);
            g.origin = std::string(bundle->label_latents ? "sample near the labels' codes" : "prior sample") +
                       ", seed " + std::to_string(c.seed);
            reference.reset();
            regenerate = true;
          },
          [&](const ui::cmd::ResetZ&) {
            if (!need_model()) return;
            record_edit("reset", false, false);
            view.sequence.playing = false;  // the Generate panel's clip shows its change
            g.z = label_centre(*bundle, g.activity, g.emotion_a, g.emotion_b, g.emotion_mix);
            g.origin = bundle->label_latents ? "the labels' centre" : "the prior's centre";
            reference.reset();
            regenerate = true;
          },
          [&](const ui::cmd::EncodeClip& c) {
            if (!need_model() || !dataset) return;
            try {
              EncodedClip e = encode_clip(*bundle, *dataset, c.clip, ws);
              record_edit("encode", false, false);
              view.sequence.playing = false;  // the Generate panel's clip shows its change
              g.z = e.z;
              g.activity = dataset->clips[c.clip].activity;
              g.emotion_a = g.emotion_b = dataset->clips[c.clip].emotion;
              g.emotion_mix = 0;
              g.origin = "reconstruction of " + dataset->clips[c.clip].name;
              reference = std::move(e.original);
              regenerate = true;
            } catch (const std::exception& e) {
              g.error = e.what();
            }
          },
          [&](const ui::cmd::Restyle& c) {
            if (!need_model() || !dataset) return;
            try {
              if (bundle->model.config.C() == 0)
                throw Error("Restyling needs a conditional SAAE (it is fed the emotion).");
              EncodedClip e = encode_clip(*bundle, *dataset, c.clip, ws);
              record_edit("restyle", false, false);
              view.sequence.playing = false;  // the Generate panel's clip shows its change
              g.z = e.z;
              g.activity = dataset->clips[c.clip].activity;
              const int source_emotion = dataset->clips[c.clip].emotion;
              g.emotion_a = g.emotion_b = std::clamp(c.emotion, 0, bundle->model.config.E - 1);
              // The clip's style is in its code too: move it to the new pair's centre.
              if (bundle->model.config.kind == ModelKind::csaae && bundle->label_latents)
                move_with_labels(g.z, label_centre(*bundle, g.activity, source_emotion, source_emotion, 0.0f),
                                 label_centre(*bundle, g.activity, g.emotion_a, g.emotion_a, 0.0f));
              g.emotion_mix = 0;
              g.origin = dataset->clips[c.clip].name + " restyled as " + bundle->emotions.at(g.emotion_a);
              reference = std::move(e.original);
              regenerate = true;
            } catch (const std::exception& e) {
              g.error = e.what();
            }
          },
          [&](const ui::cmd::StoreCode& c) {
            if (!need_model() || c.slot < 0 || c.slot > 1) return;
            g.stored[c.slot] = g.z;
          },
          [&](const ui::cmd::Interpolate& c) {
            if (!need_model() || g.stored[0].size() != g.z.size() ||
                g.stored[1].size() != g.z.size())
              return;
            record_edit("interpolation", c.merge, true);
            view.sequence.playing = false;  // the Generate panel's clip shows its change
            const float s = std::clamp(c.t, 0.0f, 1.0f);
            for (std::size_t i = 0; i < g.z.size(); ++i)
              g.z[i] = (1 - s) * g.stored[0][i] + s * g.stored[1][i];
            char buf[48];
            std::snprintf(buf, sizeof buf, "interpolation A-B at %.2f", s);
            g.origin = buf;
            reference.reset();
            regenerate = true;
          },
          [&](const ui::cmd::Play& c) { play_view.playing = c.playing; },
          [&](const ui::cmd::StepFrames& c) {
            play_view.playing = false;
            if (play_view.frames > 0) {
              const int f = ((play_view.frame + c.delta) % play_view.frames + play_view.frames) % play_view.frames;
              play_clock = (f + 0.5) * generated.frame_time;
              play_view.frame = f;
            }
          },
          [&](const ui::cmd::Seek& c) {
            play_view.frame = std::clamp(c.frame, 0, std::max(play_view.frames - 1, 0));
            play_clock = (play_view.frame + 0.5) * generated.frame_time;
          },
          [&](const ui::cmd::SetSpeed& c) { play_view.speed = std::clamp(c.speed, 0.1f, 4.0f); },
          [&](const ui::cmd::SetLoop& c) { play_view.loop = c.loop; },
          [&](const ui::cmd::SetFootLock& c) {
            ui.foot_lock = c.on;
            // Only a generated clip is locked; a dataset clip in view stays as it is.
            if (plays_generated()) regenerate = true;
          },
          [&](const ui::cmd::SetDetail& c) {
            ui.detail = c.on;
            if (plays_generated()) regenerate = true;
          },
          [&](const ui::cmd::SetLoopClip& c) {
            ui.loop_clip = c.on;
            // A sequence and a dataset clip are not loops.
            if (plays_generated() && !plays_sequence()) regenerate = true;
          },
          [&](const ui::cmd::Quit&) {
            ui::QuitView& q = view.quit;
            q = {};
            q.unsaved_model = bundle && bundle_file.empty();
            q.steps = model_steps();
            q.training =
                active(trainer.get()) || training_prep.valid() || !resume_checkpoint.empty();
            if (!q.unsaved_model && !q.training)
              quit_now = true;
            else
              q.asking = true;
          },
          [&](const ui::cmd::AnswerQuit& c) {
            ui::QuitView& q = view.quit;
            switch (c.choice) {
              case ui::QuitChoice::Cancel:
                q = {};
                return;
              case ui::QuitChoice::Discard:
                session_end = SessionEnd::discard;
                break;
              case ui::QuitChoice::KeepRun:
                session_end = SessionEnd::keep;
                break;
              case ui::QuitChoice::Save:
                if (bundle) {
                  apply(ui::cmd::SaveModel{c.path});
                  // A Save that failed leaves the question open, with why.
                  if (bundle_file != c.path || c.path.empty()) {
                    q.error = view.training.error;
                    return;
                  }
                }
                // The model is in its file; a run under way goes with the studio.
                session_end = SessionEnd::discard;
                break;
            }
            q.asking = false;
            quit_now = true;
          },
          [&](const ui::cmd::ExportBvh& c) { export_motion(c.path, c.frames, c.fps, false); },
          [&](const ui::cmd::ExportGltf& c) { export_motion(c.path, c.frames, c.fps, true); },
          [&](const ui::cmd::ExportVideo& c) { start_video(c); },
          [&](const ui::cmd::Undo&) { step_history(undo_past, undo_future); },
          [&](const ui::cmd::Redo&) { step_history(undo_future, undo_past); },
          [&](const ui::cmd::OpenClip& c) { open_clip(c.path); },
          [&](const ui::cmd::DropFiles& c) {
            for (const std::string& p : c.paths) open_dropped(p);
          },
          [&](const ui::cmd::LoadCharacter& c) { load_character_file(c.path); },
          [&](const ui::cmd::ClearCharacter&) { clear_character(); },
          [&](const ui::cmd::SetCompare& c) {
            ui.compare = c.settings;
            ui.compare.trail_frames = std::clamp(ui.compare.trail_frames, 2, 240);
          },
          [&](const ui::cmd::AddSegment&) { apply_sequence(command); },
          [&](const ui::cmd::RemoveSegment&) { apply_sequence(command); },
          [&](const ui::cmd::MoveSegment&) { apply_sequence(command); },
          [&](const ui::cmd::EditSegment&) { apply_sequence(command); },
          [&](const ui::cmd::SetTransition&) { apply_sequence(command); },
          [&](const ui::cmd::ClearSequence&) { apply_sequence(command); },
          [&](const ui::cmd::PlaySequence&) { apply_sequence(command); },
          [&](const ui::cmd::SetClipSeconds&) { apply_sequence(command); },
          [&](const ui::cmd::CancelVideo&) {
            if (!video) return;
            video.reset();  // the writer abandons the file: nothing is left behind
            view.exporting.video_progress = -1;
            view.exporting.last_path.clear();
            view.exporting.error = "the video was cancelled; nothing was written";
          },
      },
      command);
  update_edit_view();
}

// ---------------------------------------------------------------- undo

App::EditState App::edit_state() const {
  const ui::GenerateView& g = view.gen;
  return EditState{g.activity, g.emotion_a, g.emotion_b, g.emotion_mix, g.z, g.origin, reference,
                   view.sequence.segments, view.sequence.transition_s, {}};
}

void App::record_edit(const std::string& what, bool merge, bool drag) {
  if (merge && undo_gesture && !undo_past.empty()) return;  // the drag's step is open already
  EditState s = edit_state();
  s.what = what;
  undo_past.push_back(std::move(s));
  if (undo_past.size() > kUndoLimit) undo_past.erase(undo_past.begin());
  undo_future.clear();
  undo_gesture = drag;
}

void App::restore_edit(EditState s) {
  undo_gesture = false;
  if (!bundle || s.z.size() != static_cast<std::size_t>(bundle->model.config.Z)) return;
  ui::GenerateView& g = view.gen;
  g.activity = s.activity;
  g.emotion_a = s.emotion_a;
  g.emotion_b = s.emotion_b;
  g.emotion_mix = s.mix;
  g.z = std::move(s.z);
  g.origin = std::move(s.origin);
  reference = std::move(s.reference);
  ui::SequenceView& seq = view.sequence;
  seq.segments = std::move(s.segments);
  seq.transition_s = s.transition;
  if (seq.segments.empty()) seq.playing = false;
  regenerate = true;
}

void App::step_history(std::vector<EditState>& from, std::vector<EditState>& to) {
  if (from.empty()) return;
  EditState now = edit_state();
  now.what = from.back().what;
  to.push_back(std::move(now));
  EditState back = std::move(from.back());
  from.pop_back();
  restore_edit(std::move(back));
}

void App::update_edit_view() {
  ui::EditView& e = view.edit;
  e.can_undo = !undo_past.empty();
  e.can_redo = !undo_future.empty();
  e.undo_what = e.can_undo ? undo_past.back().what : std::string();
  e.redo_what = e.can_redo ? undo_future.back().what : std::string();
}

// ---------------------------------------------------------------- files

void App::open_clip(const std::string& path) {
  ui::DataView& d = view.data;
  try {
    Motion m;
    if (is_gltf_path(path)) {
      m = load_gltf(path);
    } else {
      BvhReadResult r = load_bvh(path);
      for (const std::string& w : r.warnings) std::fprintf(stderr, "saae-studio: %s\n", w.c_str());
      m = std::move(r.motion);
    }
    if (m.frames == 0) throw Error(path + ": the clip has no frames");
    const std::string name = std::filesystem::path(path).filename().string();
    play(std::move(m), std::nullopt, "clip " + name + "  (a file, " + std::filesystem::path(path).parent_path().string() + ")");
    view.gen.origin = "clip " + name;  // exported as it is, never foot-locked
    view.sequence.playing = false;
    d.selected_clip = -1;
    d.error.clear();
  } catch (const std::exception& e) {
    d.error = e.what();  // what played before plays on
  }
}

void App::open_dropped(const std::string& path) {
  std::error_code ec;
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (std::filesystem::is_directory(path, ec)) {
    ui.data_path = path;
    apply(ui::cmd::OpenDataset{path});
  } else if (ext == ".safetensors") {
    apply(ui::cmd::LoadModel{path});
  } else if ((ext == ".glb" || ext == ".gltf") && unanimated_character(path)) {
    // A character without animations of its own: everything plays on it.
    load_character_file(path);
  } else if (ext == ".bvh" || ext == ".glb" || ext == ".gltf") {
    open_clip(path);
  } else {
    view.data.error = path + ": drop a clip (.bvh, .glb, .gltf), a dataset folder or a model (.safetensors)";
  }
}

}  // namespace saae::app
