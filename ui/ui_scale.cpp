#include "ui/ui_scale.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "ui/layout.h"

namespace saae::ui {

void apply_ui_scale(float scale) {
  ImGuiStyle style;
  ImGui::StyleColorsDark(&style);
  style.WindowRounding = 3;
  style.FrameRounding = 2;
  style.WindowBorderSize = 1;
  style.ItemSpacing.y = 3;
  style.Colors[ImGuiCol_WindowBg].w = 0.94f;
  style.ScaleAllSizes(scale);
  ImGui::GetStyle() = style;
  ImGuiIO& io = ImGui::GetIO();
  io.Fonts->Clear();
  ImFontConfig font;
  font.SizePixels = font_pixels(scale);
  io.Fonts->AddFontDefault(&font);
  io.Fonts->Build();
}

float clamp_ui_size(float size) {
  return std::isfinite(size) ? std::clamp(size, kUiSizes[0], kUiSizes[std::size(kUiSizes) - 1])
                             : 1.0f;
}

float px(float logical) {
  return std::round(logical * ImGui::GetFontSize() / 13.0f);
}

}  // namespace saae::ui
