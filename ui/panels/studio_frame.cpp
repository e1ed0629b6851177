// The fixed layout and one whole frame of the studio's panels.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>

#include "ui/panels.h"

namespace saae::ui {

Layout default_layout(float w, float h) {
  const float top = 20;  // the main menu bar
  const float left = std::clamp(w * 0.27f, 300.0f, 420.0f);
  const float right = std::clamp(w * 0.29f, 320.0f, 440.0f);
  const float timeline = 66;
  const float body = h - top;
  // The sequence's rows above the timeline: a header and four segments at
  // the default size, fewer on a small display.
  const float sequence = std::clamp(body * 0.2f, 90.0f, 170.0f);
  Layout l;
  l.data = {0, top, left, body * 0.44f};
  l.training = {0, top + body * 0.44f, left, body * 0.56f};
  l.generate = {w - right, top, right, body * 0.49f};
  l.latent_map = {w - right, top + body * 0.49f, right, body * 0.30f};
  l.exporting = {w - right, top + body * 0.79f, right, body * 0.21f};
  l.timeline = {left, h - timeline, w - left - right, timeline};
  l.sequence = {left, h - timeline - sequence, w - left - right, sequence};
  l.viewport = {left, top, w - left - right, body - timeline - sequence};
  const float cw = std::min(270.0f, l.viewport.w);
  l.compare = {l.viewport.x + l.viewport.w - cw - 6, l.viewport.y + 6, cw, 0};
  return l;
}

namespace {

template <class Panel>
void window(const char* title, const Rect& r, bool reset, Panel&& panel) {
  const ImGuiCond cond = reset ? ImGuiCond_Always : ImGuiCond_FirstUseEver;
  ImGui::SetNextWindowPos(ImVec2(r.x, r.y), cond);
  ImGui::SetNextWindowSize(ImVec2(r.w, r.h), cond);
  if (ImGui::Begin(title, nullptr, ImGuiWindowFlags_NoCollapse)) panel();
  ImGui::End();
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
  const float right = ImGui::GetWindowWidth() - 120;
  ImGui::SameLine(std::max(right, ImGui::GetCursorPosX() + 10));
  ImGui::TextDisabled("%.1f ms/frame", view.frame_ms);
  ImGui::EndMainMenuBar();
}

}  // namespace

void studio_frame(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const ImGuiIO& io = ImGui::GetIO();
  const Layout l = default_layout(io.DisplaySize.x, io.DisplaySize.y);
  const bool reset = ui.reset_layout;
  ui.reset_layout = false;
  menu_bar(view, ui, out);
  window("Data", l.data, reset, [&] { data_panel(view, ui, out); });
  window("Training", l.training, reset, [&] { training_panel(view, ui, out); });
  window("Generate", l.generate, reset, [&] { generate_panel(view, ui, out); });
  window("Latent map", l.latent_map, reset, [&] { latent_map_panel(view, ui, out); });
  window("Export", l.exporting, reset, [&] { export_panel(view, ui, out); });
  window("Timeline", l.timeline, reset, [&] { timeline_panel(view, ui, out); });
  window("Sequence", l.sequence, reset, [&] { sequence_panel(view, ui, out); });
  // The Compare window sits over the viewport's corner and takes the size
  // of what it shows: one line while the comparison is off.
  ImGui::SetNextWindowPos(ImVec2(l.compare.x, l.compare.y), reset ? ImGuiCond_Always : ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSizeConstraints(ImVec2(l.compare.w, 0), ImVec2(l.compare.w, 1e4f));
  if (ImGui::Begin("Compare", nullptr, ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_AlwaysAutoResize))
    compare_panel(view, ui, out);
  ImGui::End();
  // A caption in the viewport says what is playing, or what to do first.
  ImDrawList* bg = ImGui::GetBackgroundDrawList();
  const char* caption = view.play.has_motion ? view.play.title.c_str()
                        : view.data.loaded   ? "Pick a clip in the Data panel, or train a model and press Randomise."
                                             : "Open a dataset in the Data panel to begin.";
  // Dark text over the renderer's light sky; light text on the empty background.
  const ImU32 ink = view.play.has_motion ? IM_COL32(20, 22, 26, 255) : IM_COL32(230, 230, 235, 255);
  bg->AddText(ImVec2(l.viewport.x + 12, l.viewport.y + 10), ink, caption);
  if (view.play.has_motion && !view.compare.cast.empty()) {
    // The legend: a swatch and a name per character, one a line, in the
    // order they stand.
    const float x = l.viewport.x + 12;
    float y = l.viewport.y + 28;
    if (view.compare.cast.size() > 1) {
      bg->AddText(ImVec2(x, y), IM_COL32(20, 22, 26, 255), ui.compare.overlaid ? "overlaid:" : "left to right:");
      y += 16;
    }
    for (const CompareEntry& e : view.compare.cast) {
      const ImU32 c = ImGui::ColorConvertFloat4ToU32(ImVec4(e.rgb[0], e.rgb[1], e.rgb[2], 1));
      bg->AddRectFilled(ImVec2(x, y + 2), ImVec2(x + 10, y + 12), c);
      bg->AddText(ImVec2(x + 16, y), IM_COL32(20, 22, 26, 255), e.label.c_str());
      y += 16;
    }
  } else if (view.play.has_motion && view.play.has_reference && ui.side_by_side)
    bg->AddText(ImVec2(l.viewport.x + 12, l.viewport.y + 28), IM_COL32(20, 22, 26, 255),
                "left (blue): the original clip    right (orange): the model's version");
  if (view.play.has_motion)
    bg->AddText(ImVec2(l.viewport.x + 12, l.viewport.y + l.viewport.h - 22), IM_COL32(60, 62, 70, 255),
                "drag: orbit   shift/middle drag: pan   wheel: zoom   double-click: reset view");
  shortcuts(view, ui, out);
  viewport_input(ui);
}

}  // namespace saae::ui
