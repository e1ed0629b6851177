// The question the studio asks before it closes on work that is in no file:
// a model trained here and not saved, a run under way. A modal, so nothing
// else changes while it is open; Ctrl+Q asks for it as the window's close
// box does.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <string>

#include "ui/keys.h"
#include "ui/panels.h"

namespace saae::ui {

void quit_dialog(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.KeyCtrl && !io.WantTextInput && ImGui::IsKeyPressed(key::Q, false) && !view.quit.asking)
    out.push_back(cmd::Quit{});
  const char* title = "Quit SAAE Studio?";
  if (!view.quit.asking) return;
  if (!ImGui::IsPopupOpen(title)) ImGui::OpenPopup(title);
  if (!ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  const QuitView& q = view.quit;
  if (q.unsaved_model)
    ImGui::Text("The model trained here (%ld steps) is not saved to a file.", q.steps);
  if (q.training) ImGui::TextUnformatted("Training is under way.");
  ImGui::SetNextItemWidth(360);
  ImGui::InputText("model file", &ui.model_path);
  if (!q.error.empty()) ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%s", q.error.c_str());
  auto answer = [&](QuitChoice c) {
    // Closed on every answer; a Save that fails keeps `asking`, and the
    // question opens again on the next frame with why.
    out.push_back(cmd::AnswerQuit{c, ui.model_path});
    ImGui::CloseCurrentPopup();
  };
  if (ImGui::Button("Save and quit")) answer(QuitChoice::Save);
  ImGui::SameLine();
  if (ImGui::Button("Discard and quit")) answer(QuitChoice::Discard);
  if (q.training) {
    ImGui::SameLine();
    if (ImGui::Button("Keep the run to resume")) answer(QuitChoice::KeepRun);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "Quit now; the next launch restores the model and Resume continues its training.");
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel") || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false))
    answer(QuitChoice::Cancel);
  ImGui::EndPopup();
}

}  // namespace saae::ui
