// ui/panels.h: the studio's panels, each a free function that draws one
// ImGui window from a StudioView, edits the UiState it owns and appends
// Commands for the App to apply after the frame.
//
// Panels never block, never read files and never touch the model: that is
// what lets the tests run them headless (font atlas built, DisplaySize set,
// synthetic mouse and keys) and check the commands they emit. studio_frame()
// places the windows from ui/layout.h: from the window's size until the user
// moves one, after which imgui.ini remembers where the user put them.
#pragma once

#include <vector>

#include "ui/layout.h"
#include "ui/studio_state.h"

namespace saae::ui {

void data_panel(const StudioView& view, UiState& ui, std::vector<Command>& out);
void training_panel(const StudioView& view, UiState& ui, std::vector<Command>& out);
void generate_panel(const StudioView& view, UiState& ui, std::vector<Command>& out);
void latent_map_panel(const StudioView& view, UiState& ui, std::vector<Command>& out);
void timeline_panel(const StudioView& view, UiState& ui, std::vector<Command>& out);
// The sequence on the timeline: segments to add, edit, reorder and play as one clip.
void sequence_panel(const StudioView& view, UiState& ui, std::vector<Command>& out);
void export_panel(const StudioView& view, UiState& ui, std::vector<Command>& out);
// The Compare view's toggles: which characters, side by side or overlaid,
// foot contacts and trails (a small window in the viewport's corner).
void compare_panel(const StudioView& view, UiState& ui, std::vector<Command>& out);
// Keyboard shortcuts (space, arrows, R, Ctrl+S, Ctrl+E), ignored while a
// text field has the keyboard.
void shortcuts(const StudioView& view, UiState& ui, std::vector<Command>& out);
// Orbit (left drag), pan (middle or shift+left drag) and zoom (wheel) of the
// camera from the mouse over the viewport, i.e. where no window is.
void viewport_input(UiState& ui);

// Draws one panel into the current window (or tab).
void draw_panel(Panel panel, const StudioView& view, UiState& ui, std::vector<Command>& out);

// The question asked before the studio closes on work in no file (a modal:
// Save / Discard / Cancel, and Keep the run while training), and Ctrl+Q.
void quit_dialog(const StudioView& view, UiState& ui, std::vector<Command>& out);

// One whole studio frame of panels, between ImGui::NewFrame and Render: the
// layout for ImGui's display size at ui.layout.scale, each slot a window.
void studio_frame(const StudioView& view, UiState& ui, std::vector<Command>& out);

}  // namespace saae::ui
