// One whole frame of the studio's panels: each slot of the layout a window
// (its panels as tabs when it holds several), the menu bar, the Compare
// window and the caption over the 3D view.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ui/panels.h"
#include "ui/ui_scale.h"

namespace saae::ui {

namespace {

void panel_body(Panel panel, const StudioView& view, UiState& ui, std::vector<Command>& out) {
  switch (panel) {
    case Panel::Data:
      return data_panel(view, ui, out);
    case Panel::Training:
      return training_panel(view, ui, out);
    case Panel::Generate:
      return generate_panel(view, ui, out);
    case Panel::LatentMap:
      return latent_map_panel(view, ui, out);
    case Panel::Export:
      return export_panel(view, ui, out);
    case Panel::Sequence:
      return sequence_panel(view, ui, out);
    case Panel::Timeline:
      return timeline_panel(view, ui, out);
  }
}

}  // namespace

void draw_panel(Panel panel, const StudioView& view, UiState& ui, std::vector<Command>& out) {
  // A panel's text wraps at its window's edge rather than run past it.
  ImGui::PushTextWrapPos(0.0f);
  panel_body(panel, view, ui, out);
  ImGui::PopTextWrapPos();
}

namespace {

// Did the user move or resize the current window away from `r`? (ImGui
// keeps whole pixels; the layout's rectangles are whole too.)
bool moved_from(const Rect& r, bool size_too) {
  const ImVec2 p = ImGui::GetWindowPos(), s = ImGui::GetWindowSize();
  const bool pos = std::fabs(p.x - r.x) > 0.5f || std::fabs(p.y - r.y) > 0.5f;
  return pos || (size_too && (std::fabs(s.x - r.w) > 0.5f || std::fabs(s.y - r.h) > 0.5f));
}

// One slot: a window at its rectangle when `place`, else where the user (or
// imgui.ini) put it; several panels are tabs.
void slot_window(const Slot& slot, bool place, const StudioView& view, UiState& ui,
                 std::vector<Command>& out) {
  const ImGuiCond cond = place ? ImGuiCond_Always : ImGuiCond_FirstUseEver;
  ImGui::SetNextWindowPos(ImVec2(slot.rect.x, slot.rect.y), cond);
  ImGui::SetNextWindowSize(ImVec2(slot.rect.w, slot.rect.h), cond);
  const bool open = ImGui::Begin(slot.title.c_str(), nullptr, ImGuiWindowFlags_NoCollapse);
  if (!place && !ui.layout.arranged && moved_from(slot.rect, true)) ui.layout.arranged = true;
  if (open) {
    if (slot.panels.size() == 1) {
      draw_panel(slot.panels[0], view, ui, out);
    } else if (ImGui::BeginTabBar("##panels", ImGuiTabBarFlags_FittingPolicyResizeDown)) {
      for (Panel p : slot.panels)
        if (ImGui::BeginTabItem(panel_title(p))) {
          // A child, so that a long panel scrolls under its tab bar.
          if (ImGui::BeginChild(panel_title(p))) draw_panel(p, view, ui, out);
          ImGui::EndChild();
          ImGui::EndTabItem();
        }
      ImGui::EndTabBar();
    }
  }
  ImGui::End();
}

// Text wrapped to `r`'s width from its top, cut at its bottom; returns the
// height it took.
float text_in(ImDrawList* dl, const Rect& r, float y, ImU32 ink, const char* text) {
  if (r.w <= 0 || y >= r.bottom()) return 0;
  const ImVec4 clip(r.x, r.y, r.right(), r.bottom());
  dl->AddText(ImGui::GetFont(), ImGui::GetFontSize(), ImVec2(r.x, y), ink, text, nullptr, r.w,
              &clip);
  return ImGui::GetFont()->CalcTextSizeA(ImGui::GetFontSize(), 1e9f, r.w, text).y;
}

// The Character menu: which character everything plays on, a file to load
// (typed, or from the recent list), the skeleton overlay, and the way back
// to the clips' own skeletons.
void character_menu(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const CharacterView& c = view.character;
  if (c.loaded && c.triangles > 0)
    ImGui::Text("%s: %d joints, %d triangles", c.name.c_str(), c.joints, c.triangles);
  else if (c.loaded)
    ImGui::Text("%s: %d joints, no mesh (drawn as its skeleton)", c.name.c_str(), c.joints);
  else
    ImGui::TextDisabled("No character: each clip is drawn as its own skeleton.");
  if (!c.error.empty()) {
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 30);
    ImGui::TextColored(ImVec4(0.95f, 0.35f, 0.3f, 1), "%s", c.error.c_str());
    ImGui::PopTextWrapPos();
  }
  ImGui::SetNextItemWidth(ImGui::GetFontSize() * 22);
  const bool enter = ImGui::InputTextWithHint("##character", "character.glb, .gltf or .bvh", &ui.character_path,
                                              ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if ((ImGui::Button("Load") || enter) && !ui.character_path.empty()) {
    out.push_back(cmd::LoadCharacter{ui.character_path});
    ImGui::CloseCurrentPopup();
  }
  if (ImGui::BeginMenu("Recent", !c.recent.empty())) {
    for (const std::string& p : c.recent)
      if (ImGui::MenuItem(p.c_str())) {
        ui.character_path = p;
        out.push_back(cmd::LoadCharacter{p});
      }
    ImGui::EndMenu();
  }
  ImGui::Separator();
  ImGui::MenuItem("Skeleton over the character", nullptr, &ui.character_skeleton, c.loaded && c.triangles > 0);
  if (ImGui::MenuItem("Back to the clips' own skeletons", nullptr, false, c.loaded)) out.push_back(cmd::ClearCharacter{});
  ImGui::EndMenu();
}

void menu_bar(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("Edit")) {
    const std::string undo = view.edit.can_undo ? "Undo " + view.edit.undo_what : std::string("Undo");
    const std::string redo = view.edit.can_redo ? "Redo " + view.edit.redo_what : std::string("Redo");
    if (ImGui::MenuItem(undo.c_str(), "Ctrl+Z", false, view.edit.can_undo)) out.push_back(cmd::Undo{});
    if (ImGui::MenuItem(redo.c_str(), "Ctrl+Shift+Z", false, view.edit.can_redo)) out.push_back(cmd::Redo{});
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Character")) character_menu(view, ui, out);
  if (ImGui::BeginMenu("View")) {
    if (ImGui::MenuItem("Reset layout")) ui.reset_layout = true;
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(ui.layout.arranged
                            ? "Your arrangement of the panels is kept; this places them from the "
                              "window's size again."
                            : "The panels follow the window's size until you move one.");
    if (ImGui::BeginMenu("UI size")) {
      for (float size : kUiSizes) {
        char label[16];
        std::snprintf(label, sizeof label, "%.0f%%", size * 100);
        if (ImGui::MenuItem(label, nullptr, std::fabs(ui.layout.ui_size - size) < 1e-3f))
          ui.layout.ui_size = size;
      }
      ImGui::EndMenu();
    }
    ImGui::MenuItem("Follow the character", nullptr, &ui.camera.follow);
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    ImGui::TextUnformatted("1. Data: press \"Demo corpus\" (loaded at first start) or open a folder.");
    ImGui::TextUnformatted("2. Training: press Start and watch the loss curves fall.");
    ImGui::TextUnformatted("3. Generate: pick an activity and emotion, drag the sliders or the map.");
    ImGui::TextUnformatted("4. Sequence: add labelled segments, tick \"play sequence\" to play them as one clip.");
    ImGui::TextUnformatted("5. Export: write what plays as BVH (Ctrl+E) or glTF.");
    ImGui::Separator();
    ImGui::TextUnformatted("Viewport: left drag orbits, middle or shift drag pans, the wheel zooms.");
    ImGui::TextUnformatted("Keys: space play/pause, arrows step, R randomise, Ctrl+S save model,");
    ImGui::TextUnformatted("      Ctrl+Z undo, Ctrl+Shift+Z redo (labels, sliders, the map's point, the sequence).");
    ImGui::TextUnformatted("Drop a .bvh/.glb/.gltf clip, a dataset folder or a .safetensors model on the window.");
    ImGui::TextUnformatted("Character: load a .glb/.gltf (or drop one without animations) to play everything on it.");
    ImGui::EndMenu();
  }
  ImGui::Separator();
  const TrainingView& t = view.training;
  if (t.state == TrainState::Running || t.state == TrainState::Paused)
    ImGui::Text("%s: epoch %d/%d", train_state_name(t.state), t.epoch, t.epochs);
  else
    ImGui::TextDisabled("%s", view.data.loaded ? view.data.source.c_str() : "no dataset");
  const float right = ImGui::GetWindowWidth() - px(120);
  ImGui::SameLine(std::max(right, ImGui::GetCursorPosX() + 10));
  ImGui::TextDisabled("%.1f ms/frame", view.frame_ms);
  ImGui::EndMainMenuBar();
}

}  // namespace

void studio_frame(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const ImGuiIO& io = ImGui::GetIO();
  LayoutState& ls = ui.layout;
  const float w = io.DisplaySize.x, h = io.DisplaySize.y, scale = ls.scale;
  if (ui.reset_layout) ls.arranged = false;
  // The panels follow the window (placed again whenever its size or the
  // scale changes) until the user arranges them; then their arrangement
  // stays as it was, unless it no longer leaves the view any room.
  Layout l = ls.arranged ? studio_layout(w, h, scale,
                                         static_cast<Arrangement>(std::clamp(ls.arrangement, 0, 2)))
                         : studio_layout(w, h, scale);
  if (l.viewport.w <= 0 || l.viewport.h <= 0) l = studio_layout(w, h, scale);
  const bool place =
      ui.reset_layout ||
      (!ls.arranged && (w != ls.placed_w || h != ls.placed_h || scale != ls.placed_scale));
  ui.reset_layout = false;
  if (place) {
    ls.placed_w = w;
    ls.placed_h = h;
    ls.placed_scale = scale;
  }
  ls.arrangement = static_cast<int>(l.arrangement);
  ls.viewport = l.viewport;
  ls.caption = l.caption;
  menu_bar(view, ui, out);
  for (const Slot& slot : l.slots) slot_window(slot, place, view, ui, out);
  // The Compare window sits in the viewport's top right corner, below the
  // caption and above the controls line, and takes the size of what it
  // shows (one line while the comparison is off), scrolling past its room.
  const ImGuiCond cond = place ? ImGuiCond_Always : ImGuiCond_FirstUseEver;
  ImGui::SetNextWindowPos(ImVec2(l.compare.x, l.compare.y), cond);
  ImGui::SetNextWindowSizeConstraints(ImVec2(l.compare.w, 0),
                                      ImVec2(l.compare.w, std::max(l.compare.h, 1.0f)));
  const bool compare_open = ImGui::Begin(
      "Compare", nullptr, ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_AlwaysAutoResize);
  if (!place && !ls.arranged && moved_from(l.compare, false)) ls.arranged = true;
  if (compare_open) compare_panel(view, ui, out);
  ImGui::End();
  // A caption in the viewport says what is playing, or what to do first.
  ImDrawList* bg = ImGui::GetBackgroundDrawList();
  const char* caption = view.play.has_motion ? view.play.title.c_str()
                        : view.data.loaded   ? "Pick a clip in the Data panel, or train a model and press Randomise."
                                             : "Open a dataset in the Data panel to begin.";
  // Dark text over the renderer's light sky; light text on the empty background.
  const ImU32 ink = view.play.has_motion ? IM_COL32(20, 22, 26, 255) : IM_COL32(230, 230, 235, 255);
  text_in(bg, l.caption, l.caption.y, ink, caption);
  const float line = ImGui::GetTextLineHeightWithSpacing();
  if (view.play.has_motion && !view.compare.cast.empty()) {
    // The legend: a swatch and a name per character, one a line, in the
    // order they stand.
    const Rect& g = l.legend;
    float y = g.y;
    if (view.compare.cast.size() > 1)
      y += text_in(bg, g, y, IM_COL32(20, 22, 26, 255),
                   ui.compare.overlaid ? "overlaid:" : "left to right:");
    const float box = std::round(ImGui::GetFontSize() * 0.75f),
                off = std::round((ImGui::GetFontSize() - box) * 0.5f);
    for (const CompareEntry& e : view.compare.cast) {
      if (y + line > g.bottom() + 1) break;
      const ImU32 c = ImGui::ColorConvertFloat4ToU32(ImVec4(e.rgb[0], e.rgb[1], e.rgb[2], 1));
      bg->AddRectFilled(ImVec2(g.x, y + off), ImVec2(g.x + box, y + off + box), c);
      const Rect name{g.x + box + px(6), g.y, std::max(g.w - box - px(6), 0.0f), g.h};
      text_in(bg, name, y, IM_COL32(20, 22, 26, 255), e.label.c_str());
      y += line;
    }
  } else if (view.play.has_motion && view.play.has_reference && ui.side_by_side) {
    text_in(bg, l.legend, l.legend.y, IM_COL32(20, 22, 26, 255),
            "left (blue): the original clip    right (orange): the model's version");
  }
  if (view.play.has_motion) {
    // The controls in one line: the short form where the long one would wrap.
    const char* help =
        "drag: orbit   shift/middle drag: pan   wheel: zoom   double-click: reset view";
    if (ImGui::CalcTextSize(help).x > l.help.w) help = "drag: orbit  shift drag: pan  wheel: zoom";
    text_in(bg, l.help, l.help.y, IM_COL32(60, 62, 70, 255), help);
  }
  shortcuts(view, ui, out);
  quit_dialog(view, ui, out);
  viewport_input(ui);
}

}  // namespace saae::ui
