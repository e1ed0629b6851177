// ui/soft_raster.h: draws ImGui's draw data into an RGBA image on the CPU.
//
// Headless runs have no GL context, yet a screenshot of a headless frame is
// what lets tests and CI look at the studio's panels. ImGui's output is only
// textured, vertex-coloured triangles with clip rectangles, so a small
// rasteriser reproduces it exactly enough: pixel centres, the top-left fill
// rule (shared edges are not blended twice), nearest texel of the font atlas,
// straight alpha blending as ImGui's own backends do.
#pragma once

#include <cstdint>
#include <vector>

struct ImDrawData;

namespace saae::ui {

struct RgbaImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // top-down rows, 4 bytes per pixel
};

// Rasterises `draw` over `target` (already sized and cleared by the caller).
// Triangles whose texture is not the font atlas are drawn untextured.
void rasterise(const ImDrawData& draw, const RgbaImage& font_atlas, const void* font_texture_id, RgbaImage& target);

}  // namespace saae::ui
