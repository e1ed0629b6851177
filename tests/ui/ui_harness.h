// tests/ui/ui_harness.h: runs ImGui frames headless for panel tests.
//
// A fresh ImGui context with its font atlas built, a fixed display size and
// no ini file; each frame sets the synthetic mouse and keys first (ImGui
// 1.86 reads io.MousePos, io.MouseDown[] and io.KeysDown[] directly) and
// draws the panel in one window at a known place.
#pragma once

#include <imgui.h>

#include <functional>

#include "ui/keys.h"

namespace saae::test {

struct ImGuiHarness {
  ImGuiHarness(float w = 1280, float h = 800) {
    ctx = ImGui::CreateContext();
    ImGui::SetCurrentContext(ctx);  // CreateContext does so only when none is current
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(w, h);
    io.DeltaTime = 1.0f / 60.0f;
    unsigned char* pixels = nullptr;
    int fw = 0, fh = 0;
    io.Fonts->GetTexDataAsRGBA32(&pixels, &fw, &fh);
    io.Fonts->SetTexID(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(1)));
    saae::ui::key::install_key_map(io);
  }
  ~ImGuiHarness() { ImGui::DestroyContext(ctx); }
  ImGuiHarness(const ImGuiHarness&) = delete;
  ImGuiHarness& operator=(const ImGuiHarness&) = delete;

  // One frame with the panel in a window at (x, y) of size (w, h).
  void frame(const std::function<void()>& panel, ImVec2 pos = ImVec2(0, 0), ImVec2 size = ImVec2(420, 420)) {
    ImGui::NewFrame();
    ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
    ImGui::SetNextWindowSize(size, ImGuiCond_Always);
    ImGui::Begin("panel under test");
    panel();
    ImGui::End();
    ImGui::Render();
  }
  // A frame of the whole studio (studio_frame draws its own windows).
  void raw_frame(const std::function<void()>& body) {
    ImGui::NewFrame();
    body();
    ImGui::Render();
  }
  void mouse(float x, float y, bool left_down) {
    ImGuiIO& io = ImGui::GetIO();
    io.MousePos = ImVec2(x, y);
    io.MouseDown[0] = left_down;
  }
  void key(int code, bool down) { ImGui::GetIO().KeysDown[code] = down; }

  ImGuiContext* ctx = nullptr;
};

}  // namespace saae::test
