// saae train: trains a model on a dataset folder or the demo corpus in the
// background trainer, shows progress on stderr, and writes the model file
// and its loss history (MODEL.csv) beside it.
//
// Ctrl-C (SIGINT) or SIGTERM during training stops after the current step
// and saves what the model has learned, atomically, then exits 0 like a
// finished run (the summary says it was stopped early). A second signal
// exits at once with code 130; the atomic write leaves the previous model
// file, if any, intact.
//
// The run's whole state is checkpointed to MODEL.ckpt (core/model/checkpoint/checkpoint.h)
// every --checkpoint-every and when it is stopped; --resume continues from
// there to the very model the unbroken run would have made. A finished run
// whose model was saved removes its checkpoint.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "app/cli/cli_parse.h"
#include "app/cli/commands.h"
#include "app/cli/model_args.h"
#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/data/dataset.h"
#include "core/model/checkpoint/checkpoint.h"
#include "core/model/trainer.h"
#include "core/model/training_data.h"

namespace saae::app {

namespace {

// The number of stop signals received. A signal handler can only touch
// lock-free atomics, and it cannot be handed a context object, so this is
// the one process-wide variable of the command: the handler counts, and the
// main thread's wait loop reads the count and stops the trainer.
std::atomic<int> g_stop_signals{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int) {
  // The second signal: leave now. _exit is async-signal-safe; a model file
  // being written is a temporary that never replaced the previous one.
  if (g_stop_signals.fetch_add(1) >= 1) _exit(130);
}

// Installs the handler for the life of the object and restores the previous
// dispositions after, so that later commands in the process behave as usual.
struct StopSignals {
  struct sigaction old_int {}, old_term {};
  StopSignals() {
    g_stop_signals = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
};

std::string clock_text(double seconds) {
  if (!(seconds >= 0) || seconds > 1e7) return "--:--";
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

// On a terminal, one line redrawn in place for the epoch under way; in a log
// (not a terminal), one line per completed epoch.
void print_progress(const TrainerSnapshot& s, bool tty) {
  const long total = s.steps_per_epoch * s.epochs_total;
  const StepRecord last = s.history.steps.empty() ? StepRecord{} : s.history.steps.back();
  const double eta = s.steps_per_second > 0 ? (total - s.step) / s.steps_per_second : -1;
  char line[256];
  std::snprintf(line, sizeof line,
                "epoch %d/%d  step %ld/%ld  L_rec %.4f  L_D %.4f  L_G %.4f  acc %.2f  %.1f steps/s  ETA %s",
                tty ? std::min(s.epoch + 1, s.epochs_total) : s.epoch, s.epochs_total, s.step, total, last.L_rec,
                last.L_D, last.L_G, last.disc_acc, s.steps_per_second, clock_text(eta).c_str());
  if (tty) std::fprintf(stderr, "\r%s\033[K", line);
  else std::fprintf(stderr, "%s\n", line);
}

// How often to checkpoint: "60s", "2min", "200steps", or a bare number of
// seconds; "0" never (but on a stop).
struct CheckpointEvery {
  double seconds = 0;
  long steps = 0;
};

CheckpointEvery parse_checkpoint_every(const std::string& text) {
  std::size_t used = 0;
  double n = 0;
  try {
    n = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const std::string unit = text.substr(used);
  CheckpointEvery e;
  const bool ok = used > 0 && std::isfinite(n) && n >= 0;
  if (ok && (unit.empty() || unit == "s"))
    e.seconds = n;
  else if (ok && unit == "min")
    e.seconds = 60 * n;
  else if (ok && (unit == "steps" || unit == "step") && n == std::floor(n) && n < 1e12)
    e.steps = static_cast<long>(n);
  else
    throw Error("--checkpoint-every " + text +
                ": give seconds (60, 60s), minutes (2min) or steps (200steps)");
  return e;
}

// Seven digits: a float option as the user gave it.
std::string number_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.7g", v);
  return buf;
}

}  // namespace

int cmd_train(int argc, char** argv) {
  CLI::App cli{"Train a model on labelled mocap (a dataset folder, or \"demo\" for the built-in "
               "corpus). Writes MODEL.safetensors and its loss history MODEL.csv."};
  cli.name("saae train");
  std::string data, kind_name = "saae", out, config = "default", prior = "gaussian";
  int epochs = kTrainingDefaults.epochs, threads = 0, save_every = 0;
  long min_steps = kTrainingDefaults.min_steps;
  std::string schedule = lr_schedule_name(kTrainingDefaults.schedule);
  std::uint64_t seed = 1;
  float lr = kTrainingDefaults.lr, fps = 0;
  cli.add_option("--data", data, "Dataset folder, or demo")->required();
  cli.add_option("--model", kind_name, "seq2seq, saae or csaae")
      ->check(CLI::IsMember({"seq2seq", "saae", "csaae"}));
  cli.add_option("--out,-o", out, "Model file to write (MODEL.safetensors)")->required();
  int batch = 0, hidden = 0, latent = 0;
  cli.add_option("--batch", batch,
                 "Windows per step (default: " + std::to_string(kTrainingDefaults.batch) +
                     " with --config default, else the configuration's own)")
      ->check(CLI::Range(1, 4096));
  cli.add_option("--hidden", hidden,
                 "GRU width H, instead of the configuration's (--config default: " +
                     std::to_string(kTrainingDefaults.small_corpus_hidden) +
                     " on a small corpus, one of at most " +
                     std::to_string(small_corpus_max_windows()) + " training windows)")
      ->check(CLI::Range(2, 4096));
  cli.add_option("--latent", latent, "Latent size Z, instead of the configuration's")->check(CLI::Range(1, 1024));
  cli.add_option("--config", config, "Network sizes: default (B 64, T 64, H 256, Z 32), small (H 128) or tiny")
      ->check(CLI::IsMember({"default", "small", "tiny", "bench"}));
  cli.add_option("--epochs", epochs, "Passes over the training windows (at least --min-steps steps)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  auto* min_steps_opt = cli.add_option(
      "--min-steps", min_steps,
      "Train at least this many steps, with as many epochs as that takes (0: --epochs "
      "alone; --config default on a small corpus, see --hidden: " +
          std::to_string(kTrainingDefaults.small_corpus_min_steps) + ")");
  min_steps_opt->check(CLI::NonNegativeNumber)->capture_default_str();
  cli.add_option("--schedule", schedule,
                 "Learning rate over the run: cosine (warm-up, then a cosine decay from --lr) or constant "
                 "(the reference model's)")
      ->check(CLI::IsMember({"cosine", "constant"}))
      ->capture_default_str();
  cli.add_option("--threads", threads, "Compute threads (0: all cores but one)")->check(CLI::NonNegativeNumber);
  cli.add_option("--seed", seed, "Seed of the split, initial weights, batch order and prior samples");
  // Training seeds compared on one test split (the split `saae eval --seed`
  // makes) need the split's seed apart from the training's.
  std::uint64_t split_seed = 0;
  auto* split_opt = cli.add_option("--split-seed", split_seed,
                                   "Seed of the train/validation/test split alone (default: --seed), so that "
                                   "several training seeds can be scored on the same test clips");
  std::string split_by = "clip";
  cli.add_option("--split-by", split_by, split_by_help())
      ->check(CLI::IsMember({"clip", "take"}))
      ->capture_default_str();
  cli.add_option("--save-every", save_every, "Also save every N epochs (0: only at the end)")
      ->check(CLI::NonNegativeNumber);
  cli.add_option("--lr", lr,
                 "Autoencoder learning rate, the schedule's peak for a run of at most --lr-full-steps steps "
                 "(the adversarial ones follow it, see --adversarial-lr-ratio)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  long lr_full_steps = kTrainingDefaults.lr_full_steps;
  auto* lr_full_opt =
      cli.add_option("--lr-full-steps", lr_full_steps,
                     "A longer run peaks at --lr x sqrt(this / its steps), smaller steps for "
                     "a longer run (0: --lr whatever the length; --config default on a small "
                     "corpus: its --min-steps)");
  lr_full_opt->check(CLI::NonNegativeNumber)->capture_default_str();
  cli.add_option("--prior", prior, "Latent prior: gaussian or mixture (one mode per label pair)")
      ->check(CLI::IsMember({"gaussian", "mixture"}));
  cli.add_option("--fps", fps, "Resample clips to this frame rate (0: keep)")->check(CLI::NonNegativeNumber);
  std::string disc_labels;
  float adv_ratio = kTrainingDefaults.adversarial_lr_ratio;
  long adv_ramp = kTrainingDefaults.adversarial_ramp_steps;
  int adv_ramp_epochs = kTrainingDefaults.adversarial_ramp_epochs;
  cli.add_option("--adversarial-lr-ratio", adv_ratio,
                 "Learning rate of the discriminator and the regulariser over --lr, reached after "
                 "--adversarial-ramp steps (the reference model's: 0.1 with --adversarial-ramp 0)")
      ->check(CLI::Range(1e-4, 10.0))
      ->capture_default_str();
  CLI::Option* ramp_opt =
      cli.add_option("--adversarial-ramp", adv_ramp,
                     "Steps over which that ratio grows linearly from 0.1 (0: constant from the start); given, "
                     "it is the ramp whatever the run's length")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
  cli.add_option("--adversarial-ramp-epochs", adv_ramp_epochs,
                 "A run whose length its --epochs set ends the ramp by this epoch at the latest; a run lengthened "
                 "to --min-steps (a small corpus) keeps --adversarial-ramp (0: --adversarial-ramp alone)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cli.add_option("--disc-labels", disc_labels,
                 "csaae: the discriminator judges each code with its labels, so that z carries no label "
                 "(on by default with --config default or small; off is the reference model)")
      ->check(CLI::IsMember({"on", "off"}));
  std::string reverse_encoder;
  int decoder_clock = -1;
  cli.add_option(
         "--reverse-encoder", reverse_encoder,
         "The encoder reads each window last frame first, so that z holds best the frames "
         "the decoder starts from (replaces the default's --bidirectional-encoder; off is the "
         "reference model)")
      ->check(CLI::IsMember({"on", "off"}));
  cli.add_option("--decoder-clock", decoder_clock,
                 "Octaves of the clock the decoder reads beside [z ; c] at every step, sines of "
                 "periods 4, 8, 16, ... frames, for quick cycles such as a wave (default: " +
                     std::to_string(default_decoder_clock) +
                     " for a csaae with --config default or small; 0 is the reference decoder)")
      ->check(CLI::Range(0, max_decoder_clock));
  std::string bidirectional_encoder;
  cli.add_option(
         "--bidirectional-encoder", bidirectional_encoder,
         "The encoder reads each window both ways, two GRUs whose last states z is made of, so "
         "that z holds the frames the decoder starts from and those it ends on (on by default for "
         "a csaae with --config default or small; off is the reference model)")
      ->check(CLI::IsMember({"on", "off"}));
  float velocity_loss = -1;
  cli.add_option("--velocity-loss", velocity_loss,
                 "Weight of a velocity term in the reconstruction loss, the squared error of the "
                 "frame-to-frame steps: quick cycles such as a wave's forearm move instead of "
                 "standing at their mean, at some cost in reconstruction and recognition (README; "
                 "default: 1 with --config default on a small corpus (see --hidden), beside "
                 "--amplitude-loss 1; else 0, the reference loss)")
      ->check(CLI::Range(0.0, static_cast<double>(max_velocity_loss)));
  float amplitude_loss = -1;
  cli.add_option(
         "--amplitude-loss", amplitude_loss,
         "Weight of an amplitude term in the reconstruction loss: each feature's spread and "
         "speed over the window against the real window's, blind to phase, so that a wave or "
         "a tremor keeps its size instead of averaging out; with --velocity-loss 1 about as smooth "
         "as without either term (README; default: 1 with --config default on a small corpus "
         "(see --hidden); else 0, the reference loss)")
      ->check(CLI::Range(0.0, static_cast<double>(max_amplitude_loss)));
  std::string checkpoint_every = "60s";
  bool resume = false;
  cli.add_option(
         "--checkpoint-every", checkpoint_every,
         "Checkpoint the whole run (weights, optimiser, schedule, random streams, losses) to "
         "MODEL.ckpt this often: seconds of training (60, 60s, 2min) or steps (200steps); 0: only "
         "when stopped. A finished, saved run removes it")
      ->capture_default_str();
  cli.add_flag(
      "--resume", resume,
      "Continue the run of MODEL.ckpt (give the same options and --out): it ends at the very "
      "model the run would have made unbroken; a checkpoint of other options, data or model is "
      "refused, saying what differs");
  if (const int rc = parse_or_exit(cli, argc, argv); rc >= 0) return rc;

  try {
    const CheckpointEvery every = parse_checkpoint_every(checkpoint_every);
    const std::string checkpoint = checkpoint_path_for(out);
    std::shared_ptr<TrainerCheckpoint> resume_from;
    if (resume) {
      std::error_code ec;
      if (!std::filesystem::exists(checkpoint, ec))
        throw Error(
            "--resume: there is no checkpoint " + checkpoint +
            " to resume from (a finished run leaves none); train without --resume to start again");
      resume_from = std::make_shared<TrainerCheckpoint>(load_checkpoint(checkpoint));
    }
    DatasetOptions dopt;
    dopt.fps = fps;
    dopt.threads = threads;
    const Dataset dataset = load_dataset_or_demo(data, dopt);
    const ModelKind kind = parse_model_kind(kind_name);
    ModelConfig cfg = model_preset(config, kind, dataset.dim(),
                                   static_cast<int>(dataset.activities.size()),
                                   static_cast<int>(dataset.emotions.size()));
    if (batch > 0) cfg.B = batch;
    else if (config == "default") cfg.B = kTrainingDefaults.batch;
    if (hidden > 0) cfg.H = hidden;
    if (latent > 0) cfg.Z = latent;
    if (!disc_labels.empty()) {
      if (kind != ModelKind::csaae) throw Error("--disc-labels needs a conditional model (--model csaae)");
      cfg.disc_labels = disc_labels == "on";
    }
    // One encoder replaces the other: --reverse-encoder on alone turns the
    // default's bidirectional encoder off, and --bidirectional-encoder on
    // alone a reversed one.
    if (!reverse_encoder.empty()) {
      cfg.reverse_encoder = reverse_encoder == "on";
      if (cfg.reverse_encoder && bidirectional_encoder.empty()) cfg.bidirectional_encoder = false;
    }
    if (!bidirectional_encoder.empty()) {
      cfg.bidirectional_encoder = bidirectional_encoder == "on";
      if (cfg.bidirectional_encoder && reverse_encoder.empty()) cfg.reverse_encoder = false;
    }
    if (decoder_clock >= 0) cfg.decoder_clock = decoder_clock;
    if (velocity_loss >= 0) cfg.velocity_loss = velocity_loss;
    if (amplitude_loss >= 0) cfg.amplitude_loss = amplitude_loss;
    cfg.prior = prior == "mixture" ? PriorKind::mixture : PriorKind::gaussian;
    if (kind == ModelKind::seq2seq && cfg.prior == PriorKind::mixture)
      throw Error("--prior mixture needs an adversarial model (saae or csaae)");
    const int stride = std::max(1, cfg.T / 4);
    const std::uint64_t the_split_seed = split_opt->count() ? split_seed : seed;
    const SplitBy by = parse_split_by(split_by);
    TrainingData td = make_training_data(dataset, cfg.T, stride, the_split_seed, by);
    // The default network is sized to the data: what is not given comes
    // from default_run (core/model/trainer.h).
    if (config == "default") {
      const DefaultRun run = default_run(td.train.count(), cfg.H);
      if (hidden <= 0) cfg.H = run.hidden;
      if (min_steps_opt->count() == 0) min_steps = run.min_steps;
      if (lr_full_opt->count() == 0) lr_full_steps = run.lr_full_steps;
      if (velocity_loss < 0) cfg.velocity_loss = run.velocity_loss;
      if (amplitude_loss < 0) cfg.amplitude_loss = run.amplitude_loss;
    }
    std::fprintf(
        stderr,
        "saae train: %s: %zu clips (%zu train, %zu val, split by %s), %d training windows of %d "
        "frames, D = %d, %zu activities, %zu emotions; model %s (%s, H %d, velocity term %g, amplitude "
        "term %g)\n",
        dataset.source.c_str(), dataset.clips.size(), td.split.train.size(), td.split.val.size(),
        split_by.c_str(), td.train.count(), cfg.T, cfg.D, dataset.activities.size(),
        dataset.emotions.size(), kind_name.c_str(), config.c_str(), cfg.H,
        static_cast<double>(cfg.velocity_loss), static_cast<double>(cfg.amplitude_loss));

    TrainerOptions opt;
    opt.epochs = epochs;
    opt.min_steps = min_steps;
    opt.lr_schedule = parse_lr_schedule(schedule);
    opt.seed = seed;
    opt.threads = threads;
    opt.lr = lr;
    opt.lr_full_steps = lr_full_steps;
    opt.adversarial_lr_ratio = adv_ratio;
    opt.adversarial_lr_start = std::min(kTrainingDefaults.adversarial_lr_start, adv_ratio);
    opt.adversarial_ramp_steps = adv_ramp;
    // Steps given are the ramp; only the default shortens with the epochs.
    opt.adversarial_ramp_epochs = ramp_opt->count() > 0 ? 0 : adv_ramp_epochs;
    opt.save_every = save_every;
    opt.save_path = out;
    opt.snapshot_every = 5;
    opt.file_template = model_file_template(dataset, td.stats);
    opt.file_template.training_data =
        training_data_record(dataset, td.split, by, the_split_seed, stride, fps);
    opt.checkpoint_path = checkpoint;
    opt.checkpoint_seconds = every.seconds;
    opt.checkpoint_steps = every.steps;
    // What makes the run what it is, as the effective values of its
    // options: a resumed run must have every one the same. The model's own
    // options (--hidden, --batch, --decoder-clock, ...) are compared through
    // its configuration, the data's contents through their fingerprint.
    std::string data_id = data;
    if (data != "demo") {
      std::error_code ec;
      const auto canonical = std::filesystem::weakly_canonical(data, ec);
      if (!ec) data_id = canonical.string();
    }
    opt.run_identity = {{"--data", data_id},
                        {"--model", kind_name},
                        {"--config", config},
                        {"--prior", prior},
                        {"--fps", number_text(fps)},
                        {"--seed", std::to_string(seed)},
                        {"--split-seed", std::to_string(split_opt->count() ? split_seed : seed)},
                        {"--split-by", split_by},
                        {"--epochs", std::to_string(epochs)},
                        {"--min-steps", std::to_string(min_steps)},
                        {"--schedule", schedule},
                        {"--lr", number_text(lr)},
                        {"--lr-full-steps", std::to_string(lr_full_steps)},
                        {"--adversarial-lr-ratio", number_text(adv_ratio)},
                        {"--adversarial-ramp", std::to_string(adv_ramp)},
                        {"--adversarial-ramp-epochs", std::to_string(opt.adversarial_ramp_epochs)}};
    opt.resume = resume_from;
    // Moved, not copied: the windows' frames are the largest thing in memory.
    Trainer trainer(make_model(cfg, seed), std::move(td.train), std::move(td.val), opt);
    {
      const auto first = trainer.latest();
      std::fprintf(stderr, "saae train: %d epochs, peak learning rate %.3g (%s), adversarial ramp %ld steps\n",
                   first->epochs_total, first->lr, first->lr < lr ? "--lr for a longer run, see --lr-full-steps" : "--lr",
                   first->adversarial_ramp_steps);
    }
    const StopSignals signals;
    trainer.start();
    bool interrupted = false;
    const bool tty = ::isatty(2) != 0;
    int printed_epoch = 0;
    auto last_print = std::chrono::steady_clock::now();
    // A resumed run's earlier events were printed by the run that had them.
    std::size_t events_seen = resume_from ? resume_from->events.size() : 0;
    for (;;) {
      const TrainerState st = trainer.state();
      const bool done = st == TrainerState::finished || st == TrainerState::stopped ||
                        st == TrainerState::failed;
      const auto snap = trainer.latest();
      for (; events_seen < snap->events.size(); ++events_seen)
        std::fprintf(stderr, "%ssaae train: %s\n", tty ? "\n" : "", snap->events[events_seen].c_str());
      const auto now = std::chrono::steady_clock::now();
      if (tty ? now - last_print > std::chrono::milliseconds(200)
              : snap->epoch != printed_epoch && snap->epoch > 0) {
        print_progress(*snap, tty);
        printed_epoch = snap->epoch;
        last_print = now;
      }
      if (done) break;
      if (!interrupted && g_stop_signals.load() > 0) {
        interrupted = true;
        trainer.stop();
        std::fprintf(stderr,
                     "%ssaae train: interrupted: stopping after the current step and saving the model "
                     "(signal again to quit without saving)\n",
                     tty ? "\n" : "");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    trainer.join();
    const auto snap = trainer.latest();
    for (; events_seen < snap->events.size(); ++events_seen)
      std::fprintf(stderr, "saae train: %s\n", snap->events[events_seen].c_str());
    if (tty) std::fprintf(stderr, "\n");
    if (snap->state == TrainerState::stopped && snap->checkpoint_step >= 0)
      std::fprintf(
          stderr,
          "saae train: checkpoint of step %ld in %s: the same command with --resume continues it\n",
          snap->checkpoint_step, checkpoint.c_str());
    if (snap->state == TrainerState::failed) return 1;
    const std::string csv = csv_path_for(out);
    bool csv_written = true;
    try {
      write_file_atomic(csv, loss_history_csv(snap->history));
    } catch (const Error& e) {
      // Said, and the model's fate is still reported below.
      std::fprintf(stderr, "saae train: error: the loss history was not saved: %s\n", e.what());
      csv_written = false;
    }
    if (!snap->saved) {
      std::fprintf(stderr, "saae train: error: the model was not saved to %s\n", out.c_str());
      return 1;
    }
    if (!csv_written) return 1;
    const EpochRecord last = snap->history.epochs.empty() ? EpochRecord{} : snap->history.epochs.back();
    std::fprintf(stderr, "saae train: wrote %s and %s (%ld steps%s, L_rec %.4f, val L_rec %.4f)\n",
                 out.c_str(), csv.c_str(), snap->step,
                 snap->state == TrainerState::stopped ? ", stopped early by a signal" : "", last.L_rec,
                 last.val_L_rec);
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "saae train: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace saae::app
