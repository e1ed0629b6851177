#include "ui/damage.h"

#include <imgui.h>

#include <algorithm>
#include <cstring>

namespace saae::ui {

namespace {

// FNV-1a over raw bytes: cheap, and a false "unchanged" needs a collision.
std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

std::uint64_t hash_list(const ImDrawList& l, int order) {
  std::uint64_t h = 1469598103934665603ull;
  h = fnv(h, &order, sizeof order);
  h = fnv(h, l.VtxBuffer.Data, static_cast<std::size_t>(l.VtxBuffer.Size) * sizeof(ImDrawVert));
  h = fnv(h, l.IdxBuffer.Data, static_cast<std::size_t>(l.IdxBuffer.Size) * sizeof(ImDrawIdx));
  for (const ImDrawCmd& c : l.CmdBuffer) {
    h = fnv(h, &c.ClipRect, sizeof c.ClipRect);
    h = fnv(h, &c.TextureId, sizeof c.TextureId);
    h = fnv(h, &c.VtxOffset, sizeof c.VtxOffset);
    h = fnv(h, &c.IdxOffset, sizeof c.IdxOffset);
    h = fnv(h, &c.ElemCount, sizeof c.ElemCount);
  }
  return h;
}

Rect bounds(const ImDrawList& l) {
  if (l.VtxBuffer.Size == 0) return {};
  float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
  for (const ImDrawVert& v : l.VtxBuffer) {
    x0 = std::min(x0, v.pos.x);
    y0 = std::min(y0, v.pos.y);
    x1 = std::max(x1, v.pos.x);
    y1 = std::max(y1, v.pos.y);
  }
  // One pixel of margin for anti-aliased fringes.
  return {x0 - 1, y0 - 1, x1 - x0 + 2, y1 - y0 + 2};
}

Rect clip(Rect r, float w, float h) {
  const float x0 = std::max(r.x, 0.0f), y0 = std::max(r.y, 0.0f);
  const float x1 = std::min(r.x + r.w, w), y1 = std::min(r.y + r.h, h);
  return {x0, y0, std::max(0.0f, x1 - x0), std::max(0.0f, y1 - y0)};
}

}  // namespace

bool overlaps(const Rect& a, const Rect& b) {
  return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

namespace {

float area(const Rect& r) { return r.w * r.h; }

// The parts of r outside e (which it overlaps): up to four bands.
std::vector<Rect> subtract(const Rect& r, const Rect& e) {
  std::vector<Rect> out;
  const float top = std::max(r.y, e.y), bottom = std::min(r.y + r.h, e.y + e.h);
  if (e.y > r.y) out.push_back({r.x, r.y, r.w, e.y - r.y});
  if (e.y + e.h < r.y + r.h) out.push_back({r.x, e.y + e.h, r.w, r.y + r.h - (e.y + e.h)});
  if (e.x > r.x) out.push_back({r.x, top, e.x - r.x, bottom - top});
  if (e.x + e.w < r.x + r.w) out.push_back({e.x + e.w, top, r.x + r.w - (e.x + e.w), bottom - top});
  return out;
}

}  // namespace

void add_rect(std::vector<Rect>& rects, Rect r) {
  if (r.w <= 0 || r.h <= 0) return;
  // The rectangles stay disjoint, because each is repainted on its own and
  // ImGui's translucent pixels would blend twice where two overlapped. Two
  // that overlap become their bounding box when that repaints little extra;
  // otherwise (a tall panel touching a wide strip, whose box would cover the
  // 3D view) r is cut into the parts outside the other.
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const Rect e = rects[i];
    if (!overlaps(e, r)) continue;
    const float x0 = std::min(r.x, e.x), y0 = std::min(r.y, e.y);
    const float x1 = std::max(r.x + r.w, e.x + e.w), y1 = std::max(r.y + r.h, e.y + e.h);
    const Rect box{x0, y0, x1 - x0, y1 - y0};
    const float ix = std::min(r.x + r.w, e.x + e.w) - std::max(r.x, e.x);
    const float iy = std::min(r.y + r.h, e.y + e.h) - std::max(r.y, e.y);
    const float waste = area(box) - (area(e) + area(r) - ix * iy);
    if (waste <= std::max(0.25f * area(box), 64.0f * 64.0f)) {
      rects.erase(rects.begin() + static_cast<long>(i));
      add_rect(rects, box);  // the box may overlap others in turn
    } else {
      for (const Rect& piece : subtract(r, e)) add_rect(rects, piece);
    }
    return;
  }
  rects.push_back(r);
}

std::vector<Rect> damaged_rects(DamageTracker& t, const ImDrawData& draw, float w, float h) {
  std::vector<DamageTracker::Entry> now;
  for (int i = 0; i < draw.CmdListsCount; ++i) {
    const ImDrawList& l = *draw.CmdLists[i];
    now.push_back({l._OwnerName ? l._OwnerName : "", hash_list(l, i), bounds(l)});
  }
  std::vector<Rect> out;
  if (t.first) {
    t.first = false;
    add_rect(out, {0, 0, w, h});
  } else {
    std::vector<bool> matched(t.previous.size(), false);
    for (const auto& e : now) {
      bool same = false;
      for (std::size_t k = 0; k < t.previous.size(); ++k)
        if (!matched[k] && t.previous[k].owner == e.owner && t.previous[k].hash == e.hash) {
          matched[k] = same = true;
          break;
        }
      if (!same) add_rect(out, clip(e.box, w, h));
    }
    // What is gone (or changed) must be repainted where it was.
    for (std::size_t k = 0; k < t.previous.size(); ++k)
      if (!matched[k]) add_rect(out, clip(t.previous[k].box, w, h));
  }
  t.previous = std::move(now);
  return out;
}

}  // namespace saae::ui
