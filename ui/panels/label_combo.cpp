#include "ui/panels/label_combo.h"

#include <imgui.h>

#include <algorithm>
#include <cfloat>

namespace saae::ui {

bool label_combo(const char* id, const std::vector<std::string>& names, int& index,
                 bool full_width) {
  if (names.empty()) return false;
  index = std::clamp(index, 0, static_cast<int>(names.size()) - 1);
  bool changed = false;
  if (full_width) ImGui::SetNextItemWidth(-FLT_MIN);
  if (ImGui::BeginCombo(id, names[index].c_str())) {
    for (int i = 0; i < static_cast<int>(names.size()); ++i)
      if (ImGui::Selectable(names[i].c_str(), i == index)) {
        index = i;
        changed = true;
      }
    ImGui::EndCombo();
  }
  return changed;
}

}  // namespace saae::ui
