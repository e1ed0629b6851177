// The Timeline and Export panels, the keyboard shortcuts and the viewport's
// mouse camera: the controls of what is playing.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>

#include "ui/keys.h"
#include "ui/panels.h"
#include "ui/panels/flow.h"
#include "ui/ui_scale.h"

namespace saae::ui {

void key::install_key_map(ImGuiIO& io) {
  io.KeyMap[ImGuiKey_Tab] = 258;
  io.KeyMap[ImGuiKey_LeftArrow] = Left;
  io.KeyMap[ImGuiKey_RightArrow] = Right;
  io.KeyMap[ImGuiKey_UpArrow] = Up;
  io.KeyMap[ImGuiKey_DownArrow] = Down;
  io.KeyMap[ImGuiKey_Backspace] = 259;
  io.KeyMap[ImGuiKey_Delete] = 261;
  io.KeyMap[ImGuiKey_Enter] = 257;
  io.KeyMap[ImGuiKey_Escape] = 256;
  io.KeyMap[ImGuiKey_Space] = Space;
  io.KeyMap[ImGuiKey_A] = 'A';
  io.KeyMap[ImGuiKey_C] = 'C';
  io.KeyMap[ImGuiKey_V] = 'V';
  io.KeyMap[ImGuiKey_X] = 'X';
  io.KeyMap[ImGuiKey_Y] = 'Y';
  io.KeyMap[ImGuiKey_Z] = 'Z';
}

void timeline_panel(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const PlaybackView& p = view.play;
  if (!p.has_motion) {
    ImGui::TextDisabled("Nothing to play yet: pick a clip in the Data panel, or generate one.");
    return;
  }
  // One row of controls where the panel is wide enough; past its edge they
  // wrap onto the next row rather than run off it.
  if (ImGui::Button(p.playing ? "Pause" : "Play", ImVec2(px(60), 0)))
    out.push_back(cmd::Play{!p.playing});
  flow(ImGui::GetFrameHeight());
  if (ImGui::ArrowButton("back", ImGuiDir_Left)) out.push_back(cmd::StepFrames{-1});
  flow(ImGui::GetFrameHeight());
  if (ImGui::ArrowButton("fwd", ImGuiDir_Right)) out.push_back(cmd::StepFrames{+1});
  flow(checkbox_width("loop"));
  bool loop = p.loop;
  if (ImGui::Checkbox("loop", &loop)) out.push_back(cmd::SetLoop{loop});
  flow(labelled_width(px(110), "speed"));
  float speed = p.speed;
  ImGui::SetNextItemWidth(px(110));
  if (ImGui::SliderFloat("speed", &speed, 0.1f, 4.0f, "%.2fx", ImGuiSliderFlags_Logarithmic))
    out.push_back(cmd::SetSpeed{std::clamp(speed, 0.1f, 4.0f)});
  flow(checkbox_width("follow"));
  ImGui::Checkbox("follow", &ui.camera.follow);
  flow(checkbox_width("planted feet"));
  bool lock = ui.foot_lock;
  if (ImGui::Checkbox("planted feet", &lock)) out.push_back(cmd::SetFootLock{lock});
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "Foot locking on generated clips: feet in contact hold still. Off shows the model's raw "
        "output.");
  flow(checkbox_width("detail"));
  bool detail = ui.detail;
  if (ImGui::Checkbox("detail", &detail)) out.push_back(cmd::SetDetail{detail});
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "The fast shake and tremor of the training clips that the model's decoder leaves out, "
        "sampled into generated clips where the model file has it (saae detail). Off shows the "
        "decoder's mean.");
  if (p.has_reference) {
    flow(checkbox_width("original beside it"));
    ImGui::Checkbox("original beside it", &ui.side_by_side);
  }
  ImGui::Text("frame %4d / %d  %5.2f s", p.frame + 1, p.frames, p.frame / std::max(p.fps, 1.0f));
  ImGui::SameLine();
  int frame = p.frame;
  ImGui::SetNextItemWidth(-1);
  // The slider's text is a printf format: each '%' of the title (a blend's
  // "+ 64% neutral", a file named so) is doubled, or printf would take it for
  // a conversion ("% n" aborted the studio, "%s" reads a pointer never passed).
  std::string format;
  for (char ch : p.title) format += ch == '%' ? std::string("%%") : std::string(1, ch);
  if (ImGui::SliderInt("##scrub", &frame, 0, std::max(p.frames - 1, 0), format.c_str())) out.push_back(cmd::Seek{frame});
}

void export_panel(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const ExportView& e = view.exporting;
  if (!view.play.has_motion) {
    ImGui::TextDisabled("Generate or pick a clip to export it.");
    return;
  }
  ImGui::SetNextItemWidth(-px(70));
  ImGui::InputText("file", &ui.export_path);
  if (view.sequence.playing) {
    // A sequence is as long as its segments.
    ImGui::Text("the sequence, %.1f s", view.play.frames / std::max(view.play.fps, 1.0f));
  } else {
    ImGui::SetNextItemWidth(px(80));
    ImGui::InputFloat("seconds", &ui.export_seconds, 0, 0, "%.1f");
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Length of a generated clip: it plays and exports this long (0: one model window). "
                        "A dataset clip exports this much of it (0: all).");
    if (!(ui.export_seconds >= 0 && ui.export_seconds <= 36000)) ui.export_seconds = 10;
    // The clip that plays is decoded again once the length is typed, not on every key.
    if (ImGui::IsItemDeactivatedAfterEdit()) out.push_back(cmd::SetClipSeconds{ui.export_seconds});
    flow(checkbox_width("loop clip"));
    bool loop = ui.loop_clip;
    if (ImGui::Checkbox("loop clip", &loop)) out.push_back(cmd::SetLoopClip{loop});
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "A generated clip whose last frame flows into its first, for game loops (saae generate "
          "--loop).");
  }
  flow(labelled_width(px(60), "fps"));
  ImGui::SetNextItemWidth(px(60));
  ImGui::InputFloat("fps", &ui.export_fps, 0, 0, "%.0f");
  if (!(ui.export_fps >= 1 && ui.export_fps <= 1000)) ui.export_fps = view.play.fps > 0 ? view.play.fps : 30;
  const int export_frames = static_cast<int>(std::lround(ui.export_seconds * ui.export_fps));
  if (ImGui::Button("Export BVH (Ctrl+E)"))
    out.push_back(cmd::ExportBvh{ui.export_path, export_frames, ui.export_fps});
  flow(button_width("Export glTF (.glb)"));
  ImGui::BeginDisabled(!e.gltf_available);
  if (ImGui::Button("Export glTF (.glb)")) out.push_back(cmd::ExportGltf{ui.export_path, export_frames, ui.export_fps});
  ImGui::EndDisabled();
  // A preview video of the same length and rate, to show someone the result.
  // The video's file, with what it is said before it.
  ImGui::TextUnformatted("video");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(-button_width("Export video") - ImGui::GetStyle().ItemSpacing.x);
  ImGui::InputText("##video", &ui.video_path);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(e.ffmpeg_available ? "A .mp4 (H.264, through ffmpeg) or an animated .gif, captioned with the labels."
                                         : "ffmpeg is not installed (Debian's package ffmpeg): .gif works, .mp4 needs it.");
  ImGui::SameLine();
  if (e.video_progress >= 0) {
    if (ImGui::Button("Cancel")) out.push_back(cmd::CancelVideo{});
    ImGui::ProgressBar(e.video_progress, ImVec2(-1, 0));
  } else if (ImGui::Button("Export video")) {
    out.push_back(cmd::ExportVideo{ui.video_path, ui.export_seconds, ui.export_fps});
  }
  if (!e.error.empty())
    ImGui::TextColored(ImVec4(1, 0.4f, 0.35f, 1), "%s", e.error.c_str());
  else if (!e.last_path.empty())
    ImGui::TextColored(ImVec4(0.55f, 0.85f, 0.55f, 1), "wrote %s", e.last_path.c_str());
}

void shortcuts(const StudioView& view, UiState& ui, std::vector<Command>& out) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  if (ImGui::IsKeyPressed(io.KeyMap[ImGuiKey_Space], false) && view.play.has_motion)
    out.push_back(cmd::Play{!view.play.playing});
  if (ImGui::IsKeyPressed(io.KeyMap[ImGuiKey_LeftArrow])) out.push_back(cmd::StepFrames{-1});
  if (ImGui::IsKeyPressed(io.KeyMap[ImGuiKey_RightArrow])) out.push_back(cmd::StepFrames{+1});
  if (io.KeyCtrl && ImGui::IsKeyPressed(io.KeyMap[ImGuiKey_Z], false)) {
    if (io.KeyShift ? view.edit.can_redo : view.edit.can_undo) out.push_back(io.KeyShift ? Command{cmd::Redo{}} : Command{cmd::Undo{}});
  } else if (io.KeyCtrl && ImGui::IsKeyPressed(io.KeyMap[ImGuiKey_Y], false)) {
    if (view.edit.can_redo) out.push_back(cmd::Redo{});
  } else if (io.KeyCtrl && ImGui::IsKeyPressed(key::S, false)) {
    if (view.model.loaded) out.push_back(cmd::SaveModel{ui.model_path});
  } else if (io.KeyCtrl && ImGui::IsKeyPressed(key::E, false)) {
    if (view.play.has_motion)
      out.push_back(cmd::ExportBvh{ui.export_path, static_cast<int>(std::lround(ui.export_seconds * ui.export_fps)),
                                   ui.export_fps});
  } else if (!io.KeyCtrl && ImGui::IsKeyPressed(key::R, false) && view.model.loaded) {
    out.push_back(cmd::Randomise{ui.seed});
    ++ui.seed;
  }
}

void viewport_input(UiState& ui) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureMouse) return;
  CameraState& c = ui.camera;
  // Drags are scaled by the display height, so a drag across the view moves
  // the scene about as far as the mouse went, at any window size.
  const float k = 1.5f * c.zoom / std::max(io.DisplaySize.y, 1.0f);
  const bool pan = ImGui::IsMouseDown(ImGuiMouseButton_Middle) || (ImGui::IsMouseDown(ImGuiMouseButton_Left) && io.KeyShift);
  if (pan && (io.MouseDelta.x != 0 || io.MouseDelta.y != 0)) {
    // The camera's right vector on the ground for this yaw: dragging right
    // moves the scene right, i.e. the target left.
    const float yaw = c.yaw_deg * 3.14159265f / 180.0f;
    c.pan[0] -= std::cos(yaw) * io.MouseDelta.x * k;
    c.pan[2] += std::sin(yaw) * io.MouseDelta.x * k;
    c.pan[1] += io.MouseDelta.y * k;
  } else if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
    c.yaw_deg = std::fmod(c.yaw_deg - io.MouseDelta.x * 0.4f, 360.0f);
    c.pitch_deg = std::clamp(c.pitch_deg + io.MouseDelta.y * 0.3f, -5.0f, 85.0f);
  }
  if (io.MouseWheel != 0) c.zoom = std::clamp(c.zoom * std::pow(0.88f, io.MouseWheel), 0.1f, 20.0f);
  if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) c = CameraState{.follow = c.follow};
}

}  // namespace saae::ui
