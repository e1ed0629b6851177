#include "ui/soft_raster.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>

namespace saae::ui {

namespace {

struct Texel {
  float r, g, b, a;
};

Texel sample(const RgbaImage* tex, float u, float v) {
  if (!tex || tex->width == 0) return {1, 1, 1, 1};
  const int x = std::clamp(static_cast<int>(u * tex->width), 0, tex->width - 1);
  const int y = std::clamp(static_cast<int>(v * tex->height), 0, tex->height - 1);
  const std::uint8_t* p = &tex->pixels[(static_cast<std::size_t>(y) * tex->width + x) * 4];
  return {p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f, p[3] / 255.0f};
}

void triangle(const ImDrawVert& a, const ImDrawVert& b, const ImDrawVert& c, const ImVec4& clip,
              const RgbaImage* tex, RgbaImage& out) {
  // Signed area; ImGui emits both windings, so orient every triangle the same way.
  auto edge = [](const ImVec2& p, const ImVec2& q, float x, float y) {
    return (q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x);
  };
  const ImDrawVert* v0 = &a;
  const ImDrawVert* v1 = &b;
  const ImDrawVert* v2 = &c;
  float area = edge(v0->pos, v1->pos, v2->pos.x, v2->pos.y);
  if (std::fabs(area) < 1e-8f) return;
  if (area < 0) {
    std::swap(v1, v2);
    area = -area;
  }
  const float x0 = std::max({clip.x, 0.0f, std::min({v0->pos.x, v1->pos.x, v2->pos.x})});
  const float y0 = std::max({clip.y, 0.0f, std::min({v0->pos.y, v1->pos.y, v2->pos.y})});
  const float x1 = std::min({clip.z, static_cast<float>(out.width), std::max({v0->pos.x, v1->pos.x, v2->pos.x})});
  const float y1 = std::min({clip.w, static_cast<float>(out.height), std::max({v0->pos.y, v1->pos.y, v2->pos.y})});
  if (x0 >= x1 || y0 >= y1) return;
  // Top-left rule (y down): an edge owns the pixels exactly on it if it is a
  // top edge (horizontal, pointing right) or a left edge (pointing up).
  auto owns = [](const ImVec2& p, const ImVec2& q) { return (p.y == q.y && q.x > p.x) || q.y < p.y; };
  const bool own0 = owns(v1->pos, v2->pos), own1 = owns(v2->pos, v0->pos), own2 = owns(v0->pos, v1->pos);
  auto unpack = [](ImU32 col) {
    return Texel{((col >> IM_COL32_R_SHIFT) & 0xFF) / 255.0f, ((col >> IM_COL32_G_SHIFT) & 0xFF) / 255.0f,
                 ((col >> IM_COL32_B_SHIFT) & 0xFF) / 255.0f, ((col >> IM_COL32_A_SHIFT) & 0xFF) / 255.0f};
  };
  const Texel c0 = unpack(v0->col), c1 = unpack(v1->col), c2 = unpack(v2->col);
  for (int y = static_cast<int>(y0); y < static_cast<int>(std::ceil(y1)); ++y) {
    const float py = y + 0.5f;
    for (int x = static_cast<int>(x0); x < static_cast<int>(std::ceil(x1)); ++x) {
      const float px = x + 0.5f;
      const float w0 = edge(v1->pos, v2->pos, px, py), w1 = edge(v2->pos, v0->pos, px, py),
                  w2 = edge(v0->pos, v1->pos, px, py);
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      if ((w0 == 0 && !own0) || (w1 == 0 && !own1) || (w2 == 0 && !own2)) continue;
      const float l0 = w0 / area, l1 = w1 / area, l2 = w2 / area;
      const Texel t = sample(tex, l0 * v0->uv.x + l1 * v1->uv.x + l2 * v2->uv.x, l0 * v0->uv.y + l1 * v1->uv.y + l2 * v2->uv.y);
      const float sr = (l0 * c0.r + l1 * c1.r + l2 * c2.r) * t.r, sg = (l0 * c0.g + l1 * c1.g + l2 * c2.g) * t.g,
                  sb = (l0 * c0.b + l1 * c1.b + l2 * c2.b) * t.b, sa = (l0 * c0.a + l1 * c1.a + l2 * c2.a) * t.a;
      if (sa <= 0) continue;
      std::uint8_t* d = &out.pixels[(static_cast<std::size_t>(y) * out.width + x) * 4];
      auto blend = [&](std::uint8_t& dst, float src) {
        dst = static_cast<std::uint8_t>(std::clamp(src * 255.0f * sa + dst * (1 - sa) + 0.5f, 0.0f, 255.0f));
      };
      blend(d[0], sr);
      blend(d[1], sg);
      blend(d[2], sb);
      d[3] = 255;
    }
  }
}

}  // namespace

void rasterise(const ImDrawData& draw, const RgbaImage& font_atlas, const void* font_texture_id, RgbaImage& target) {
  const ImVec2 off = draw.DisplayPos;
  for (int n = 0; n < draw.CmdListsCount; ++n) {
    const ImDrawList* list = draw.CmdLists[n];
    for (const ImDrawCmd& cmd : list->CmdBuffer) {
      if (cmd.UserCallback) continue;  // no backend callbacks headless
      const ImVec4 clip(cmd.ClipRect.x - off.x, cmd.ClipRect.y - off.y, cmd.ClipRect.z - off.x, cmd.ClipRect.w - off.y);
      const RgbaImage* tex = cmd.TextureId == font_texture_id ? &font_atlas : nullptr;
      for (unsigned i = 0; i + 2 < cmd.ElemCount; i += 3) {
        const ImDrawIdx* idx = list->IdxBuffer.Data + cmd.IdxOffset + i;
        ImDrawVert v[3];
        for (int k = 0; k < 3; ++k) {
          v[k] = list->VtxBuffer[static_cast<int>(cmd.VtxOffset + idx[k])];
          v[k].pos.x -= off.x;
          v[k].pos.y -= off.y;
        }
        triangle(v[0], v[1], v[2], clip, tex, target);
      }
    }
  }
}

}  // namespace saae::ui
