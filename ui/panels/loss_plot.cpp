#include "ui/panels/loss_plot.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace saae::ui {

namespace {

float plotted(float y, bool log_scale) { return log_scale ? std::log10(y) : y; }
bool plottable(float y, bool log_scale) { return std::isfinite(y) && (!log_scale || y > 0); }

// One colour per loss kind, the same for its train and validation curves.
ImU32 series_colour(std::size_t i, bool faint) {
  constexpr ImU32 colours[] = {IM_COL32(80, 160, 255, 255), IM_COL32(255, 150, 60, 255),
                               IM_COL32(110, 210, 110, 255), IM_COL32(220, 110, 220, 255)};
  ImU32 c = colours[i % 4];
  if (faint) c = (c & 0x00FFFFFFu) | (0x90u << 24);
  return c;
}

}  // namespace

PlotRange plot_range(const std::vector<const LossSeries*>& series, bool log_scale) {
  PlotRange r;
  for (const LossSeries* s : series) {
    for (std::size_t i = 0; i < s->x.size() && i < s->y.size(); ++i) {
      if (!plottable(s->y[i], log_scale) || !std::isfinite(s->x[i])) continue;
      const float y = plotted(s->y[i], log_scale);
      if (r.empty) {
        r = {s->x[i], s->x[i], y, y, false};
      } else {
        r.x0 = std::min(r.x0, s->x[i]);
        r.x1 = std::max(r.x1, s->x[i]);
        r.y0 = std::min(r.y0, y);
        r.y1 = std::max(r.y1, y);
      }
    }
  }
  if (r.empty) return r;
  if (r.x1 - r.x0 < 1e-6f) r.x1 = r.x0 + 1;
  // Flat curves still get a visible band around them.
  const float pad = std::max((r.y1 - r.y0) * 0.05f, log_scale ? 0.05f : 1e-3f * std::max(1.0f, std::fabs(r.y1)));
  r.y0 -= pad;
  r.y1 += pad;
  return r;
}

bool value_at(const LossSeries& s, float x, float& y) {
  const std::size_t n = std::min(s.x.size(), s.y.size());
  if (n == 0 || x < s.x[0]) return false;
  // x is increasing (steps), so the sample at or before x is found by bisection.
  const auto it = std::upper_bound(s.x.begin(), s.x.begin() + static_cast<long>(n), x);
  y = s.y[static_cast<std::size_t>(it - s.x.begin()) - 1];
  return true;
}

void loss_plot(const char* id, const std::vector<LossSeries>& train, const std::vector<LossSeries>& val,
               bool show_val, bool log_scale, float height) {
  ImGui::PushID(id);
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float width = std::max(ImGui::GetContentRegionAvail().x, 50.0f);
  const ImVec2 p1(p0.x + width, p0.y + height);
  ImGui::InvisibleButton("plot", ImVec2(width, height));
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(p0, p1, IM_COL32(25, 27, 32, 255));
  dl->AddRect(p0, p1, IM_COL32(90, 90, 100, 255));

  std::vector<const LossSeries*> all;
  for (const auto& s : train) all.push_back(&s);
  if (show_val)
    for (const auto& s : val) all.push_back(&s);
  const PlotRange r = plot_range(all, log_scale);
  if (r.empty) {
    const char* msg = "Loss curves appear here once training starts.";
    const ImVec2 ts = ImGui::CalcTextSize(msg);
    dl->AddText(ImVec2(p0.x + (width - ts.x) * 0.5f, p0.y + (height - ts.y) * 0.5f), IM_COL32(150, 150, 160, 255), msg);
    ImGui::PopID();
    return;
  }
  const float left = 44, bottom = 16;  // room for the tick labels
  const ImVec2 a(p0.x + left, p0.y + 4), b(p1.x - 6, p1.y - bottom);
  auto sx = [&](float x) { return a.x + (x - r.x0) / (r.x1 - r.x0) * (b.x - a.x); };
  auto sy = [&](float y) { return b.y - (y - r.y0) / (r.y1 - r.y0) * (b.y - a.y); };

  // Horizontal grid lines with their values.
  char label[32];
  for (int i = 0; i <= 3; ++i) {
    const float yv = r.y0 + (r.y1 - r.y0) * i / 3.0f;
    const float y = sy(yv);
    dl->AddLine(ImVec2(a.x, y), ImVec2(b.x, y), IM_COL32(60, 62, 70, 255));
    std::snprintf(label, sizeof label, "%.3g", log_scale ? std::pow(10.0f, yv) : yv);
    dl->AddText(ImVec2(p0.x + 3, y - 7), IM_COL32(150, 150, 160, 255), label);
  }
  std::snprintf(label, sizeof label, "step %.0f", r.x1);
  const ImVec2 ls = ImGui::CalcTextSize(label);
  dl->AddText(ImVec2(b.x - ls.x, b.y + 1), IM_COL32(150, 150, 160, 255), label);

  auto draw = [&](const std::vector<LossSeries>& list, bool faint) {
    for (std::size_t k = 0; k < list.size(); ++k) {
      const LossSeries& s = list[k];
      const std::size_t n = std::min(s.x.size(), s.y.size());
      // Long histories are thinned to about two points per pixel.
      const std::size_t stride = std::max<std::size_t>(1, n / static_cast<std::size_t>(2 * (b.x - a.x) + 1));
      ImVec2 prev;
      bool have_prev = false;
      for (std::size_t i = 0; i < n; i += stride) {
        if (!plottable(s.y[i], log_scale)) {
          have_prev = false;
          continue;
        }
        const ImVec2 q(sx(s.x[i]), sy(plotted(s.y[i], log_scale)));
        if (have_prev) dl->AddLine(prev, q, series_colour(k, faint), faint ? 1.0f : 1.5f);
        prev = q;
        have_prev = true;
      }
      if (n == 1 && have_prev) dl->AddCircleFilled(prev, 2.5f, series_colour(k, faint));
    }
  };
  dl->PushClipRect(a, ImVec2(b.x + 1, b.y + 1), true);
  if (show_val) draw(val, true);
  draw(train, false);
  dl->PopClipRect();

  if (hovered) {
    const float mx = ImGui::GetIO().MousePos.x;
    const float x = r.x0 + (mx - a.x) / (b.x - a.x) * (r.x1 - r.x0);
    dl->AddLine(ImVec2(mx, a.y), ImVec2(mx, b.y), IM_COL32(200, 200, 200, 120));
    ImGui::BeginTooltip();
    ImGui::Text("step %.0f", std::max(x, r.x0));
    auto rows = [&](const std::vector<LossSeries>& list, bool faint, const char* suffix) {
      for (std::size_t k = 0; k < list.size(); ++k) {
        float y = 0;
        if (!value_at(list[k], x, y)) continue;
        ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(series_colour(k, faint)), "%s%s: %.5g",
                           list[k].name.c_str(), suffix, y);
      }
    };
    rows(train, false, "");
    if (show_val) rows(val, true, " (val)");
    ImGui::EndTooltip();
  }
  ImGui::PopID();
}

}  // namespace saae::ui
