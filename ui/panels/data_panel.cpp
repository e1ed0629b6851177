// The Data panel: open a dataset (demo corpus, a typed folder, a folder picked
// in the built-in browser or a recent one), its summary, a heat map of clip
// counts per activity x emotion, and the clips of the chosen cell.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <filesystem>

#include "ui/panels.h"
#include "ui/ui_scale.h"

namespace saae::ui {

namespace {

void browser(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const DataView& d = view.data;
  ImGui::TextDisabled("%s", d.browse_dir.empty() ? "(no folder)" : d.browse_dir.c_str());
  if (ImGui::BeginChild("browser", ImVec2(0, 120), true)) {
    if (ImGui::Selectable(".. (parent folder)")) {
      const auto parent = std::filesystem::path(d.browse_dir).parent_path().string();
      out.push_back(cmd::Browse{parent.empty() ? "/" : parent});
    }
    for (const FolderEntry& e : d.browse_entries) {
      if (!e.is_folder) {
        // A clip file plays on its own, without opening the folder.
        const std::string label = "   " + e.name;
        if (ImGui::Selectable(label.c_str()))
          out.push_back(cmd::OpenClip{(std::filesystem::path(d.browse_dir) / e.name).string()});
        continue;
      }
      const std::string label = "[" + e.name + "]";
      if (ImGui::Selectable(label.c_str()))
        out.push_back(cmd::Browse{(std::filesystem::path(d.browse_dir) / e.name).string()});
    }
    if (d.browse_entries.empty()) ImGui::TextDisabled("   (empty)");
  }
  ImGui::EndChild();
  if (ImGui::Button("Open this folder")) {
    ui.data_path = d.browse_dir;
    ui.browser_open = false;
    out.push_back(cmd::OpenDataset{d.browse_dir});
  }
  ImGui::SameLine();
  if (ImGui::Button("Close browser")) ui.browser_open = false;
}

void heat_map(const StudioView& view, UiState& ui) {
  const DataView& d = view.data;
  const int na = static_cast<int>(d.activities.size()), ne = static_cast<int>(d.emotions.size());
  if (na == 0 || ne == 0) return;
  std::vector<int> counts(static_cast<std::size_t>(na * ne), 0);
  int most = 1;
  for (const ClipInfo& c : d.clips)
    if (c.activity >= 0 && c.activity < na && c.emotion >= 0 && c.emotion < ne)
      most = std::max(most, ++counts[static_cast<std::size_t>(c.activity * ne + c.emotion)]);
  ImGui::TextWrapped("Clips per activity x emotion; click a cell to list its clips%s:",
                     ui.heat_activity >= 0 ? " (again for all)" : "");
  // Scroll only when the table is large (Bandai has 17 x 7); small ones fit.
  const bool big = na > 8 || ne > 8;
  ImGuiTableFlags flags = ImGuiTableFlags_Borders | ImGuiTableFlags_SizingFixedFit;
  if (big) flags |= ImGuiTableFlags_ScrollX | ImGuiTableFlags_ScrollY;
  if (!ImGui::BeginTable("heat", ne + 1, flags, ImVec2(0, big ? px(150) : 0.0f))) return;
  // The cells' names and counts stay on one line (the table scrolls instead).
  ImGui::PushTextWrapPos(-1.0f);
  ImGui::TableSetupScrollFreeze(1, 1);
  ImGui::TableSetupColumn("");
  for (int e = 0; e < ne; ++e) ImGui::TableSetupColumn(d.emotions[e].c_str());
  ImGui::TableHeadersRow();
  for (int a = 0; a < na; ++a) {
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::TextUnformatted(d.activities[a].c_str());
    for (int e = 0; e < ne; ++e) {
      ImGui::TableSetColumnIndex(e + 1);
      const int n = counts[static_cast<std::size_t>(a * ne + e)];
      const float t = static_cast<float>(n) / static_cast<float>(most);
      ImGui::TableSetBgColor(ImGuiTableBgTarget_CellBg,
                             ImGui::GetColorU32(ImVec4(0.15f + 0.05f * t, 0.2f + 0.4f * t, 0.3f + 0.5f * t, 1)));
      ImGui::PushID(a * ne + e);
      char label[16];
      std::snprintf(label, sizeof label, "%d", n);
      const bool chosen = ui.heat_activity == a && ui.heat_emotion == e;
      if (ImGui::Selectable(label, chosen)) {
        ui.heat_activity = chosen ? -1 : a;
        ui.heat_emotion = chosen ? -1 : e;
      }
      ImGui::PopID();
    }
  }
  ImGui::PopTextWrapPos();
  ImGui::EndTable();
}

}  // namespace

void data_panel(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const DataView& d = view.data;
  // One dataset is read at a time; the open one stays usable meanwhile.
  const bool busy = !d.loading.empty();
  ImGui::BeginDisabled(busy);
  if (ImGui::Button("Demo corpus")) out.push_back(cmd::OpenDataset{"demo"});
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("The built-in synthetic corpus: a few activities in several emotions.");
  ImGui::SameLine();
  if (ImGui::Button(ui.browser_open ? "Hide browser" : "Browse...")) {
    ui.browser_open = !ui.browser_open;
    if (ui.browser_open) {
      const std::string start = !ui.data_path.empty() && ui.data_path != "demo" ? ui.data_path : d.browse_dir;
      out.push_back(cmd::Browse{start});
    }
  }
  if (!d.recent.empty()) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(-1);
    if (ImGui::BeginCombo("##recent", "Recent", ImGuiComboFlags_None)) {
      for (const std::string& r : d.recent)
        if (ImGui::Selectable(r.c_str())) {
          ui.data_path = r;
          out.push_back(cmd::OpenDataset{r});
        }
      ImGui::EndCombo();
    }
  }
  ImGui::SetNextItemWidth(-px(60));
  const bool enter = ImGui::InputTextWithHint("##path", "folder of .bvh clips", &ui.data_path,
                                              ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if ((ImGui::Button("Open") || enter) && !ui.data_path.empty()) out.push_back(cmd::OpenDataset{ui.data_path});
  if (ui.browser_open) browser(view, ui, out);
  ImGui::EndDisabled();
  if (busy) ImGui::TextColored(ImVec4(0.95f, 0.8f, 0.3f, 1), "Reading %s ...", d.loading.c_str());
  if (!d.error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.35f, 1), "%s", d.error.c_str());

  ImGui::Separator();
  if (!d.loaded) {
    ImGui::TextWrapped("No dataset open. Press \"Demo corpus\" or open a folder of labelled BVH clips.");
    return;
  }
  ImGui::Text("%s", d.source.c_str());
  ImGui::Text("%d clips, %d frames at %.0f fps, %d joints", static_cast<int>(d.clips.size()), d.total_frames, d.fps,
              d.joints);
  heat_map(view, ui);

  const int na = static_cast<int>(d.activities.size());
  if (ImGui::BeginChild("clips", ImVec2(0, 0), true)) {
    for (int i = 0; i < static_cast<int>(d.clips.size()); ++i) {
      const ClipInfo& c = d.clips[i];
      if (ui.heat_activity >= 0 && (c.activity != ui.heat_activity || c.emotion != ui.heat_emotion)) continue;
      char label[256];
      std::snprintf(label, sizeof label, "%s  (%s, %s, %d frames)", c.name.c_str(),
                    c.activity >= 0 && c.activity < na ? d.activities[c.activity].c_str() : "?",
                    c.emotion >= 0 && c.emotion < static_cast<int>(d.emotions.size()) ? d.emotions[c.emotion].c_str()
                                                                                       : "?",
                    c.frames);
      ImGui::PushID(i);
      if (ImGui::Selectable(label, d.selected_clip == i)) out.push_back(cmd::SelectClip{i});
      ImGui::PopID();
    }
  }
  ImGui::EndChild();
}

}  // namespace saae::ui
