// app/studio/studio_settings.h: what the studio remembers between runs.
//
// The settings file is settings.json in the studio's configuration folder,
// beside ImGui's imgui.ini (window layout). The folder is, in order: the
// --config-dir flag, $SAAE_STUDIO_CONFIG_DIR (tests point it at a scratch
// folder), $XDG_CONFIG_HOME/saae-studio, ~/.config/saae-studio. A missing
// file gives the defaults; a damaged one is reported and ignored, never fatal,
// so a bad settings file cannot keep the studio from starting.
#pragma once

#include <string>
#include <vector>

#include "ui/studio_state.h"

namespace saae::app {

// What played from a model at the end of the last session, so that the
// next one opens on it: the model file and the labels and code it showed.
struct LastGenerated {
  std::string model;  // the model file last loaded or saved; empty: none
  int activity = 0, emotion_a = 0, emotion_b = 0;
  float mix = 0;
  std::vector<float> z;
  std::string origin;
};

struct StudioSettings {
  std::vector<std::string> recent;  // dataset folders (and "demo"), most recent first
  std::string last_data;            // opened at start when no --data is given
  LastGenerated last;               // opened at start when no --model is given
  // The timeline's sequence (its labels are indices into the model's).
  std::vector<ui::SegmentView> sequence;
  float transition_s = 0.5f;
  std::vector<std::string> character_recent;  // character files, most recent first
  std::string character;                      // the character of the last session; empty: none
  ui::UiState ui;                   // the persistent part: paths, hyperparameters, toggles, camera
};

// What the Training panel starts from: the training defaults of `saae train`
// (kTrainingDefaults, core/model/trainer.h) and its default network.
ui::TrainSettings default_train_settings();

// The configuration folder for a --config-dir value (empty: the environment's).
std::string config_dir(const std::string& flag);

// Reads settings.json from `dir`; returns the defaults if absent. A damaged
// file yields the defaults and a message in `warning`.
StudioSettings load_settings(const std::string& dir, std::string& warning);
// Writes settings.json atomically, creating the folder. Throws saae::Error.
void save_settings(const std::string& dir, const StudioSettings& settings);
// settings.json's text and back (the session file holds the same,
// app/studio/studio_session.h). Damaged text yields the defaults and a
// message naming `name` in `warning`.
std::string settings_text(const StudioSettings& settings);
StudioSettings parse_settings(const std::string& text, const std::string& name,
                              std::string& warning);

// Puts `path` first in `recent`, without duplicates, at most 8 entries.
void remember_recent(std::vector<std::string>& recent, const std::string& path);

}  // namespace saae::app
