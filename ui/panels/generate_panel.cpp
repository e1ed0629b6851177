// The Generate panel: labels (activity, an emotion, optionally blended with a
// second one), the latent code (sliders along the principal axes of the
// training codes, or raw z), Randomise / Reset / seed, encoding the selected
// clip, restyling it to another emotion, and interpolating two stored codes.
// Every change emits a command at once; the App re-decodes in the same frame.
#include <imgui.h>

#include <algorithm>
#include <cstdio>

#include "ui/latent_math.h"
#include "ui/panels.h"
#include "ui/panels/flow.h"
#include "ui/panels/label_combo.h"
#include "ui/ui_scale.h"

namespace saae::ui {

namespace {

// The last item is held and was already held last frame: a change now
// continues a drag rather than starting one.
bool dragging() { return ImGui::IsItemActive() && !ImGui::IsItemActivated(); }

float st_inner() {
  return ImGui::GetStyle().ItemInnerSpacing.x;
}

void labels(const StudioView& view, std::vector<Command>& out) {
  const ModelView& m = view.model;
  const GenerateView& g = view.gen;
  if (m.activities.empty() && m.emotions.empty()) {
    ImGui::TextDisabled("This model has no labels (unconditional): shape motion with z alone.");
    return;
  }
  cmd::SetLabels next{g.activity, g.emotion_a, g.emotion_b, g.emotion_mix};
  bool changed = false;
  // Two controls a row, each with its name beside it: the activity and the
  // emotion, then the emotion to blend in and how much of it.
  const ImGuiStyle& st = ImGui::GetStyle();
  const float half = (ImGui::GetContentRegionAvail().x - st.ItemSpacing.x) * 0.5f;
  auto width_for = [&](const char* label) {
    return std::max(half - ImGui::CalcTextSize(label).x - st.ItemInnerSpacing.x, px(40));
  };
  ImGui::SetNextItemWidth(width_for("activity"));
  changed |= label_combo("activity", m.activities, next.activity);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(width_for("emotion"));
  changed |= label_combo("emotion", m.emotions, next.emotion_a);
  ImGui::SetNextItemWidth(width_for("blend with"));
  changed |= label_combo("blend with", m.emotions, next.emotion_b);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("A second emotion to blend into the first.");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(half);
  const bool mixed = ImGui::SliderFloat("##blend", &next.mix, 0.0f, 1.0f, "blend %.2f");
  // A drag of the blend is one undo step: its later frames merge into the first.
  if (mixed) next.merge = dragging();
  changed |= mixed;
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("0: all the first emotion, 1: all the second (a fractional one-hot mix).");
  if (changed) out.push_back(next);
}

void latent_sliders(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const ModelView& m = view.model;
  const std::vector<float>& z = view.gen.z;
  int mode = static_cast<int>(ui.slider_mode);
  ImGui::RadioButton("principal axes", &mode, 0);
  flow(checkbox_width("raw z"));
  ImGui::RadioButton("raw z", &mode, 1);
  ui.slider_mode = static_cast<SliderMode>(mode);
  const bool have_axes = !m.pc_axes.empty();
  if (ui.slider_mode == SliderMode::Principal && !have_axes) {
    ImGui::TextDisabled("Principal axes appear once the model has codes of training clips.");
    return;
  }
  // Room for every slider up to eight, leaving the rows below visible.
  const float rows = static_cast<float>(std::min<std::size_t>(8, ui.slider_mode == SliderMode::Principal ? m.pc_axes.size() : z.size()));
  const float h = std::min(ImGui::GetContentRegionAvail().y - 4.3f * ImGui::GetFrameHeightWithSpacing(),
                           ImGui::GetFrameHeightWithSpacing() * rows + 8);
  if (!ImGui::BeginChild("sliders", ImVec2(0, std::max(h, 60.0f)), true)) {
    ImGui::EndChild();
    return;
  }
  if (ui.slider_mode == SliderMode::Principal) {
    const std::vector<float> coords = project_on_axes(z, m.pc_mean, m.pc_axes);
    for (int k = 0; k < static_cast<int>(m.pc_axes.size()); ++k) {
      const float sd = k < static_cast<int>(m.pc_sd.size()) && m.pc_sd[k] > 1e-6f ? m.pc_sd[k] : 1.0f;
      float v = coords[k] / sd;  // in standard deviations of the training codes
      char label[16];
      std::snprintf(label, sizeof label, "PC %d", k + 1);
      ImGui::SetNextItemWidth(-px(60));
      if (ImGui::SliderFloat(label, &v, -3.0f, 3.0f, "%+.2f sd"))
        out.push_back(cmd::SetZ{set_axis_coordinate(z, m.pc_mean, m.pc_axes, k, v * sd), dragging()});
    }
  } else {
    for (int i = 0; i < static_cast<int>(z.size()); ++i) {
      float v = z[i];
      char label[16];
      std::snprintf(label, sizeof label, "z %d", i);
      ImGui::SetNextItemWidth(-px(60));
      if (ImGui::SliderFloat(label, &v, -3.0f, 3.0f, "%+.2f")) {
        std::vector<float> next = z;
        next[i] = v;
        out.push_back(cmd::SetZ{std::move(next), dragging()});
      }
    }
  }
  ImGui::EndChild();
}

}  // namespace

void generate_panel(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const ModelView& m = view.model;
  const GenerateView& g = view.gen;
  if (!m.loaded) {
    ImGui::TextWrapped("No model yet. Start training in the Training panel (or load a model file); "
                       "you can generate as soon as the first snapshot arrives.");
    return;
  }
  ImGui::Text("%s, latent %d", model_kind_name(m.kind), m.latent);
  labels(view, out);

  if (ImGui::Button("Randomise (R)")) {
    out.push_back(cmd::Randomise{ui.seed});
    ++ui.seed;
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Sample z from the prior with this seed (then the seed moves on).");
  flow(button_width("Reset"));
  if (ImGui::Button("Reset")) out.push_back(cmd::ResetZ{});
  flow(labelled_width(px(90), "seed"));
  ImGui::SetNextItemWidth(-ImGui::CalcTextSize("seed").x - st_inner());
  ImGui::InputScalar("seed", ImGuiDataType_U64, &ui.seed);
  latent_sliders(view, ui, out);

  // The selected clip: encode it, or restyle it to another emotion.
  const int clip = view.data.selected_clip;
  const bool have_clip = clip >= 0 && clip < static_cast<int>(view.data.clips.size());
  ImGui::BeginDisabled(!have_clip);
  if (ImGui::Button("Encode clip")) out.push_back(cmd::EncodeClip{clip});
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Set z to the code of the clip selected in the Data panel.");
  if (!m.emotions.empty()) {
    flow(button_width("Restyle as") + px(90));
    if (ImGui::Button("Restyle as")) out.push_back(cmd::Restyle{clip, ui.restyle_emotion});
    ImGui::SameLine();
    ImGui::SetNextItemWidth(-1);
    label_combo("##restyle", m.emotions, ui.restyle_emotion);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("The emotion Restyle as gives the clip.");
  }
  ImGui::EndDisabled();
  if (!have_clip) ImGui::TextDisabled("Select a clip in the Data panel to encode or restyle it.");

  // Interpolation between two stored codes.
  if (ImGui::Button("Store as A")) out.push_back(cmd::StoreCode{0});
  flow(button_width("Store as B"));
  if (ImGui::Button("Store as B")) out.push_back(cmd::StoreCode{1});
  flow(px(90));
  const bool both = !g.stored[0].empty() && !g.stored[1].empty();
  ImGui::BeginDisabled(!both);
  ImGui::SetNextItemWidth(-1);
  if (ImGui::SliderFloat("##interp", &ui.interpolate_t, 0.0f, 1.0f, "A %.2f B"))
    out.push_back(cmd::Interpolate{ui.interpolate_t, dragging()});
  ImGui::EndDisabled();
  if (!g.origin.empty()) ImGui::TextDisabled("showing: %s", g.origin.c_str());
  if (!g.error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.35f, 1), "%s", g.error.c_str());
}

}  // namespace saae::ui
