#include "core/model/trainer.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>

#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include "core/base/error.h"
#include "core/model/checkpoint/checkpoint.h"
#include "core/model/training_data.h"

namespace saae {

// One-hot conditions for windows idx[0..B) into c (B, A+E).
void fill_conditions(const ModelConfig& cfg, const WindowSet& w, const int* idx, int B,
                     std::vector<float>& c) {
  const int C = cfg.C();
  c.assign(static_cast<std::size_t>(B) * C, 0.0f);
  if (C == 0) return;
  for (int b = 0; b < B; ++b) {
    c[static_cast<std::size_t>(b) * C + w.activity[idx[b]]] = 1.0f;
    c[static_cast<std::size_t>(b) * C + cfg.A + w.emotion[idx[b]]] = 1.0f;
  }
}

void fill_windows(const WindowSet& w, const int* idx, int B, std::vector<float>& x) {
  const std::size_t n = static_cast<std::size_t>(w.T) * w.D;
  x.resize(static_cast<std::size_t>(B) * n);
  for (int b = 0; b < B; ++b) std::copy_n(w.window(idx[b]), n, x.data() + b * n);
}

namespace {

// The discriminator and the regulariser learn at adversarial_lr_ratio times
// the autoencoder's rate (the spec's 1e-4 against 1e-3 is 0.1), whatever the
// schedule makes of it.
void apply_lr(Optimizers& opt, float lr, float adversarial_ratio) {
  opt.ae.lr = lr;
  opt.d.lr = lr * adversarial_ratio;
  opt.g.lr = lr * adversarial_ratio;
}

constexpr double kPi = 3.14159265358979323846;

void check_windows(const WindowSet& w, const ModelConfig& cfg, const char* what) {
  if (w.count() == 0) return;
  if (w.T != cfg.T || w.D != cfg.D)
    throw Error(std::string("trainer: ") + what + " windows are " + std::to_string(w.T) + "x" +
                std::to_string(w.D) + " frames x features, the model wants " +
                std::to_string(cfg.T) + "x" + std::to_string(cfg.D));
  if (w.frames.size() % static_cast<std::size_t>(w.D) != 0 || w.emotion.size() != w.start.size() ||
      w.activity.size() != w.start.size())
    throw Error(std::string("trainer: ") + what + " windows have inconsistent sizes");
  for (int i = 0; i < w.count(); ++i)
    if (w.start[i] < 0 || w.start[i] + w.T > w.frame_count())
      throw Error(std::string("trainer: ") + what + " window " + std::to_string(i) +
                  " runs past the end of its frames");
  const bool labelled = cfg.C() > 0 || cfg.prior == PriorKind::mixture;
  for (int i = 0; i < w.count() && labelled; ++i)
    if (w.activity[i] < 0 || w.activity[i] >= std::max(cfg.A, 1) || w.emotion[i] < 0 ||
        w.emotion[i] >= std::max(cfg.E, 1))
      throw Error(std::string("trainer: ") + what + " window " + std::to_string(i) +
                  " has a label outside the model's classes");
}

// A step is good when its losses and gradient norms are finite and the
// updated weights are too (a finite loss with an infinite gradient would
// otherwise poison the "good" copy).
bool finite(const StepLosses& l, const SaaeModel& m) {
  auto all = [](const auto& v) {
    return Eigen::Map<const Eigen::ArrayXf>(v.data(), static_cast<Eigen::Index>(v.size())).allFinite();
  };
  return std::isfinite(l.L_rec) && std::isfinite(l.L_D) && std::isfinite(l.L_G) &&
         std::isfinite(l.norm_ae) && std::isfinite(l.norm_d) && std::isfinite(l.norm_g) &&
         all(m.enc) && all(m.dec) && all(m.disc);
}

}  // namespace

const char* trainer_state_name(TrainerState s) {
  switch (s) {
    case TrainerState::idle: return "idle";
    case TrainerState::running: return "running";
    case TrainerState::paused: return "paused";
    case TrainerState::finished: return "finished";
    case TrainerState::stopped: return "stopped";
    case TrainerState::failed: return "failed";
  }
  return "?";
}

// Everything the thread owns while it runs.
struct Trainer::Run {
  SaaeModel model;
  Optimizers opt;
  SaaeModel good_model;  // the last weights known finite
  Optimizers good_opt;
  Workspace ws;
  LossHistory history;
  float lr = 0;       // the learning rate of the current step
  float base_lr = 0;  // the schedule's peak (set_lr and NaN recovery move it)
  float adv_ratio = 0.1f;  // the adversarial phases' lr over lr at the current step
  long adv_ramp_steps = 0;  // over which adv_ratio grows (adversarial_ramp_length)
  long total_steps = 0;
  int epochs_total = 0;
  int nan_recoveries = 0, save_failures = 0;
  bool saved = false;
  std::vector<std::string> events;
  long step = 0;
  int epoch = 0;
  long steps_per_epoch = 0;
  double steps_per_second = 0;
  // Where the loop stands, all that a checkpoint needs besides the above:
  // the batch of `position` in epoch `epoch` is the next, drawn from
  // `order`; the sums are over the epoch's kept steps so far.
  long position = 0;
  std::vector<int> order;
  double sum_rec = 0, sum_d = 0, sum_g = 0, sum_acc = 0;
  int counted = 0;
  std::mt19937_64 batch_rng, prior_rng;
  double seconds_before = 0;  // training time of the sessions before this one (resumed runs)
  std::chrono::steady_clock::time_point t0;
  std::chrono::steady_clock::time_point checkpoint_time;
  long checkpoint_step = -1;  // of the last checkpoint written
  long checkpoint_tried = 0;  // the step of the last attempt, written or not
  int checkpoint_failures = 0;
  long resumed_from = -1;
  double seconds() const {
    return seconds_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

namespace {
// The run's epochs: the asked number, or more when min_steps needs them.
int run_epochs(const TrainerOptions& o, long steps_per_epoch) {
  long e = o.epochs;
  if (o.min_steps > 0) e = std::max(e, (o.min_steps + steps_per_epoch - 1) / steps_per_epoch);
  return static_cast<int>(std::min<long>(e, 1000000));
}

// How long a run of `windows` training windows in batches of B is, and the
// peak learning rate that length gives: one reckoning for the first
// snapshot (which the caller reads before the run starts) and the run.
struct RunLength {
  long steps_per_epoch = 0;
  int epochs = 0;
  long total_steps = 0;
  float peak_lr = 0;
  long adversarial_ramp_steps = 0;
};

RunLength run_length(const TrainerOptions& o, int windows, int B) {
  RunLength r;
  r.steps_per_epoch = std::max(1, windows / B);
  r.epochs = run_epochs(o, r.steps_per_epoch);
  r.total_steps = r.steps_per_epoch * r.epochs;
  r.peak_lr = budget_lr(o.lr, o.lr_full_steps, r.total_steps);
  r.adversarial_ramp_steps = adversarial_ramp_length(o.adversarial_ramp_steps, o.adversarial_ramp_epochs, o.epochs,
                                                     r.epochs, r.steps_per_epoch);
  return r;
}
}  // namespace

const char* lr_schedule_name(LrSchedule s) { return s == LrSchedule::cosine ? "cosine" : "constant"; }

LrSchedule parse_lr_schedule(const std::string& name) {
  if (name == "constant") return LrSchedule::constant;
  if (name == "cosine") return LrSchedule::cosine;
  throw Error("unknown learning-rate schedule '" + name + "'; known: constant, cosine");
}

float adversarial_ratio_at(float start, float ratio, long ramp_steps, long step) {
  if (ramp_steps <= 0 || step >= ramp_steps) return ratio;
  const double t = static_cast<double>(std::max(0L, step)) / static_cast<double>(ramp_steps);
  return static_cast<float>(start + (ratio - start) * t);
}

long adversarial_ramp_length(long ramp_steps, int ramp_epochs, int asked_epochs, int epochs, long steps_per_epoch) {
  if (ramp_steps <= 0 || ramp_epochs <= 0 || epochs != asked_epochs) return ramp_steps;
  return std::min(ramp_steps, long(ramp_epochs) * steps_per_epoch);
}

float budget_lr(float lr, long full_steps, long total_steps) {
  if (full_steps <= 0 || total_steps <= full_steps) return lr;
  return static_cast<float>(lr * std::sqrt(double(full_steps) / double(total_steps)));
}

float scheduled_lr(LrSchedule schedule, float lr, long step, long total, float warmup, float floor) {
  if (schedule == LrSchedule::constant || total <= 1) return lr;
  const double t = std::clamp(static_cast<double>(step) / static_cast<double>(total - 1), 0.0, 1.0);
  const double w = std::clamp(static_cast<double>(warmup), 0.0, 0.5);
  if (t < w) return static_cast<float>(lr * (0.1 + 0.9 * t / w));
  const double u = w < 1.0 ? (t - w) / (1.0 - w) : 1.0;
  const double f = std::clamp(static_cast<double>(floor), 0.0, 1.0);
  return static_cast<float>(lr * (f + (1.0 - f) * 0.5 * (1.0 + std::cos(kPi * u))));
}

Trainer::Trainer(SaaeModel model, WindowSet train, WindowSet val, TrainerOptions options)
    : initial_model_(std::move(model)),
      train_(std::move(train)),
      val_(std::move(val)),
      options_(std::move(options)) {
  const ModelConfig& cfg = initial_model_.config;
  if (train_.count() == 0) throw Error("trainer: there are no training windows");
  check_windows(train_, cfg, "training");
  check_windows(val_, cfg, "validation");
  if (cfg.kind == ModelKind::seq2seq && train_.count() < 2)
    throw Error("trainer: a Seq2Seq model needs at least 2 training windows to fit its Gaussian");
  if (options_.epochs < 1) throw Error("trainer: epochs must be at least 1");
  if (options_.min_steps < 0) throw Error("trainer: min_steps must not be negative");
  if (!(options_.lr > 0) || !std::isfinite(options_.lr))
    throw Error("trainer: the learning rate must be positive");
  if (!(options_.adversarial_lr_ratio > 0) || !std::isfinite(options_.adversarial_lr_ratio) ||
      !(options_.adversarial_lr_start > 0) || !std::isfinite(options_.adversarial_lr_start))
    throw Error("trainer: the adversarial learning-rate ratios must be positive");
  if (options_.snapshot_every < 1) options_.snapshot_every = 1;
  const RunLength length = run_length(options_, train_.count(), cfg.B);
  if (options_.data_fingerprint != 0)
    data_fingerprint_ = options_.data_fingerprint;
  else if (!options_.checkpoint_path.empty() || options_.resume)
    data_fingerprint_ = windows_fingerprint(train_, val_);
  if (const auto& c = options_.resume) {
    const std::string name =
        options_.checkpoint_path.empty() ? "the checkpoint" : options_.checkpoint_path;
    check_checkpoint_matches(*c, options_.run_identity, model_config_json(cfg), data_fingerprint_,
                             name);
    if (static_cast<int>(c->order.size()) != train_.count() || c->epoch >= length.epochs ||
        c->position >= length.steps_per_epoch)
      throw Error(name + ": the checkpoint's position (epoch " + std::to_string(c->epoch + 1) +
                  ", batch " + std::to_string(c->position + 1) + ") is not in this run of " +
                  std::to_string(length.epochs) + " epochs of " +
                  std::to_string(length.steps_per_epoch) + " steps");
    for (int i : c->order)
      if (i < 0 || i >= train_.count())
        throw Error(name + ": the checkpoint's batch order is damaged");
  }
  auto first = std::make_shared<TrainerSnapshot>();
  first->model = options_.resume ? options_.resume->model : initial_model_;
  if (options_.resume) {
    first->step = options_.resume->step;
    first->epoch = options_.resume->epoch;
    first->history = options_.resume->history;
    first->resumed_from = options_.resume->step;
  }
  first->epochs_total = length.epochs;
  first->steps_per_epoch = length.steps_per_epoch;
  first->lr = length.peak_lr;
  first->adversarial_ramp_steps = length.adversarial_ramp_steps;
  snapshot_ = std::move(first);
}

Trainer::~Trainer() {
  stop();
  join();
}

void Trainer::start() {
  if (thread_.joinable() || have_result_) return;
  state_ = TrainerState::running;
  thread_ = std::thread([this] { run(); });
}

void Trainer::pause() {
  std::lock_guard lock(queue_mutex_);
  queue_.push_back({Command::pause});
  queue_cv_.notify_all();
}
void Trainer::resume() {
  std::lock_guard lock(queue_mutex_);
  queue_.push_back({Command::resume});
  queue_cv_.notify_all();
}
void Trainer::stop() {
  std::lock_guard lock(queue_mutex_);
  queue_.push_back({Command::stop});
  queue_cv_.notify_all();
}
void Trainer::set_lr(float lr) {
  if (!(lr > 0) || !std::isfinite(lr)) throw Error("trainer: the learning rate must be positive");
  std::lock_guard lock(queue_mutex_);
  queue_.push_back({Command::set_lr, lr});
  queue_cv_.notify_all();
}

void Trainer::join() {
  if (thread_.joinable()) thread_.join();
}

std::shared_ptr<const TrainerSnapshot> Trainer::latest() const {
  std::lock_guard lock(snapshot_mutex_);
  return snapshot_;
}

ModelBundle Trainer::result() const {
  if (thread_.joinable() || !have_result_) throw Error("trainer: no result before training ends");
  return result_;
}

void Trainer::publish(Run& r, TrainerState s, const std::string& message) {
  // Built outside the lock; the lock only guards the pointer swap.
  auto snap = std::make_shared<TrainerSnapshot>();
  snap->state = s;
  snap->step = r.step;
  snap->epoch = r.epoch;
  snap->epochs_total = r.epochs_total;
  snap->steps_per_epoch = r.steps_per_epoch;
  snap->steps_per_second = r.steps_per_second;
  snap->lr = r.lr;
  snap->adversarial_ramp_steps = r.adv_ramp_steps;
  snap->nan_recoveries = r.nan_recoveries;
  snap->save_failures = r.save_failures;
  snap->saved = r.saved;
  snap->checkpoint_step = r.checkpoint_step;
  snap->checkpoint_failures = r.checkpoint_failures;
  snap->resumed_from = r.resumed_from;
  snap->history = r.history;
  snap->model = r.model;
  snap->message = message;
  snap->events = r.events;
  std::shared_ptr<const TrainerSnapshot> done = std::move(snap);
  std::lock_guard lock(snapshot_mutex_);
  snapshot_.swap(done);
  // The old snapshot (now in `done`) is freed after the lock is released,
  // possibly here if no reader holds it.
}

bool Trainer::drain_commands(Run& r) {
  std::unique_lock lock(queue_mutex_);
  bool paused = false;
  for (;;) {
    while (!queue_.empty()) {
      const Queued q = queue_.front();
      queue_.pop_front();
      switch (q.command) {
        case Command::stop: return false;
        case Command::pause: paused = true; break;
        case Command::resume: paused = false; break;
        case Command::set_lr:
          // The schedule keeps its shape around the new peak.
          r.base_lr = q.value;
          r.lr = scheduled_lr(options_.lr_schedule, r.base_lr, r.step, r.total_steps, options_.lr_warmup,
                              options_.lr_floor);
          apply_lr(r.opt, r.lr, r.adv_ratio);
          r.events.push_back("learning rate set to " + std::to_string(r.base_lr));
          break;
      }
    }
    if (!paused) {
      if (state_ == TrainerState::paused) {
        state_ = TrainerState::running;
        lock.unlock();
        publish(r, TrainerState::running, "resumed");
        lock.lock();
        continue;  // a command may have arrived meanwhile
      }
      return true;
    }
    if (state_ != TrainerState::paused) {
      state_ = TrainerState::paused;
      lock.unlock();
      publish(r, TrainerState::paused, "paused at step " + std::to_string(r.step));
      lock.lock();
      continue;
    }
    queue_cv_.wait(lock, [this] { return !queue_.empty(); });
  }
}

void Trainer::run() {
  Run r;
  try {
#ifdef __linux__
    // On Linux a thread's niceness is its own (setpriority on its tid).
    if (options_.nice > 0) setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), options_.nice);
#endif
    if (options_.threads > 0) set_threads(options_.threads);
    else set_threads(default_threads());
    const ModelConfig& cfg = initial_model_.config;
    const TrainerCheckpoint* resume = options_.resume.get();
    r.model = resume ? resume->model : initial_model_;
    r.opt = make_optimizers(r.model);
    const int B = cfg.B;
    const int N = train_.count();
    const RunLength length = run_length(options_, N, B);
    r.adv_ramp_steps = length.adversarial_ramp_steps;
    r.adv_ratio = adversarial_ratio_at(options_.adversarial_lr_start, options_.adversarial_lr_ratio,
                                       r.adv_ramp_steps, 0);
    r.steps_per_epoch = length.steps_per_epoch;
    r.epochs_total = length.epochs;
    r.total_steps = length.total_steps;
    r.base_lr = length.peak_lr;
    r.lr = r.base_lr;
    apply_lr(r.opt, r.lr, r.adv_ratio);
    // Two generators so that the prior samples do not depend on how many
    // numbers the shuffles drew (and vice versa).
    r.batch_rng.seed(options_.seed);
    r.prior_rng.seed(options_.seed ^ 0x9e3779b97f4a7c15ull);
    r.order.resize(static_cast<std::size_t>(N));
    if (resume) {
      // Everything the loop would hold at that point of the unbroken run.
      r.opt = resume->opt;
      r.step = resume->step;
      r.epoch = resume->epoch;
      r.position = resume->position;
      r.order = resume->order;
      r.sum_rec = resume->sum_rec;
      r.sum_d = resume->sum_d;
      r.sum_g = resume->sum_g;
      r.sum_acc = resume->sum_acc;
      r.counted = resume->counted;
      std::istringstream(resume->batch_rng) >> r.batch_rng;
      std::istringstream(resume->prior_rng) >> r.prior_rng;
      r.lr = resume->lr;
      r.base_lr = resume->base_lr;
      r.nan_recoveries = resume->nan_recoveries;
      r.save_failures = resume->save_failures;
      r.seconds_before = resume->seconds;
      r.events = resume->events;
      r.history = resume->history;
      r.checkpoint_step = resume->step;
      r.checkpoint_tried = resume->step;
      r.resumed_from = resume->step;
      r.events.push_back("resumed from step " + std::to_string(r.step));
      step_ = r.step;
      epoch_ = r.epoch;
    }
    r.good_model = r.model;
    r.good_opt = r.opt;
    std::vector<int> idx(static_cast<std::size_t>(B));
    std::vector<int> act(static_cast<std::size_t>(B)), emo(static_cast<std::size_t>(B));
    std::vector<float> x, c, z_real(static_cast<std::size_t>(B) * cfg.Z);
    r.t0 = std::chrono::steady_clock::now();
    r.checkpoint_time = r.t0;
    auto rate_t = r.t0;
    long rate_step = r.step;
    publish(r, TrainerState::running, resume ? r.events.back() : "training started");
    bool stopped = false;
    for (int e = r.epoch; e < r.epochs_total && !stopped; ++e) {
      // A resumed epoch has its order and sums already.
      if (!(resume && e == resume->epoch)) {
        for (int i = 0; i < N; ++i) r.order[i] = i;
        // Fisher-Yates with our own index draw: std::shuffle's use of the
        // generator differs between standard libraries.
        for (int i = N - 1; i > 0; --i)
          std::swap(r.order[i],
                    r.order[static_cast<int>(r.batch_rng() % static_cast<std::uint64_t>(i + 1))]);
        r.position = 0;
        r.sum_rec = r.sum_d = r.sum_g = r.sum_acc = 0;
        r.counted = 0;
      }
      for (; r.position < r.steps_per_epoch; ++r.position) {
        const long s = r.position;
        if (!drain_commands(r)) {
          stopped = true;
          if (!options_.checkpoint_path.empty()) write_checkpoint(r);
          break;
        }
        if (!options_.checkpoint_path.empty() && r.step != r.checkpoint_tried) {
          const bool due = options_.checkpoint_steps > 0
                               ? r.step - r.checkpoint_tried >= options_.checkpoint_steps
                               : options_.checkpoint_seconds > 0 &&
                                     std::chrono::duration<double>(
                                         std::chrono::steady_clock::now() - r.checkpoint_time)
                                             .count() >= options_.checkpoint_seconds;
          if (due) write_checkpoint(r);
        }
        for (int b = 0; b < B; ++b) idx[b] = r.order[(s * B + b) % N];
        fill_windows(train_, idx.data(), B, x);
        fill_conditions(cfg, train_, idx.data(), B, c);
        for (int b = 0; b < B; ++b) {
          act[b] = train_.activity[idx[b]];
          emo[b] = train_.emotion[idx[b]];
        }
        sample_prior(cfg, r.prior_rng, act.data(), emo.data(), B, z_real.data());
        if (options_.batch_hook) options_.batch_hook(r.step, x);
        if (options_.lr_schedule != LrSchedule::constant)
          r.lr = scheduled_lr(options_.lr_schedule, r.base_lr, r.step, r.total_steps,
                              options_.lr_warmup, options_.lr_floor);
        r.adv_ratio = adversarial_ratio_at(options_.adversarial_lr_start,
                                           options_.adversarial_lr_ratio, r.adv_ramp_steps, r.step);
        apply_lr(r.opt, r.lr, r.adv_ratio);
        const StepLosses l = train_step(r.model, r.opt, x.data(), c.empty() ? nullptr : c.data(),
                                        z_real.data(), r.ws);
        if (!finite(l, r.model)) {
          // Discard the step: weights and moments back to the last good ones,
          // learning rates halved (the current lr survives the restore).
          r.model = r.good_model;
          r.opt = r.good_opt;
          r.base_lr *= 0.5f;
          r.lr *= 0.5f;
          apply_lr(r.opt, r.lr, r.adv_ratio);
          ++r.nan_recoveries;
          char msg[200];
          std::snprintf(msg, sizeof msg,
                        "non-finite loss at step %ld (L_rec %g, L_D %g, L_G %g): step discarded, "
                        "weights restored, learning rate halved to %g",
                        r.step + 1, l.L_rec, l.L_D, l.L_G, r.lr);
          r.events.push_back(msg);
          publish(r, TrainerState::running, msg);
          continue;
        }
        r.good_model = r.model;
        r.good_opt = r.opt;
        ++r.step;
        r.history.steps.push_back({r.step, e + 1, l.L_rec, l.L_D, l.L_G, l.disc_acc});
        r.sum_rec += l.L_rec;
        r.sum_d += l.L_D;
        r.sum_g += l.L_G;
        r.sum_acc += l.disc_acc;
        ++r.counted;
        const auto now = std::chrono::steady_clock::now();
        const double dt = std::chrono::duration<double>(now - rate_t).count();
        if (dt >= 0.5 || r.step - rate_step >= 100 || r.steps_per_second == 0) {
          if (dt > 0) r.steps_per_second = static_cast<double>(r.step - rate_step) / dt;
          rate_t = now;
          rate_step = r.step;
          steps_per_second_ = r.steps_per_second;
        }
        step_ = r.step;
        if (r.step % options_.snapshot_every == 0) publish(r, TrainerState::running, "");
      }
      if (stopped) break;
      r.epoch = e + 1;
      epoch_ = r.epoch;
      EpochRecord er;
      er.epoch = r.epoch;
      er.step = r.step;
      if (r.counted > 0) {
        er.L_rec = static_cast<float>(r.sum_rec / r.counted);
        er.L_D = static_cast<float>(r.sum_d / r.counted);
        er.L_G = static_cast<float>(r.sum_g / r.counted);
        er.disc_acc = static_cast<float>(r.sum_acc / r.counted);
      }
      if (val_.count() > 0) {
        // Validation L_rec over the whole split, batch by batch, weighted by
        // batch size so the last partial batch counts as much as it holds.
        double total = 0;
        for_each_batch(
            cfg, val_, B,
            [&](int, int nb, const std::vector<float>& vx, const std::vector<float>& vc) {
              total += static_cast<double>(reconstruction_loss(
                           r.model, vx.data(), vc.empty() ? nullptr : vc.data(), nb, cfg.T, r.ws)) *
                       nb;
            });
        er.val_L_rec = static_cast<float>(total / val_.count());
      }
      r.history.epochs.push_back(er);
      std::string msg = "epoch " + std::to_string(r.epoch) + " done";
      const bool last = r.epoch == r.epochs_total;
      if (!options_.save_path.empty() && options_.save_every > 0 && !last &&
          r.epoch % options_.save_every == 0) {
        try {
          ModelBundle b = options_.file_template;
          b.model = r.model;
          b.training = {r.epoch,
                        r.step,
                        er.L_rec,
                        er.L_D,
                        er.L_G,
                        er.disc_acc,
                        std::max(er.val_L_rec, 0.0f),
                        r.lr,
                        r.seconds()};
          save_model_file(options_.save_path, b);
          msg += "; saved " + options_.save_path;
        } catch (const Error& err) {
          ++r.save_failures;
          msg += std::string("; save failed, training goes on: ") + err.what();
        }
        r.events.push_back(msg);
      }
      publish(r, TrainerState::running, msg);
    }

    // The finished bundle: weights, codes' Gaussian (Seq2Seq) or label latents (csaae), and PCA.
    ModelBundle b = options_.file_template;
    b.model = r.model;
    const std::vector<float> codes = encode_windows(r.model, train_);
    if (cfg.kind == ModelKind::seq2seq) b.gaussian = fit_gaussian(codes.data(), N, cfg.Z);
    if (cfg.kind == ModelKind::csaae && N >= 2)
      b.label_latents = fit_label_latents(codes.data(), train_.activity.data(), train_.emotion.data(), N, cfg.A,
                                          cfg.E, cfg.Z);
    b.pca = fit_latent_pca(codes.data(), N, cfg.Z);
    if (N > 0 && b.frame_time > 0) {
      // The rig's trajectory joint, where the file has a usable layout (a
      // trainer fed windows alone may have none: every feature then).
      int trajectory_joint = -1;
      try {
        trajectory_joint = model_rig(b, "training").layout.trajectory_joint;
      } catch (const Error&) {
      }
      b.detail = fit_detail_noise(r.model, train_, static_cast<int>(b.activities.size()),
                                  static_cast<int>(b.emotions.size()), 1.0f / b.frame_time,
                                  detail_features(b.skeleton, trajectory_joint, cfg.D));
    }
    const EpochRecord last_epoch = r.history.epochs.empty() ? EpochRecord{} : r.history.epochs.back();
    const StepRecord last_step = r.history.steps.empty() ? StepRecord{} : r.history.steps.back();
    b.training = {r.epoch,
                  r.step,
                  last_step.L_rec,
                  last_step.L_D,
                  last_step.L_G,
                  last_step.disc_acc,
                  std::max(last_epoch.val_L_rec, 0.0f),
                  r.lr,
                  r.seconds()};
    std::string msg = stopped ? "stopped at step " + std::to_string(r.step) : "training finished";
    if (!options_.save_path.empty()) {
      try {
        save_model_file(options_.save_path, b);
        r.saved = true;
        msg += "; saved " + options_.save_path;
      } catch (const Error& err) {
        ++r.save_failures;
        msg += std::string("; save failed: ") + err.what();
      }
      r.events.push_back(msg);
    }
    // A finished run whose model is kept needs its checkpoint no more.
    if (!stopped && !options_.checkpoint_path.empty() && (options_.save_path.empty() || r.saved)) {
      std::error_code ec;
      std::filesystem::remove(options_.checkpoint_path, ec);
    }
    result_ = std::move(b);
    have_result_ = true;
    const TrainerState end = stopped ? TrainerState::stopped : TrainerState::finished;
    publish(r, end, msg);
    state_ = end;
  } catch (const std::exception& err) {
    r.events.push_back(std::string("training failed: ") + err.what());
    publish(r, TrainerState::failed, r.events.back());
    state_ = TrainerState::failed;
  }
}

void Trainer::write_checkpoint(Run& r) {
  TrainerCheckpoint c;
  c.identity = options_.run_identity;
  c.model_config = model_config_json(initial_model_.config);
  c.data_fingerprint = data_fingerprint_;
  c.step = r.step;
  c.epoch = r.epoch;
  c.position = r.position;
  c.order = r.order;
  c.sum_rec = r.sum_rec;
  c.sum_d = r.sum_d;
  c.sum_g = r.sum_g;
  c.sum_acc = r.sum_acc;
  c.counted = r.counted;
  std::ostringstream batch, prior;
  batch << r.batch_rng;
  prior << r.prior_rng;
  c.batch_rng = batch.str();
  c.prior_rng = prior.str();
  c.lr = r.lr;
  c.base_lr = r.base_lr;
  c.nan_recoveries = r.nan_recoveries;
  c.save_failures = r.save_failures;
  c.seconds = r.seconds();
  c.events = r.events;
  c.history = r.history;
  // Between steps the weights are those of the last kept step: a discarded
  // step has already been undone (r.model == r.good_model).
  c.model = r.model;
  c.opt = r.opt;
  r.checkpoint_time = std::chrono::steady_clock::now();
  r.checkpoint_tried = r.step;
  try {
    save_checkpoint(options_.checkpoint_path, c);
    r.checkpoint_step = r.step;
  } catch (const Error& err) {
    // Tried again at the next interval, not at the next step.
    ++r.checkpoint_failures;
    r.events.push_back(std::string("checkpoint failed, training goes on: ") + err.what());
    publish(r, state_.load(), r.events.back());
  }
}

std::vector<float> encode_windows(const SaaeModel& model, const WindowSet& w) {
  const ModelConfig& cfg = model.config;
  const int N = w.count();
  std::vector<float> codes(static_cast<std::size_t>(N) * cfg.Z);
  Workspace ws;
  for_each_batch(cfg, w, cfg.B,
                 [&](int first, int nb, const std::vector<float>& x, const std::vector<float>& c) {
                   encode(model, x.data(), c.empty() ? nullptr : c.data(), nb, w.T,
                          codes.data() + static_cast<std::size_t>(first) * cfg.Z, ws);
                 });
  return codes;
}

LatentPca fit_latent_pca(const float* codes, int N, int Z) {
  if (N < 1 || Z < 1) throw Error("latent PCA: no codes");
  // Covariance in double: N can be large and the codes' scale varies.
  const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> X(
      codes, N, Z);
  const Eigen::MatrixXd Xd = X.cast<double>();
  const Eigen::RowVectorXd mean = Xd.colwise().mean();
  const Eigen::MatrixXd centred = Xd.rowwise() - mean;
  const Eigen::MatrixXd cov = (centred.transpose() * centred) / std::max(1, N - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  LatentPca p;
  p.mean = mean.transpose().cast<float>();
  p.axes.resize(Z, Z);
  p.var.resize(Z);
  // Eigen sorts eigenvalues ascending; the studio wants the largest first.
  for (int k = 0; k < Z; ++k) {
    const int src = Z - 1 - k;
    Eigen::VectorXd v = eig.eigenvectors().col(src);
    // A fixed sign (largest component positive) so that slider directions do
    // not flip between runs.
    Eigen::Index imax = 0;
    v.cwiseAbs().maxCoeff(&imax);
    if (v(imax) < 0) v = -v;
    p.axes.row(k) = v.transpose().cast<float>();
    p.var(k) = static_cast<float>(std::max(0.0, eig.eigenvalues()(src)));
  }
  return p;
}

std::string loss_history_csv(const LossHistory& h) {
  std::string out = "kind,epoch,step,L_rec,L_D,L_G,disc_acc,val_L_rec\n";
  char line[256];
  std::size_t next_epoch = 0;
  for (std::size_t i = 0; i < h.steps.size(); ++i) {
    const StepRecord& s = h.steps[i];
    // Epoch rows follow the last step of their epoch.
    while (next_epoch < h.epochs.size() && h.epochs[next_epoch].step < s.step) {
      const EpochRecord& e = h.epochs[next_epoch++];
      std::snprintf(line, sizeof line, "epoch,%d,%ld,%.9g,%.9g,%.9g,%.9g,%.9g\n", e.epoch, e.step,
                    e.L_rec, e.L_D, e.L_G, e.disc_acc, e.val_L_rec);
      out += line;
    }
    std::snprintf(line, sizeof line, "step,%d,%ld,%.9g,%.9g,%.9g,%.9g,\n", s.epoch, s.step, s.L_rec,
                  s.L_D, s.L_G, s.disc_acc);
    out += line;
  }
  for (; next_epoch < h.epochs.size(); ++next_epoch) {
    const EpochRecord& e = h.epochs[next_epoch];
    std::snprintf(line, sizeof line, "epoch,%d,%ld,%.9g,%.9g,%.9g,%.9g,%.9g\n", e.epoch, e.step,
                  e.L_rec, e.L_D, e.L_G, e.disc_acc, e.val_L_rec);
    out += line;
  }
  return out;
}

}  // namespace saae
