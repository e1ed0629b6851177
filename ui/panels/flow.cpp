#include "ui/panels/flow.h"

#include <imgui.h>

namespace saae::ui {

void flow(float width) {
  const ImGuiStyle& st = ImGui::GetStyle();
  const float right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
  if (ImGui::GetItemRectMax().x + st.ItemSpacing.x + width <= right) ImGui::SameLine();
}

namespace {
float label_width(const char* label) {
  return ImGui::CalcTextSize(label, nullptr, true).x;
}
}  // namespace

float checkbox_width(const char* label) {
  const float text = label_width(label);
  return ImGui::GetFrameHeight() + (text > 0 ? ImGui::GetStyle().ItemInnerSpacing.x + text : 0.0f);
}

float button_width(const char* label) {
  return label_width(label) + 2 * ImGui::GetStyle().FramePadding.x;
}

float small_button_width(const char* label) {
  return label_width(label) + 2 * ImGui::GetStyle().FramePadding.x;
}

float labelled_width(float frame, const char* label) {
  const float text = label_width(label);
  return frame + (text > 0 ? ImGui::GetStyle().ItemInnerSpacing.x + text : 0.0f);
}

}  // namespace saae::ui
