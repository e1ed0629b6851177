// The Training panel: model kind and key hyperparameters, Start / Pause /
// Resume / Stop, progress with epoch, steps/s and ETA, live loss curves from
// the trainer's newest snapshot, and saving / loading model files.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/model/saae_model.h"
#include "ui/panels.h"
#include "ui/panels/flow.h"
#include "ui/panels/loss_plot.h"
#include "ui/ui_scale.h"

namespace saae::ui {

namespace {

// A loss term's weight, w wide, with what it does on hover.
void loss_weight_field(const char* label, float& weight, float w, const char* tooltip) {
  ImGui::SetNextItemWidth(w);
  ImGui::InputFloat(label, &weight, 0, 0, "%.1f");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", tooltip);
}

void format_duration(double seconds, char* buf, std::size_t n) {
  if (!std::isfinite(seconds) || seconds < 0) {
    std::snprintf(buf, n, "--");
    return;
  }
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600)
    std::snprintf(buf, n, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, n, "%ld:%02ld", s / 60, s % 60);
}

void settings_editor(UiState& ui, bool editable) {
  TrainSettings& t = ui.train;
  ImGui::BeginDisabled(!editable);
  int kind = static_cast<int>(t.kind);
  ImGui::SetNextItemWidth(px(170));
  if (ImGui::Combo("model", &kind, "Seq2Seq\0SAAE\0Conditional SAAE\0"))
    t.kind = static_cast<ModelKind>(kind);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Conditional SAAE is fed the activity and emotion labels, so you can pick them when "
        "generating.");
  const float w = px(90);
  ImGui::SetNextItemWidth(w);
  ImGui::InputInt("epochs", &t.epochs, 0);
  flow(labelled_width(w, "min steps"));
  ImGui::SetNextItemWidth(w);
  ImGui::InputInt("min steps", &t.min_steps, 0);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Train at least this many steps: a small dataset gets as many epochs as that takes.");
  ImGui::SetNextItemWidth(w);
  ImGui::InputInt("batch", &t.batch, 0);
  ImGui::SetNextItemWidth(w);
  ImGui::InputInt("window", &t.window, 0);
  flow(labelled_width(w, "hidden"));
  ImGui::SetNextItemWidth(w);
  ImGui::InputInt("hidden", &t.hidden, 0);
  ImGui::SetNextItemWidth(w);
  ImGui::InputInt("latent", &t.latent, 0);
  flow(labelled_width(w, "lr"));
  ImGui::SetNextItemWidth(w);
  ImGui::InputFloat("lr", &t.lr, 0, 0, "%.1e");
  flow(checkbox_width("cosine"));
  ImGui::Checkbox("cosine", &t.cosine);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Warm up, then decay the learning rate from lr along a cosine (off: constant lr).");
  ImGui::SetNextItemWidth(w);
  ImGui::InputScalar("seed", ImGuiDataType_U64, &t.seed);
  flow(labelled_width(w, "velocity"));
  loss_weight_field(
      "velocity", t.velocity_loss, w,
      "Weight of the frame-to-frame steps' error in the reconstruction loss (saae train "
      "--velocity-loss).\n"
      "1 beside amplitude 1 takes away the jitter the amplitude term alone adds;\n"
      "the default: 1 on a small corpus (as the demo), else 0 (off).");
  loss_weight_field(
      "amplitude", t.amplitude_loss, w,
      "Weight of the amplitude term in the reconstruction loss (saae train --amplitude-loss):\n"
      "each feature's spread and speed over a window held to the real window's, whatever the "
      "phase.\n"
      "1 keeps waves and bows their full size; with velocity 1 about as smooth as without either,\n"
      "at some cost to reconstruction and recognition (README);\n"
      "the default: 1 on a small corpus (as the demo), else 0 (off).");
  ImGui::EndDisabled();
  // Keep the values in the ranges the trainer accepts, so Start never fails on them.
  t.epochs = std::clamp(t.epochs, 1, 100000);
  t.min_steps = std::clamp(t.min_steps, 0, 10000000);
  t.batch = std::clamp(t.batch, 1, 1024);
  t.window = std::clamp(t.window, 2, 1024);
  t.hidden = std::clamp(t.hidden, 2, 2048);
  t.latent = std::clamp(t.latent, 2, 512);
  if (!(t.lr > 0 && t.lr < 1)) t.lr = 1e-3f;
  t.velocity_loss =
      std::isfinite(t.velocity_loss) ? std::clamp(t.velocity_loss, 0.0f, max_velocity_loss) : 0.0f;
  t.amplitude_loss = std::isfinite(t.amplitude_loss)
                         ? std::clamp(t.amplitude_loss, 0.0f, max_amplitude_loss)
                         : 0.0f;
}

}  // namespace

void training_panel(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const TrainingView& t = view.training;
  const bool active = t.state == TrainState::Running || t.state == TrainState::Paused;
  settings_editor(ui, !active);

  if (!view.data.loaded) ImGui::TextDisabled("Open a dataset first (Data panel).");
  ImGui::BeginDisabled(active || !view.data.loaded);
  if (ImGui::Button("Start")) out.push_back(cmd::StartTraining{ui.train});
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (t.state == TrainState::Paused) {
    if (ImGui::Button("Resume")) out.push_back(cmd::ResumeTraining{});
  } else {
    ImGui::BeginDisabled(t.state != TrainState::Running);
    if (ImGui::Button("Pause")) out.push_back(cmd::PauseTraining{});
    ImGui::EndDisabled();
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(!active);
  if (ImGui::Button("Stop")) out.push_back(cmd::StopTraining{});
  ImGui::EndDisabled();
  flow(ImGui::CalcTextSize(train_state_name(t.state)).x);
  ImGui::TextDisabled("%s", train_state_name(t.state));

  const float fraction =
      t.total_steps > 0 ? static_cast<float>(static_cast<double>(t.step) / static_cast<double>(t.total_steps)) : 0.0f;
  char eta[32], overlay[128];
  format_duration(t.eta_s, eta, sizeof eta);
  std::snprintf(overlay, sizeof overlay, "epoch %d/%d  step %lld  %.0f steps/s  ETA %s", t.epoch, t.epochs, t.step,
                t.steps_per_s, active ? eta : "--");
  ImGui::ProgressBar(std::clamp(fraction, 0.0f, 1.0f), ImVec2(-1, 0), overlay);

  ImGui::Checkbox("log scale", &ui.log_scale);
  flow(checkbox_width("validation"));
  ImGui::Checkbox("validation", &ui.show_validation);
  flow(ImGui::CalcTextSize("(hover for values)").x);
  ImGui::TextDisabled("(hover for values)");
  const float plot_h = std::max(90.0f, ImGui::GetContentRegionAvail().y - 4 * ImGui::GetFrameHeightWithSpacing());
  loss_plot("losses", t.train_curves, t.val_curves, ui.show_validation, ui.log_scale, plot_h);
  // A legend under the plot, in the curves' colours.
  for (std::size_t k = 0; k < t.train_curves.size(); ++k) {
    const ImVec4 colours[] = {{0.31f, 0.63f, 1, 1},
                              {1, 0.59f, 0.24f, 1},
                              {0.43f, 0.82f, 0.43f, 1},
                              {0.86f, 0.43f, 0.86f, 1}};
    char entry[96];
    std::snprintf(entry, sizeof entry, "- %s", t.train_curves[k].name.c_str());
    if (k) flow(ImGui::CalcTextSize(entry).x);
    ImGui::TextColored(colours[k % 4], "%s", entry);
  }

  ImGui::TextUnformatted("model file");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(-button_width("Save") - button_width("Load") -
                          2 * ImGui::GetStyle().ItemSpacing.x);
  ImGui::InputText("##modelpath", &ui.model_path);
  ImGui::SameLine();
  ImGui::BeginDisabled(!view.model.loaded);
  if (ImGui::Button("Save")) out.push_back(cmd::SaveModel{ui.model_path});
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Load")) out.push_back(cmd::LoadModel{ui.model_path});
  if (!t.error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.35f, 1), "%s", t.error.c_str());
  else if (!t.status.empty()) ImGui::TextColored(ImVec4(0.55f, 0.85f, 0.55f, 1), "%s", t.status.c_str());
}

}  // namespace saae::ui
