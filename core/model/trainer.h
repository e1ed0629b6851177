// core/model/trainer.h: trains a model in a background thread and publishes its
// progress without ever blocking on its readers.
//
// The trainer thread owns the model, the optimisers and the data (Tracy's
// worker style). Others talk to it in three ways:
//   - commands (pause, resume, stop, learning rate) go into a small
//     mutex-protected queue that the thread drains between steps;
//   - progress (state, epoch, step, steps/s) lives in atomics;
//   - every `snapshot_every` steps, at each epoch end and at every change of
//     state it publishes an immutable shared_ptr<const TrainerSnapshot>
//     (losses, a copy of the weights, ...) under a mutex held only for the
//     pointer swap, so `latest()` is cheap from any thread.
// Training is deterministic given the seed and one thread: the batch order
// and the prior samples come from seeded generators owned by the thread.
// A step whose losses are not finite is discarded: the last good weights and
// optimiser moments are restored, the learning rates halved, and the event
// reported; a poisoned model is never published or written. Periodic saves
// (`save_every` epochs) are atomic; a failed save is reported and training
// goes on, leaving the previous file intact. Checkpoints of the whole run
// (core/model/checkpoint/checkpoint.h) are written between steps and when it is
// stopped; a trainer given one continues that run exactly. After the last epoch the trainer
// encodes the training windows, fits the Seq2Seq sampling Gaussian and the
// principal axes of the codes (for the studio's latent sliders).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/model/model_file.h"
#include "core/model/saae_model.h"
#include "core/model/step_series.h"

namespace saae {

struct TrainerCheckpoint;  // core/model/checkpoint/checkpoint.h

// Windows of normalised features as views. The frames of every clip are
// stored once, concatenated in `frames`, and window i is the T rows starting
// at row start[i]; windows overlap (a stride of T/4 puts each frame in about
// four), so storing each window would hold the data several times over. The
// trainer copies a batch's B windows into its own (B, T, D) buffer per step.
struct WindowSet {
  int T = 0, D = 0;
  std::vector<float> frames;          // (F, D) row-major, normalised features
  std::vector<std::int64_t> start;    // (N) first row of each window in `frames`
  std::vector<int> activity, emotion; // (N) labels of each window
  int count() const { return static_cast<int>(start.size()); }
  std::int64_t frame_count() const { return D > 0 ? static_cast<std::int64_t>(frames.size()) / D : 0; }
  // Window i's first float; T * D floats follow contiguously.
  const float* window(int i) const { return frames.data() + start[static_cast<std::size_t>(i)] * D; }
  // Appends a window whose T rows are already in `frames` at row `first`.
  void add_window(std::int64_t first, int activity_id, int emotion_id) {
    start.push_back(first);
    activity.push_back(activity_id);
    emotion.push_back(emotion_id);
  }
};

// How the learning rate moves over a run. `constant` is the reference
// model's (the spec's lr throughout). `cosine` warms up linearly from lr/10
// over the first `lr_warmup` of the run's steps, then follows a half cosine
// from lr down to lr * lr_floor at the last step: a high peak learns the
// motion's rhythm early, the decay settles the details, so a short run ends
// where a long constant one would.
enum class LrSchedule { constant, cosine };
const char* lr_schedule_name(LrSchedule);
// "constant" or "cosine"; throws saae::Error naming the known ones.
LrSchedule parse_lr_schedule(const std::string& name);

// The learning rate of step `step` (0-based) of a run of `total` steps.
// The adversarial learning-rate ratio of a step under a warm-up from `start`
// to `ratio` over `ramp_steps` steps (constant `ratio` when ramp_steps <= 0).
float adversarial_ratio_at(float start, float ratio, long ramp_steps, long step);
float scheduled_lr(LrSchedule schedule, float lr, long step, long total, float warmup, float floor);
// The peak learning rate of a run of `total_steps` steps when `lr` is the
// peak for runs of at most `full_steps`: lr * sqrt(full_steps / total_steps)
// for longer runs, lr itself for shorter ones or when full_steps <= 0.
float budget_lr(float lr, long full_steps, long total_steps);

// The steps over which a run's adversarial ratio grows: ramp_steps, or fewer
// for a run of `epochs` epochs of `steps_per_epoch` steps that its own
// epochs set (not lengthened to min_steps): at most ramp_epochs of them.
// 0 (a constant ratio) stays 0.
long adversarial_ramp_length(long ramp_steps, int ramp_epochs, int asked_epochs, int epochs, long steps_per_epoch);

// The training recipe that `saae train` and the studio's Training panel
// start from (both show it): the default network with batches of 32 windows,
// `epochs` passes over the training windows but at least `min_steps` steps,
// and a cosine schedule from a peak of `lr`. The demo corpus (10 steps an
// epoch) then trains for min_steps, a larger dataset such as Bandai's for
// its epochs. Measured on the demo (README, "Measured"): the reference
// recipe (lr 1e-3, constant, batches of 64) needed 1,500 steps, 6 minutes, to
// walk and run; this one walks, runs and shows the emotions in 640 steps of
// half the cost, 85 s on 2 threads.
//
// That peak suits a short run, not a long one: a longer run takes smaller
// steps, its peak falling as the square root of its length (`lr_full_steps`,
// budget_lr), as the step size of stochastic gradient descent does for a
// horizon of T steps. On Bandai dataset-2 (5,550 steps, so a peak of 1.7e-3)
// that took test reconstruction from 0.229 to 0.139 (the reference recipe:
// 0.128), Parzen from -5484 to -4431, jerk from 23,900 to 9,960 (real clips:
// 7,150) and the recognition of clips from z ~ p(z) from 90.6% to 92.4% of
// the real clips' (activity); the demo's 640 steps keep the full peak.
//
// The adversarial phases warm up as a VAE's KL term is annealed: their
// learning rate starts at the reference's 0.1 of the autoencoder's and grows
// linearly to 0.5 of it over the first 2,000 steps, so the autoencoder first
// learns to reconstruct and a long run then pushes each label's codes hard
// to the prior. A short run (the demo's 640 steps) stays near the reference,
// where a strong adversary from the start cost reconstruction and liveliness
// (demo test reconstruction 0.18 -> 0.25); on Bandai dataset-2 (5,550 steps)
// the warm-up lifts the recognition of clips from z ~ p(z) from 83% to 91%
// of the real clips' (activity; a constant 0.5 gave 90.5%, a 4,000-step
// warm-up 89.2%, and both reconstructed worse).
//
// A run whose epochs set its length reaches that 0.5 by its 18th epoch at
// the latest (adversarial_ramp_epochs): Bandai dataset-1 (174 clips, 36
// steps an epoch) runs 1,800 steps in all, so a 2,000-step warm-up never
// reached full strength there, and its clips from z ~ p(z) were recognised
// at 80.8% +- 1.8% of the real clips' (activity, three training seeds);
// warmed up by its 18th epoch (648 steps), 90.6% +- 2.7%, for 3% more test
// reconstruction error. On dataset-2 18 epochs are 1,998 steps, within two
// steps of the 2,000 measured above. A small corpus lengthened to min_steps
// (the demo: 10 steps an epoch, 64 epochs) keeps the 2,000 steps and so a
// weak adversary to its end: a 640-step warm-up cost it
// recognition (activity 0.911 against 0.941) and reconstruction (0.242
// against 0.177), a 180-step one more (activity 0.892).
struct TrainingDefaults {
  int epochs = 50;
  long min_steps = 640;
  float lr = 5e-3f;
  long lr_full_steps = 640;
  LrSchedule schedule = LrSchedule::cosine;
  int batch = 32;
  float adversarial_lr_start = 0.1f;
  float adversarial_lr_ratio = 0.5f;
  long adversarial_ramp_steps = 2000;
  int adversarial_ramp_epochs = 18;
  // A small corpus (small_corpus below) trains a network this wide for at
  // least this many steps, with the learning rate's peak kept for runs of
  // that length.
  int small_corpus_hidden = 128;
  long small_corpus_min_steps = 1920;
  // And with the amplitude and velocity terms in its reconstruction loss
  // (ModelConfig::amplitude_loss, velocity_loss). A few takes of each label
  // pair leave the squared error free to average a pair's quick cycles
  // away: the demo's waves stood at a third of the real motion, and 30 s
  // clips of 3 to 4 of its 36 pairs failed the README's check of motion and
  // acceleration. The amplitude term holds each feature's spread and speed
  // to the real window's, and the velocity term takes away the jitter the
  // amplitude term alone buys that speed with (at a period of 4 frames, the
  // decoder clock's fastest octave). On the demo, three training seeds: 30 s
  // pairs passing 33, 32, 33 -> 34, 33, 34 of 36, jerk 28,770 -> 29,924 (the
  // real clips' 31,231), recognition, reconstruction and Parzen within the
  // seeds' spread but emotion 0.734 -> 0.711. A large corpus keeps the
  // reference loss: on Bandai dataset-2 the pair cost reconstruction (0.131
  // -> 0.154) and recognised activity (0.920 -> 0.888) for its motion.
  float small_corpus_velocity_loss = 1;
  float small_corpus_amplitude_loss = 1;
};
inline constexpr TrainingDefaults kTrainingDefaults{};

// True when the default epochs over `windows` training windows, in batches
// of the default size, come to fewer than the default min_steps: a corpus
// whose run the step budget, not its data, sets (the demo corpus: 338
// windows, 550 steps). Such a run is better spent on a network half as wide
// for three times the steps, in about the same time: a step of the 128-wide
// GRUs takes half as long on one thread and a third on two, and at 640 steps
// of the 256-wide network two training seeds in three left some of the
// demo's walks and runs standing, the decoder's motion dying out within a
// window (README, Measured).
inline bool small_corpus(long windows) {
  const TrainingDefaults& d = kTrainingDefaults;
  const long per_epoch = (windows + d.batch - 1) / d.batch;
  return per_epoch * d.epochs < d.min_steps;
}
// The most training windows a small corpus has (384).
inline long small_corpus_max_windows() {
  const TrainingDefaults& d = kTrainingDefaults;
  return ((d.min_steps + d.epochs - 1) / d.epochs - 1) * d.batch;
}

// The default network width, step budget and reconstruction loss for
// `windows` training windows: small_corpus's, or `default_hidden` (the
// configuration's) with kTrainingDefaults' min_steps and lr_full_steps and
// the reference loss (no velocity or amplitude term).
struct DefaultRun {
  int hidden;
  long min_steps;
  long lr_full_steps;
  float velocity_loss;
  float amplitude_loss;
};
inline DefaultRun default_run(long windows, int default_hidden) {
  const TrainingDefaults& d = kTrainingDefaults;
  if (small_corpus(windows))
    return {d.small_corpus_hidden, d.small_corpus_min_steps, d.small_corpus_min_steps,
            d.small_corpus_velocity_loss, d.small_corpus_amplitude_loss};
  return {default_hidden, d.min_steps, d.lr_full_steps, 0.0f, 0.0f};
}

struct TrainerOptions {
  int epochs = 1;
  // At least this many steps: on a small dataset an epoch is a few steps, so
  // the run gets as many epochs as it takes to reach it (0: epochs alone).
  long min_steps = 0;
  std::uint64_t seed = 1;
  int threads = 0;            // Eigen/OpenMP threads; 0 = default_threads() (leaves a core for the UI)
  float lr = 1e-3f;           // autoencoder lr
  // When > 0, `lr` is the peak of runs of at most this many steps; a longer
  // run's peak is budget_lr(lr, lr_full_steps, its steps). 0: lr as given.
  long lr_full_steps = 0;
  float adversarial_lr_ratio = 0.1f;  // discriminator's and regulariser's lr over lr (the spec's 0.1)
  // With adversarial_ramp_steps > 0 the ratio starts at adversarial_lr_start
  // and reaches adversarial_lr_ratio linearly at that step (see
  // TrainingDefaults); 0 keeps it constant.
  float adversarial_lr_start = 0.1f;
  long adversarial_ramp_steps = 0;
  // When > 0, a run whose length its epochs set (not lengthened to
  // min_steps) ends the ramp after at most this many epochs' steps
  // (adversarial_ramp_length).
  int adversarial_ramp_epochs = 0;
  LrSchedule lr_schedule = LrSchedule::constant;
  float lr_warmup = 0.05f;    // cosine: fraction of the steps spent warming up
  float lr_floor = 0.05f;     // cosine: the last step's lr as a fraction of lr
  int snapshot_every = 10;    // steps between published snapshots
  // Niceness added to the trainer's thread (Linux; 0 leaves it alone). The
  // studio sets it so that its own threads (UI, software GL) always win a
  // core from the trainer: frames stay smooth, training takes what is left.
  int nice = 0;
  int save_every = 0;         // epochs between saves to save_path; 0 = only at the end
  std::string save_path;      // empty: never save (the caller saves result())
  // Checkpoints of the whole run (core/model/checkpoint/checkpoint.h), written
  // atomically to checkpoint_path between two steps: every
  // checkpoint_steps steps when that is > 0, else every checkpoint_seconds
  // of training when that is > 0, and whenever the run is stopped. A failed
  // write is reported and training goes on; the previous checkpoint stays.
  // The file is removed when the run finishes and its model is saved (or
  // there is no save_path): the model then holds everything. Empty: none.
  std::string checkpoint_path;
  double checkpoint_seconds = 0;
  long checkpoint_steps = 0;
  // The caller's options that make the run what it is (data, model, seed,
  // ...), kept in each checkpoint and compared when resuming.
  std::vector<std::pair<std::string, std::string>> run_identity;
  // Continue the run of this checkpoint instead of starting one: the model
  // given to the constructor only says its configuration. The constructor
  // throws saae::Error when the checkpoint's options, model or data differ
  // from this run's (check_checkpoint_matches).
  std::shared_ptr<const TrainerCheckpoint> resume;
  // windows_fingerprint of the training and validation windows, when the
  // caller has it already (hashing a large dataset's frames takes a good
  // part of a second, which a UI thread should not spend); 0: the
  // constructor computes it when checkpoints are kept or read.
  std::uint64_t data_fingerprint = 0;
  // Everything the model file needs besides weights and training summary
  // (normalisation, labels, skeleton, ...); `model` and `training` are ignored.
  ModelBundle file_template;
  // Test hook: called on each batch before the step, may modify x (B,T,D).
  std::function<void(long step, std::vector<float>& x)> batch_hook;
};

enum class TrainerState { idle, running, paused, finished, stopped, failed };
const char* trainer_state_name(TrainerState);

struct StepRecord {
  long step = 0;
  int epoch = 0;
  float L_rec = 0, L_D = 0, L_G = 0, disc_acc = 0;
};

struct EpochRecord {
  int epoch = 0;  // 1-based: the epoch just completed
  long step = 0;  // steps done at its end
  float L_rec = 0, L_D = 0, L_G = 0, disc_acc = 0;  // means over the epoch's steps
  float val_L_rec = -1;                               // -1 when there is no validation split
};

// Every step's and every epoch's losses. Snapshots copy it on each publish:
// the per-step series shares its full chunks between copies (see
// core/model/step_series.h), so a publish copies fewer than StepSeries::kChunk step
// records however long the run; the per-epoch list is small and copied whole.
struct LossHistory {
  StepSeries<StepRecord> steps;
  std::vector<EpochRecord> epochs;
};

struct TrainerSnapshot {
  TrainerState state = TrainerState::idle;
  long step = 0;
  int epoch = 0;              // epochs completed
  int epochs_total = 0;
  long steps_per_epoch = 0;
  double steps_per_second = 0;
  float lr = 0;               // current autoencoder learning rate
  long adversarial_ramp_steps = 0;  // the run's, adversarial_ramp_length
  int nan_recoveries = 0;
  int save_failures = 0;
  bool saved = false;         // the final model was written to save_path
  long checkpoint_step = -1;  // the step of the last checkpoint written (-1: none yet)
  int checkpoint_failures = 0;
  long resumed_from = -1;  // the checkpoint's step when the run was resumed (-1: it was not)
  LossHistory history;
  SaaeModel model;            // a copy of the weights at `step`
  std::string message;        // the latest event ("NaN at step 12: ...", "saved ...", errors)
  std::vector<std::string> events;  // every event in order
};

class Trainer {
 public:
  // Throws saae::Error if the data does not fit the model (T, D, labels).
  Trainer(SaaeModel model, WindowSet train, WindowSet val, TrainerOptions options);
  ~Trainer();  // stops and joins
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  void start();
  void pause();
  void resume();
  void stop();
  void set_lr(float lr);
  // Waits for the thread to end (after the last epoch or a stop).
  void join();

  std::shared_ptr<const TrainerSnapshot> latest() const;
  TrainerState state() const { return state_.load(); }
  long step() const { return step_.load(); }
  int epoch() const { return epoch_.load(); }
  double steps_per_second() const { return steps_per_second_.load(); }

  // The finished model file (weights, Gaussian, PCA, summary). Only valid
  // after join(); throws saae::Error before.
  ModelBundle result() const;

 private:
  enum class Command { pause, resume, stop, set_lr };
  struct Queued {
    Command command;
    float value = 0;
  };
  struct Run;  // the thread's own state (model, optimisers, buffers)

  void run();
  void publish(Run& r, TrainerState s, const std::string& message);
  void write_checkpoint(Run& r);
  bool drain_commands(Run& r);  // false when a stop was asked

  SaaeModel initial_model_;
  WindowSet train_, val_;
  TrainerOptions options_;

  std::thread thread_;
  mutable std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Queued> queue_;

  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const TrainerSnapshot> snapshot_;

  std::atomic<TrainerState> state_{TrainerState::idle};
  std::atomic<long> step_{0};
  std::atomic<int> epoch_{0};
  std::atomic<double> steps_per_second_{0};

  std::uint64_t data_fingerprint_ = 0;  // of train_ and val_, when checkpoints are kept or read
  ModelBundle result_;  // written by the thread before it ends, read after join
  bool have_result_ = false;
};

// One-hot conditions (B, A+E) of windows idx[0..B) into c; empty for a
// model without labels (C = 0).
void fill_conditions(const ModelConfig& cfg, const WindowSet& w, const int* idx, int B,
                     std::vector<float>& c);
// Windows idx[0..B) copied into x (B, T, D).
void fill_windows(const WindowSet& w, const int* idx, int B, std::vector<float>& x);
// The windows in order, in batches of at most B: for each batch of nb
// windows from `first` on, x (nb, T, D) and c (nb, C) are filled
// (fill_windows, fill_conditions) and fn(first, nb, x, c) is called.
template <class Fn>
void for_each_batch(const ModelConfig& cfg, const WindowSet& w, int B, Fn&& fn) {
  std::vector<float> x, c;
  std::vector<int> idx;
  B = std::max(1, B);
  for (int first = 0; first < w.count(); first += B) {
    const int nb = std::min(B, w.count() - first);
    idx.resize(static_cast<std::size_t>(nb));
    for (int b = 0; b < nb; ++b) idx[b] = first + b;
    fill_windows(w, idx.data(), nb, x);
    fill_conditions(cfg, w, idx.data(), nb, c);
    fn(first, nb, x, c);
  }
}
// Encodes windows in batches into codes (N, Z) row-major.
std::vector<float> encode_windows(const SaaeModel& model, const WindowSet& windows);
// Principal axes of codes (N, Z), N >= 1; all Z axes.
LatentPca fit_latent_pca(const float* codes, int N, int Z);
// The loss history as CSV (one row per step, epoch rows with val_L_rec).
std::string loss_history_csv(const LossHistory& history);

}  // namespace saae
