// app/studio/session/studio_session.h: the studio's work kept on disk while it runs,
// so that a crash, a power cut or a kill loses at most a second of edits and
// one checkpoint interval of training.
//
// The session lives in the `session` folder of the configuration folder:
//   session.json          what the studio held: the open data, the labels,
//                         code and sliders, the sequence, the Export and
//                         Training settings (settings.json's text), the loss
//                         curves, the model's steps and whether it was saved
//   model-N.safetensors   the model the view held (a model file), when there
//                         was one; session.json names the one it goes with
//   training.ckpt         the checkpoint of a training run under way
//                         (core/model/checkpoint/checkpoint.h), written by the trainer
// session.json is the commit point: a model file is written first under a
// new name, then session.json naming it (atomically), then older model
// files are removed; so whatever moment the process dies at, the folder
// holds a consistent session. The writes happen on a thread of their own
// (SessionWriter): the UI hands over the newest state and never waits.
//
// A studio that ends normally removes the session, unless something would
// be lost without it (a model not saved to a file, a run to resume): the
// next launch then restores it, as it does after a crash, and says so.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/studio/studio_settings.h"
#include "core/model/model_file.h"
#include "ui/studio_state.h"

namespace saae::app {

struct SessionRecord {
  std::string saved_at;        // the local time it was written, "14:02"
  std::string data;            // the dataset that was open
  StudioSettings settings;     // labels and code (settings.last), sequence, UI (export, training)
  bool has_model = false;      // model-N.safetensors holds the model the view had
  std::string model_path;      // that file (read_session fills it in)
  bool model_unsaved = false;  // ... never saved to a file (else settings.last.model names it)
  std::string model_kind;      // "csaae", ...
  std::string model_source;    // how the caption named it
  long model_steps = 0;        // the steps it was trained
  bool training = false;       // a run was under way, and training.ckpt continues it
  std::vector<ui::LossSeries> train_curves, val_curves;
};

// The session folder of a configuration folder.
std::string session_dir(const std::string& config);
// Where the studio's trainer keeps its checkpoint.
std::string session_checkpoint_path(const std::string& config);

// The session the last run left in `config`, if any. A damaged one gives
// nothing and a message naming its file in `warning`.
std::optional<SessionRecord> read_session(const std::string& config, std::string& warning);
// "Recovered the session of 14:02: a csaae trained 1,320 steps, not saved
// to a file; its training can go on".
std::string recovery_message(const SessionRecord& record);

// Writes session records on a thread of its own.
class SessionWriter {
 public:
  explicit SessionWriter(std::string config);
  ~SessionWriter();  // writes what is pending, then ends its thread
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  // Hands over the newest record and returns at once; a record not yet
  // written is replaced. `model`, when given, is written with it; else the
  // record goes with the model file already on disk.
  void post(SessionRecord record, std::shared_ptr<const ModelBundle> model);
  // Waits until everything posted is on disk (or failed).
  void flush();
  // Removes the session from disk, after what is pending.
  void discard();
  // The last write's error ("" after a success): the file and the reason.
  std::string error() const;
  // Records written so far.
  long written() const;

 private:
  void run();
  struct Job {
    SessionRecord record;
    std::shared_ptr<const ModelBundle> model;
  };
  std::string config_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<Job> pending_;
  bool discard_ = false, busy_ = false, quit_ = false;
  std::string error_;
  long written_ = 0;
  int model_number_ = 0;    // the newest model-N written
  std::string model_name_;  // the model file the next record without a model goes with
  std::thread thread_;
};

}  // namespace saae::app
