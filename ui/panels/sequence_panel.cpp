// The Sequence panel: labelled segments (activity, an emotion or a blend of
// two, seconds, the cross-fade into the next) that play and export as one
// clip, each cross-faded into the next over its own transition or the
// sequence's, as `saae generate --sequence` makes them. Add
// takes the Generate panel's labels; every row can be edited, moved or
// removed while the sequence plays. Each change is one command (a drag one
// undo step, through `merge`); the App decodes the clip again once per edit.
#include <imgui.h>

#include <algorithm>
#include <cfloat>
#include <cstdio>

#include "ui/panels.h"
#include "ui/panels/flow.h"
#include "ui/panels/label_combo.h"
#include "ui/ui_scale.h"

namespace saae::ui {

namespace {

// The last item is held and was already held last frame: a change now
// continues a drag rather than starting one.
bool dragging() {
  return ImGui::IsItemActive() && !ImGui::IsItemActivated();
}

// The segment the playhead is in, or -1 when the sequence does not play.
int playing_segment(const StudioView& view) {
  const SequenceView& s = view.sequence;
  if (!s.playing || s.starts.size() != s.segments.size()) return -1;
  int at = -1;
  for (int i = 0; i < static_cast<int>(s.starts.size()); ++i)
    if (view.play.frame >= s.starts[i]) at = i;
  return at;
}

}  // namespace

void sequence_panel(const StudioView& view, UiState& /*ui*/, std::vector<Command>& out) {
  const SequenceView& s = view.sequence;
  const ModelView& m = view.model;
  if (!m.loaded) {
    ImGui::TextDisabled("Train or load a model to put labelled segments in a sequence.");
    return;
  }
  const bool labelled = !m.activities.empty() && !m.emotions.empty();
  ImGui::BeginDisabled(s.segments.empty());
  bool on = s.playing;
  if (ImGui::Checkbox("play sequence", &on)) out.push_back(cmd::PlaySequence{on});
  ImGui::EndDisabled();
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
    ImGui::SetTooltip(
        "Plays the segments as one clip (and Export writes it); off plays the Generate panel's "
        "clip.");
  flow(button_width("Add labels"));
  if (ImGui::Button("Add labels")) out.push_back(cmd::AddSegment{2.0f, -1});
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("A segment of 2 s with the Generate panel's activity and emotion (blend).");
  flow(px(120));
  float transition = s.transition_s;
  ImGui::SetNextItemWidth(px(120));
  if (ImGui::DragFloat("##transition", &transition, 0.01f, 0.0f, 10.0f, "transition %.2f s",
                       ImGuiSliderFlags_AlwaysClamp))
    out.push_back(cmd::SetTransition{transition, dragging()});
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Each segment cross-fades into the next over this long (at most half of either segment).");
  float total = 0;
  for (const SegmentView& seg : s.segments) total += seg.seconds;
  const int count = static_cast<int>(s.segments.size());
  char summary[64];
  std::snprintf(summary, sizeof summary, "%d segment%s, %.1f s", count, count == 1 ? "" : "s",
                total);
  flow(ImGui::CalcTextSize(summary).x);
  ImGui::TextDisabled("%s", summary);
  flow(small_button_width("Clear"));
  ImGui::BeginDisabled(s.segments.empty());
  if (ImGui::SmallButton("Clear")) out.push_back(cmd::ClearSequence{});
  ImGui::EndDisabled();
  if (!s.error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.35f, 1), "%s", s.error.c_str());
  if (s.segments.empty()) {
    ImGui::TextDisabled(
        "Empty: pick labels in the Generate panel and press Add, once for each segment.");
    return;
  }
  const int current = playing_segment(view);
  const int n = static_cast<int>(s.segments.size());
  ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY |
                          ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_BordersInnerV;
  // Narrower than its columns need (the Sequence as a tab of the column),
  // the table scrolls sideways rather than squeeze its combos unreadable.
  const float needed = px(labelled ? 620.0f : 320.0f);
  const bool narrow = ImGui::GetContentRegionAvail().x < needed;
  if (narrow) flags |= ImGuiTableFlags_ScrollX;
  if (!ImGui::BeginTable("segments", labelled ? 8 : 4, flags,
                         ImVec2(0, ImGui::GetContentRegionAvail().y), narrow ? needed : 0.0f))
    return;
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableSetupColumn("#", ImGuiTableColumnFlags_WidthFixed, px(22));
  if (labelled) {
    ImGui::TableSetupColumn("activity", ImGuiTableColumnFlags_WidthStretch, 1.2f);
    ImGui::TableSetupColumn("emotion", ImGuiTableColumnFlags_WidthStretch, 1.0f);
    ImGui::TableSetupColumn("blend with", ImGuiTableColumnFlags_WidthStretch, 1.0f);
    ImGui::TableSetupColumn("mix", ImGuiTableColumnFlags_WidthStretch, 0.7f);
  }
  ImGui::TableSetupColumn("seconds", ImGuiTableColumnFlags_WidthStretch, 0.7f);
  ImGui::TableSetupColumn("into next", ImGuiTableColumnFlags_WidthStretch, 0.8f);
  ImGui::TableSetupColumn("order", ImGuiTableColumnFlags_WidthFixed, px(72));
  ImGui::TableHeadersRow();
  for (int i = 0; i < n; ++i) {
    ImGui::PushID(i);
    ImGui::TableNextRow();
    SegmentView seg = s.segments[i];
    bool changed = false, merge = false;
    ImGui::TableNextColumn();
    // The row's number seeks to the segment's start; the one playing is lit.
    char num[16];
    std::snprintf(num, sizeof num, "%d", i + 1);
    if (i == current) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.75f, 0.3f, 1));
    if (ImGui::Selectable(num, i == current) && s.playing && i < static_cast<int>(s.starts.size()))
      out.push_back(cmd::Seek{s.starts[i]});
    if (i == current) ImGui::PopStyleColor();
    if (labelled) {
      ImGui::TableNextColumn();
      changed |= label_combo("##activity", m.activities, seg.activity, true);
      ImGui::TableNextColumn();
      changed |= label_combo("##emotion", m.emotions, seg.emotion_a, true);
      ImGui::TableNextColumn();
      changed |= label_combo("##blend", m.emotions, seg.emotion_b, true);
      ImGui::TableNextColumn();
      ImGui::SetNextItemWidth(-FLT_MIN);
      if (ImGui::SliderFloat("##mix", &seg.mix, 0.0f, 1.0f, "%.2f")) {
        changed = true;
        merge = dragging();
      }
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("0: all the emotion, 1: all the blend's.");
    }
    ImGui::TableNextColumn();
    ImGui::SetNextItemWidth(-FLT_MIN);
    if (ImGui::DragFloat("##seconds", &seg.seconds, 0.05f, 0.1f, 600.0f, "%.1f s",
                         ImGuiSliderFlags_AlwaysClamp)) {
      changed = true;
      merge = dragging();
    }
    ImGui::TableNextColumn();
    // The cross-fade into the next segment: the sequence's transition until
    // this row's is set (dragged or typed); the last row has none.
    if (i + 1 < n) {
      const bool own = seg.transition >= 0;
      float t = own ? seg.transition : s.transition_s;
      ImGui::SetNextItemWidth(-FLT_MIN);
      if (ImGui::DragFloat("##into", &t, 0.01f, 0.0f, 10.0f, own ? "%.2f s" : "(%.2f s)",
                           ImGuiSliderFlags_AlwaysClamp)) {
        seg.transition = t;
        changed = true;
        merge = dragging();
      }
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip(own ? "This segment's cross-fade into the next (0: a cut). Right-click: back to the "
                                "sequence's transition."
                              : "(In brackets) the sequence's transition; drag to give this segment its own.");
      if (own && ImGui::IsItemClicked(ImGuiMouseButton_Right)) {
        seg.transition = -1;
        changed = true;
      }
    }
    ImGui::TableNextColumn();
    ImGui::BeginDisabled(i == 0);
    if (ImGui::ArrowButton("up", ImGuiDir_Up)) out.push_back(cmd::MoveSegment{i, -1});
    ImGui::EndDisabled();
    ImGui::SameLine(0, 2);
    ImGui::BeginDisabled(i + 1 == n);
    if (ImGui::ArrowButton("down", ImGuiDir_Down)) out.push_back(cmd::MoveSegment{i, +1});
    ImGui::EndDisabled();
    ImGui::SameLine(0, 2);
    if (ImGui::Button("x")) out.push_back(cmd::RemoveSegment{i});
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("Remove this segment");
    if (changed) out.push_back(cmd::EditSegment{i, seg, merge});
    ImGui::PopID();
  }
  ImGui::EndTable();
}

}  // namespace saae::ui
