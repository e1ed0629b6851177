// The Compare panel: up to four characters on stage at once (the selected
// clip as recorded, the model's reconstruction of it, its restyle to the
// Generate panel's restyle emotion, and the Generate panel's clip), side by
// side or overlaid, with foot contacts and trails. The panel only edits a
// copy of the settings and asks for it with SetCompare; the App builds the
// characters and fills the legend (view.compare.cast), which studio_frame
// draws in the viewport.
#include <imgui.h>

#include <algorithm>

#include "ui/panels.h"
#include "ui/ui_scale.h"

namespace saae::ui {

void compare_panel(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  CompareSettings s = ui.compare;
  bool changed = ImGui::Checkbox("compare characters", &s.on);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "The selected clip, its reconstruction, its restyle and the generated clip at once.");
  if (s.on) {
    for (int r = 0; r < kCompareRoles; ++r) {
      const auto role = static_cast<CompareRole>(r);
      // The swatch of a character on stage, in the colour it is drawn in.
      const auto on_stage = std::find_if(view.compare.cast.begin(), view.compare.cast.end(),
                                         [&](const CompareEntry& e) { return e.role == role; });
      if (on_stage != view.compare.cast.end()) {
        ImGui::ColorButton(compare_role_name(role),
                           ImVec4(on_stage->rgb[0], on_stage->rgb[1], on_stage->rgb[2], 1),
                           ImGuiColorEditFlags_NoTooltip, ImVec2(px(12), px(12)));
      } else {
        ImGui::Dummy(ImVec2(px(12), px(12)));
      }
      ImGui::SameLine();
      changed |= ImGui::Checkbox(compare_role_name(role), &s.show[static_cast<std::size_t>(r)]);
      if (r % 2 == 0) ImGui::SameLine(px(124));
    }
    int layout = s.overlaid ? 1 : 0;
    changed |= ImGui::RadioButton("side by side", &layout, 0);
    ImGui::SameLine();
    changed |= ImGui::RadioButton("overlaid", &layout, 1);
    s.overlaid = layout == 1;
    changed |= ImGui::Checkbox("foot contacts", &s.contacts);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("A yellow cross under each foot while it is planted.");
    ImGui::SameLine();
    changed |= ImGui::Checkbox("trails", &s.trails);
    if (s.trails) {
      ImGui::SetNextItemWidth(px(150));
      changed |= ImGui::SliderInt("##trail", &s.trail_frames, 2, 240, "trail %d frames");
    }
    if (!view.compare.note.empty()) {
      ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + px(240));
      ImGui::TextDisabled("%s", view.compare.note.c_str());
      ImGui::PopTextWrapPos();
    }
  }
  if (changed) out.push_back(cmd::SetCompare{s});
}

}  // namespace saae::ui
