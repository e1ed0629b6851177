// ui/ui_scale.h: the studio's look at a UI scale: ImGui's style (colours,
// roundings, paddings, spacings) and its font atlas, rebuilt at the scaled
// size so that text stays sharp (ImGui's FontGlobalScale would only stretch
// the 13 px glyphs).
//
// The scale is the monitor's content scale (GLFW's, 1 on a 96 dpi screen,
// 2 on most 4K laptops) times View > UI size. After apply_ui_scale the
// renderer's copy of the font texture is out of date: the window's backend
// uploads it again, headless runs take the new pixels.
#pragma once

namespace saae::ui {

// Sets the current ImGui context's style and rebuilds its font atlas (the
// default font at font_pixels(scale)); call between frames.
void apply_ui_scale(float scale);

// The choices of View > UI size, and the scale a setting is clamped to.
inline constexpr float kUiSizes[] = {0.75f, 0.9f, 1.0f, 1.1f, 1.25f, 1.5f, 1.75f, 2.0f};
float clamp_ui_size(float size);

// A length of `logical` pixels at scale 1 in the current frame's scale (the
// font's size over 13 px): for the panels' fixed widths.
float px(float logical);

}  // namespace saae::ui
