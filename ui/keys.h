// ui/keys.h: the key codes the studio's shortcuts read.
//
// ImGui 1.86 keeps keyboard state in io.KeysDown[] indexed by the platform's
// own codes, and its named keys stop at A/C/V/X/Y/Z. The studio's platform is
// GLFW, whose codes are ASCII for letters and space, so these are GLFW's
// values, spelled out here so that ui/ and the headless tests need no GLFW
// header. install_key_map() fills io.KeyMap the way the GLFW backend does.
#pragma once

struct ImGuiIO;

namespace saae::ui::key {

constexpr int Space = 32;
constexpr int E = 'E';
constexpr int R = 'R';
constexpr int Q = 'Q';
constexpr int S = 'S';
constexpr int Right = 262;
constexpr int Left = 263;
constexpr int Down = 264;
constexpr int Up = 265;
constexpr int LeftControl = 341;

// io.KeyMap as the GLFW backend sets it (for headless frames).
void install_key_map(ImGuiIO& io);

}  // namespace saae::ui::key
