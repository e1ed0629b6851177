// core/model/checkpoint/checkpoint.h: the whole state of a training run, so that a run
// killed part-way continues where it stood and ends at the very model an
// unbroken run would have made.
//
// A checkpoint is taken between two steps, after a step that was kept (a
// discarded, non-finite step never reaches one): the weights, the three
// Adams' moments and step counts, the learning rate and the schedule's peak
// (which set_lr and the halvings of non-finite steps move), the position in
// the epoch under way with that epoch's batch order, the partial sums of
// its losses, both random streams (batch order and prior samples), the loss
// history and the events. What the run was made of is kept beside it (the
// caller's options, the model's configuration, a fingerprint of the
// training and validation windows), so that resuming with other options,
// another model or other data is refused with a message saying what differs.
//
// The file is safetensors (core/base/safetensors.h) with its checksum, so a
// damaged or truncated checkpoint is refused with a message naming it; it is
// written atomically, so a crash while it is written leaves the previous one.
//   tensors  model.enc, model.dec, model.disc        the flat weights
//            adam.{ae,d,g}.{m,v}                      the moments
//            order (N)                                the epoch's batch order
//            history.steps (S, 6)   step, epoch, L_rec, L_D, L_G, disc_acc
//            history.epochs (P, 7)  epoch, step, L_rec, L_D, L_G, disc_acc, val_L_rec
//   metadata format = "saae-checkpoint", format_version, identity (JSON list
//            of [option, value]), model_config, data_fingerprint, state (JSON:
//            counters, learning rates, sums, random streams, Adam's scalars,
//            events).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/model/saae_model.h"
#include "core/model/trainer.h"

namespace saae {

inline constexpr int kCheckpointVersion = 1;

// An option of the run as the user gave it ("--seed", "3"), compared on resume.
using RunOption = std::pair<std::string, std::string>;

struct TrainerCheckpoint {
  // What the run is made of.
  std::vector<RunOption> identity;
  std::string model_config;            // model_config_json of the model's configuration
  std::uint64_t data_fingerprint = 0;  // windows_fingerprint of its data
  // Where it stands: before the batch at `position` of epoch `epoch`
  // (0-based; epochs before it are complete), `step` kept steps so far.
  long step = 0;
  int epoch = 0;
  long position = 0;
  std::vector<int> order;                                 // that epoch's batch order, already drawn
  double sum_rec = 0, sum_d = 0, sum_g = 0, sum_acc = 0;  // over its kept steps so far
  int counted = 0;
  std::string batch_rng, prior_rng;  // the generators' states as operator<< writes them
  float lr = 0, base_lr = 0;
  int nan_recoveries = 0, save_failures = 0;
  double seconds = 0;  // training time so far, summed over the run's sessions
  std::vector<std::string> events;
  LossHistory history;
  SaaeModel model;
  Optimizers opt;
};

// MODEL.ckpt beside MODEL.safetensors (MODEL.ckpt beside any other name too).
std::string checkpoint_path_for(const std::string& model_path);

// A fingerprint (FNV-1a 64) of the training and validation windows: their
// sizes, frames, starts and labels. Other data, another split or another
// window length give another fingerprint.
std::uint64_t windows_fingerprint(const WindowSet& train, const WindowSet& val);

std::string checkpoint_bytes(const TrainerCheckpoint& checkpoint);
// Written through write_file_atomic: throws saae::Error naming the path.
void save_checkpoint(const std::string& path, const TrainerCheckpoint& checkpoint);
// Parse and validate (checksum, format, every size against the model's
// configuration, the random streams); throws saae::Error naming `name`.
TrainerCheckpoint parse_checkpoint(std::string_view bytes, const std::string& name);
TrainerCheckpoint load_checkpoint(const std::string& path);

// Throws saae::Error naming the checkpoint `name` and every option, the
// model's configuration or the data, that differs from this run's. Options
// present on one side only count as differing.
void check_checkpoint_matches(const TrainerCheckpoint& checkpoint,
                              const std::vector<RunOption>& identity,
                              const std::string& model_config, std::uint64_t data_fingerprint,
                              const std::string& name);

}  // namespace saae
