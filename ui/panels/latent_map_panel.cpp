// The Latent map panel: the training codes projected on their first two
// principal axes, coloured by activity or emotion with a legend; hovering a
// dot names its clip; the current z is a white point that follows the mouse
// while the left button is held on the map, and the generated motion with it.
#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "ui/latent_math.h"
#include "ui/panels.h"
#include "ui/panels/flow.h"
#include "ui/ui_scale.h"

namespace saae::ui {

namespace {

ImU32 category_colour(int i) {
  // A qualitative palette (Tableau 10), repeating past ten categories.
  constexpr ImU32 palette[] = {IM_COL32(78, 121, 167, 255),  IM_COL32(242, 142, 43, 255),
                               IM_COL32(225, 87, 89, 255),   IM_COL32(118, 183, 178, 255),
                               IM_COL32(89, 161, 79, 255),   IM_COL32(237, 201, 72, 255),
                               IM_COL32(176, 122, 161, 255), IM_COL32(255, 157, 167, 255),
                               IM_COL32(156, 117, 95, 255),  IM_COL32(186, 176, 172, 255)};
  return i < 0 ? IM_COL32(128, 128, 128, 255) : palette[i % 10];
}

}  // namespace

void latent_map_panel(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const ModelView& m = view.model;
  if (!m.loaded || m.pc_axes.size() < 2 || m.map.empty()) {
    ImGui::TextWrapped("The map of training codes appears once a model is trained or loaded with a dataset open.");
    return;
  }
  int by = static_cast<int>(ui.colour_by);
  ImGui::TextUnformatted("colour by");
  flow(checkbox_width("activity"));
  ImGui::RadioButton("activity", &by, 0);
  flow(checkbox_width("emotion"));
  ImGui::RadioButton("emotion", &by, 1);
  ui.colour_by = static_cast<ColourBy>(by);
  const std::vector<std::string>& names = ui.colour_by == ColourBy::Activity ? view.data.activities : view.data.emotions;

  const float k = ImGui::GetFontSize() / 13.0f;  // the UI scale: dots and marks grow with the text
  const float legend_w = names.empty() ? 0.0f : px(90);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const ImVec2 size(std::max(avail.x - legend_w, 60.0f), std::max(avail.y, 60.0f));
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const ImVec2 p1(p0.x + size.x, p0.y + size.y);
  ImGui::InvisibleButton("map", size);
  const bool hovered = ImGui::IsItemHovered(), active = ImGui::IsItemActive();
  const bool continuing = active && !ImGui::IsItemActivated();  // one undo step per drag

  std::vector<float> xs, ys;
  for (const MapPoint& p : m.map) {
    xs.push_back(p.x);
    ys.push_back(p.y);
  }
  const std::vector<std::vector<float>> axes2(m.pc_axes.begin(), m.pc_axes.begin() + 2);
  const std::vector<float> here = project_on_axes(view.gen.z, m.pc_mean, axes2);
  // The box holds the codes only, so dragging the point far out does not
  // rescale the map under the mouse; the point is clamped to the edge instead.
  const Box box = bounding_box(xs, ys, 0.08f);
  auto to_screen = [&](float x, float y) {
    return ImVec2(p0.x + (x - box.x0) / (box.x1 - box.x0) * size.x, p1.y - (y - box.y0) / (box.y1 - box.y0) * size.y);
  };
  auto to_map = [&](ImVec2 s, float& x, float& y) {
    x = box.x0 + (s.x - p0.x) / size.x * (box.x1 - box.x0);
    y = box.y0 + (p1.y - s.y) / size.y * (box.y1 - box.y0);
  };

  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(p0, p1, IM_COL32(25, 27, 32, 255));
  dl->AddRect(p0, p1, IM_COL32(90, 90, 100, 255));
  dl->PushClipRect(p0, p1, true);
  // The axes through the codes' origin, each only where it crosses the map
  // and no longer than the map is wide or tall: the map's own rectangle is
  // all it draws in, whatever the clip rectangle of the backend does.
  const ImVec2 origin = to_screen(0, 0);
  if (std::isfinite(origin.y) && origin.y > p0.y && origin.y < p1.y)
    dl->AddLine(ImVec2(p0.x + 1, origin.y), ImVec2(p1.x - 1, origin.y), IM_COL32(55, 57, 65, 255));
  if (std::isfinite(origin.x) && origin.x > p0.x && origin.x < p1.x)
    dl->AddLine(ImVec2(origin.x, p0.y + 1), ImVec2(origin.x, p1.y - 1), IM_COL32(55, 57, 65, 255));
  int nearest = -1;
  float nearest_d2 = 36.0f * k * k;  // within 6 pixels at scale 1
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  for (int i = 0; i < static_cast<int>(m.map.size()); ++i) {
    const MapPoint& p = m.map[i];
    const ImVec2 s = to_screen(p.x, p.y);
    dl->AddCircleFilled(
        s, 3.0f * k, category_colour(ui.colour_by == ColourBy::Activity ? p.activity : p.emotion));
    const float d2 = (s.x - mouse.x) * (s.x - mouse.x) + (s.y - mouse.y) * (s.y - mouse.y);
    if (hovered && !active && d2 < nearest_d2) {
      nearest_d2 = d2;
      nearest = i;
    }
  }
  ImVec2 zs = to_screen(here.size() > 0 ? here[0] : 0, here.size() > 1 ? here[1] : 0);
  zs.x = std::clamp(zs.x, p0.x + 4 * k, p1.x - 4 * k);
  zs.y = std::clamp(zs.y, p0.y + 4 * k, p1.y - 4 * k);
  dl->AddCircleFilled(zs, 6.0f * k, IM_COL32(255, 255, 255, 255));
  dl->AddCircle(zs, 8.0f * k, IM_COL32(0, 0, 0, 255), 0, 2.0f * k);
  dl->PopClipRect();

  if (active) {
    // Follow the mouse: move z along the two map axes to the mouse's place,
    // leaving its other components as they are.
    float tx = 0, ty = 0;
    to_map(ImVec2(std::clamp(mouse.x, p0.x, p1.x), std::clamp(mouse.y, p0.y, p1.y)), tx, ty);
    const float dx = tx - (here.size() > 0 ? here[0] : 0), dy = ty - (here.size() > 1 ? here[1] : 0);
    if (std::fabs(dx) + std::fabs(dy) > 1e-6f) out.push_back(cmd::SetZ{move_along_axes(view.gen.z, axes2, {dx, dy}), continuing});
  } else if (nearest >= 0) {
    const MapPoint& p = m.map[nearest];
    const DataView& d = view.data;
    const bool clip_ok = p.clip >= 0 && p.clip < static_cast<int>(d.clips.size());
    ImGui::BeginTooltip();
    ImGui::Text("%s", clip_ok ? d.clips[p.clip].name.c_str() : "(clip)");
    if (p.activity >= 0 && p.activity < static_cast<int>(d.activities.size()))
      ImGui::Text("activity: %s", d.activities[p.activity].c_str());
    if (p.emotion >= 0 && p.emotion < static_cast<int>(d.emotions.size()))
      ImGui::Text("emotion: %s", d.emotions[p.emotion].c_str());
    ImGui::EndTooltip();
  } else if (hovered) {
    ImGui::SetTooltip("Drag to move the code: the motion follows.");
  }

  if (!names.empty()) {
    ImGui::SameLine();
    ImGui::BeginGroup();
    for (int i = 0; i < static_cast<int>(names.size()); ++i) {
      const ImVec2 c = ImGui::GetCursorScreenPos();
      ImGui::GetWindowDrawList()->AddCircleFilled(ImVec2(c.x + 5 * k, c.y + 8 * k), 4.0f * k,
                                                  category_colour(i));
      ImGui::SetCursorScreenPos(ImVec2(c.x + 14 * k, c.y));
      ImGui::TextUnformatted(names[i].c_str());
    }
    ImGui::EndGroup();
  }
}

}  // namespace saae::ui
