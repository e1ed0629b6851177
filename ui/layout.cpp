// The layout's arithmetic: proportions of the window, bounded by minimum and
// maximum sizes (in logical pixels, times the scale), in the first
// arrangement that leaves the 3D view half of the window.
#include "ui/layout.h"

#include <algorithm>
#include <cmath>

namespace saae::ui {

const char* panel_title(Panel panel) {
  switch (panel) {
    case Panel::Data:
      return "Data";
    case Panel::Training:
      return "Training";
    case Panel::Generate:
      return "Generate";
    case Panel::LatentMap:
      return "Latent map";
    case Panel::Export:
      return "Export";
    case Panel::Sequence:
      return "Sequence";
    case Panel::Timeline:
      return "Timeline";
  }
  return "?";
}

const char* arrangement_name(Arrangement a) {
  switch (a) {
    case Arrangement::Wide:
      return "wide";
    case Arrangement::Column:
      return "column";
    case Arrangement::Compact:
      return "compact";
  }
  return "?";
}

const Slot* Layout::slot_of(Panel panel) const {
  for (const Slot& s : slots)
    if (std::find(s.panels.begin(), s.panels.end(), panel) != s.panels.end()) return &s;
  return nullptr;
}

Rect Layout::rect_of(Panel panel) const {
  const Slot* s = slot_of(panel);
  return s ? s->rect : Rect{};
}

float font_pixels(float scale) {
  return std::max(6.0f, std::round(13.0f * scale));
}

bool intersects(const Rect& a, const Rect& b) {
  return a.x < b.right() && b.x < a.right() && a.y < b.bottom() && b.y < a.bottom();
}

bool contains(const Rect& outer, const Rect& inner) {
  return inner.x >= outer.x && inner.y >= outer.y && inner.right() <= outer.right() &&
         inner.bottom() <= outer.bottom();
}

namespace {

// ImGui's metrics at a scale, as the studio's style scales them
// (ImGuiStyle::ScaleAllSizes floors each): the frame padding and item
// spacing are 3 px at scale 1 and the window padding 8 px.
struct Metrics {
  float s, font, pad, spacing, window_pad;
  float frame() const { return font + 2 * pad; }  // a button's, a slider's, a title bar's height
  float line() const { return font + spacing; }   // a line of text
  // A window of `rows` rows of controls, with its title bar.
  float window_height(int rows) const {
    return frame() + 2 * window_pad + rows * frame() + (rows - 1) * spacing;
  }
};

Metrics metrics(float s) {
  return {s, font_pixels(s), std::floor(3 * s), std::floor(3 * s), std::floor(8 * s)};
}

float bounded(float v, float lo, float hi) {
  return std::round(std::clamp(v, lo, std::max(lo, hi)));
}

// The Timeline's rows: its first row (play, step, loop, speed and the
// toggles) wraps onto a second below about 760 logical pixels.
float timeline_height(const Metrics& m, float width) {
  return m.window_height(width < 760 * m.s ? 3 : 2);
}

// The caption, legend, controls line and Compare place inside the viewport.
void place_marks(Layout& l, const Metrics& m) {
  const Rect& v = l.viewport;
  const float margin = std::round(10 * m.s), gap = std::round(4 * m.s);
  l.caption = {v.x + margin, v.y + std::round(6 * m.s), std::max(v.w - 2 * margin, 0.0f),
               2 * m.line()};
  l.help = {v.x + margin, v.bottom() - m.line() - std::round(6 * m.s),
            std::max(v.w - 2 * margin, 0.0f), m.line()};
  const float cw = std::round(std::min(270 * m.s, 0.45f * v.w));
  const float cy = l.caption.bottom() + gap;
  l.compare = {v.right() - cw - std::round(6 * m.s), cy, cw, std::max(l.help.y - gap - cy, 0.0f)};
  l.legend = {l.caption.x, l.caption.bottom() + std::round(2 * m.s),
              std::max(l.compare.x - 2 * gap - l.caption.x, 0.0f),
              std::min(6 * m.line(), std::max(l.help.y - gap - l.caption.bottom(), 0.0f))};
}

Layout wide(float W, float H, const Metrics& m) {
  Layout l;
  l.arrangement = Arrangement::Wide;
  const float top = m.frame(), body = H - top, s = m.s;
  const float left = bounded(0.15f * W, 340 * s, 520 * s),
              right = bounded(0.17f * W, 360 * s, 560 * s);
  const float vw = W - left - right;
  const float timeline = timeline_height(m, vw), sequence = bounded(0.17f * body, 120 * s, 260 * s);
  const float data = std::round(0.45f * body);
  const float exporting = bounded(0.18f * body, 150 * s, 240 * s),
              map = bounded(0.3f * body, 180 * s, 420 * s);
  l.slots = {
      {"Data", {Panel::Data}, {0, top, left, data}},
      {"Training", {Panel::Training}, {0, top + data, left, body - data}},
      {"Generate", {Panel::Generate}, {W - right, top, right, body - map - exporting}},
      {"Latent map", {Panel::LatentMap}, {W - right, top + body - map - exporting, right, map}},
      {"Export", {Panel::Export}, {W - right, top + body - exporting, right, exporting}},
      {"Sequence", {Panel::Sequence}, {left, H - timeline - sequence, vw, sequence}},
      {"Timeline", {Panel::Timeline}, {left, H - timeline, vw, timeline}}};
  l.viewport = {left, top, vw, body - timeline - sequence};
  return l;
}

// Column and Compact: one column on the right of `column` pixels.
Layout column(float W, float H, const Metrics& m, bool compact) {
  Layout l;
  l.arrangement = compact ? Arrangement::Compact : Arrangement::Column;
  const float top = m.frame(), body = H - top, s = m.s;
  float col = bounded(0.26f * W, 330 * s, 480 * s);
  if (compact) {
    // The one arrangement that always fits: the column narrows until the
    // view has half the window (with the Timeline's rows at their most).
    const float view_h = body - m.window_height(3);
    if (view_h > 0) col = std::min(col, std::floor(W - 0.5f * W * H / view_h));
    col = std::max(col, 0.0f);
  }
  const float vw = W - col;
  const float timeline = timeline_height(m, vw);
  const float sequence = compact ? 0.0f : bounded(0.17f * body, 110 * s, 240 * s);
  const float tabs = std::min(bounded(0.34f * body, 220 * s, 520 * s), std::round(0.4f * body));
  const float map = std::min(bounded(0.25f * body, 150 * s, 400 * s), std::round(0.3f * body));
  const float x = W - col;
  l.slots = {{"Generate", {Panel::Generate}, {x, top, col, body - map - tabs}},
             {"Latent map", {Panel::LatentMap}, {x, top + body - map - tabs, col, map}}};
  if (compact)
    l.slots.push_back({"Data, Training, Sequence, Export",
                       {Panel::Data, Panel::Training, Panel::Sequence, Panel::Export},
                       {x, top + body - tabs, col, tabs}});
  else
    l.slots.push_back({"Data, Training, Export",
                       {Panel::Data, Panel::Training, Panel::Export},
                       {x, top + body - tabs, col, tabs}});
  if (!compact)
    l.slots.push_back({"Sequence", {Panel::Sequence}, {0, H - timeline - sequence, vw, sequence}});
  l.slots.push_back({"Timeline", {Panel::Timeline}, {0, H - timeline, vw, timeline}});
  l.viewport = {0, top, vw, body - timeline - sequence};
  return l;
}

Layout make(float W, float H, const Metrics& m, Arrangement a) {
  switch (a) {
    case Arrangement::Wide:
      return wide(W, H, m);
    case Arrangement::Column:
      return column(W, H, m, false);
    case Arrangement::Compact:
      break;
  }
  return column(W, H, m, true);
}

bool view_has_half(const Layout& l, float W, float H) {
  return l.viewport.w > 0 && l.viewport.h > 0 && l.viewport.w * l.viewport.h >= 0.5f * W * H;
}

}  // namespace

Arrangement fitting_arrangement(float w, float h, float scale) {
  const Metrics m = metrics(scale);
  w = std::round(w);
  h = std::round(h);
  // Two columns only where each panel keeps its minimum width beside a
  // wide view; otherwise the first arrangement that leaves the view half.
  if (w >= 2200 * scale && h >= 900 * scale && view_has_half(wide(w, h, m), w, h))
    return Arrangement::Wide;
  if (view_has_half(column(w, h, m, false), w, h)) return Arrangement::Column;
  return Arrangement::Compact;
}

Layout studio_layout(float w, float h, float scale) {
  return studio_layout(w, h, scale, fitting_arrangement(w, h, scale));
}

Layout studio_layout(float w, float h, float scale, Arrangement arrangement) {
  const Metrics m = metrics(scale);
  w = std::max(std::round(w), 1.0f);
  h = std::max(std::round(h), 1.0f);
  Layout l = make(w, h, m, arrangement);
  l.scale = scale;
  l.menu_height = m.frame();
  place_marks(l, m);
  return l;
}

}  // namespace saae::ui
