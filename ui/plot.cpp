#include "ui/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ui/scene_view.h"

namespace rodcarry::ui {

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1 : norm < 3.5 ? 2 : norm < 7.5 ? 5 : 10) * mag;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) out.push_back(std::abs(v) < 1e-12 * step ? 0 : v);
  return out;
}

namespace {
std::string fmt(double v) {
  char buf[32];
  if (std::abs(v) >= 10000 || (std::abs(v) < 0.01 && v != 0)) std::snprintf(buf, sizeof buf, "%.2g", v);
  else std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}
}  // namespace

namespace {
void plot_area(ImVec2 min, ImVec2 max, ImVec2& a, ImVec2& b) {
  const float lh = ImGui::GetTextLineHeight();
  a = ImVec2(min.x + 52, min.y + lh + 8);
  b = ImVec2(max.x - 10, max.y - lh - 10);
}
}  // namespace

int plot_hover_index(ImVec2 min, ImVec2 max, size_t n, ImVec2 mouse) {
  ImVec2 a, b;
  plot_area(min, max, a, b);
  if (n == 0 || mouse.x < a.x || mouse.x > b.x || mouse.y < a.y || mouse.y > b.y) return -1;
  if (n == 1) return 0;
  return int(std::lround((mouse.x - a.x) / (b.x - a.x) * double(n - 1)));
}

void draw_plot(ImDrawList* dl, ImVec2 min, ImVec2 max, const std::vector<Series>& series, const PlotOptions& opt) {
  const float lh = ImGui::GetTextLineHeight();
  dl->AddRectFilled(min, max, IM_COL32(255, 255, 255, 255));
  dl->AddText(ImVec2(min.x + 6, min.y + 3), colors::kText, opt.title.c_str());
  // Data range.
  size_t n = 0;
  double lo = 1e300, hi = -1e300;
  for (const auto& s : series) {
    n = std::max(n, s.y.size());
    for (float v : s.y)
      if (std::isfinite(v)) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
  }
  if (opt.fixed_y) lo = opt.y_min, hi = opt.y_max;
  if (lo > hi) lo = 0, hi = 1;
  if (hi - lo < 1e-6) lo -= 0.5, hi += 0.5;
  const double pad = 0.05 * (hi - lo);
  lo -= pad, hi += pad;
  ImVec2 a, b;  // plot area
  plot_area(min, max, a, b);
  if (b.x - a.x < 10 || b.y - a.y < 10) return;
  auto sx = [&](double i) { return a.x + float(n > 1 ? i / double(n - 1) : 0.0) * (b.x - a.x); };
  auto sy = [&](double v) { return b.y - float((v - lo) / (hi - lo)) * (b.y - a.y); };
  const ImU32 grid = IM_COL32(225, 225, 225, 255), axis = IM_COL32(110, 110, 110, 255);
  for (double v : nice_ticks(lo, hi, 4)) {
    dl->AddLine(ImVec2(a.x, sy(v)), ImVec2(b.x, sy(v)), grid);
    const std::string t = fmt(v);
    dl->AddText(ImVec2(a.x - 6 - ImGui::CalcTextSize(t.c_str()).x, sy(v) - 0.5f * lh), axis, t.c_str());
  }
  const double xmax = double(n > 0 ? n - 1 : 0) * opt.x_scale;
  for (double v : nice_ticks(0, std::max(double(opt.x_scale), xmax), 5)) {
    if (v > xmax + 1e-9) break;
    const float x = sx(v / opt.x_scale);
    dl->AddLine(ImVec2(x, b.y), ImVec2(x, b.y + 4), axis);
    const std::string t = fmt(v);
    dl->AddText(ImVec2(x - 0.5f * ImGui::CalcTextSize(t.c_str()).x, b.y + 4), axis, t.c_str());
  }
  if (!opt.x_label.empty())
    dl->AddText(ImVec2(b.x - ImGui::CalcTextSize(opt.x_label.c_str()).x, max.y - lh - 1), axis, opt.x_label.c_str());
  dl->AddRect(a, b, axis);
  dl->PushClipRect(a, b, true);
  // Long series are reduced to the minimum and maximum of each pixel column
  // (the shape stays exact at screen resolution and the vertex count bounded).
  const size_t cols = size_t(std::max(1.f, b.x - a.x));
  std::vector<ImVec2> pts;
  auto flush = [&](ImU32 color) {
    if (pts.size() >= 2) dl->AddPolyline(pts.data(), int(pts.size()), color, 0, 1.8f);
    pts.clear();
  };
  for (const auto& s : series) {
    const size_t m = s.y.size();
    const size_t per = m > 2 * cols ? (m + cols - 1) / cols : 1;
    for (size_t i0 = 0; i0 < m; i0 += per) {
      const size_t i1 = std::min(m, i0 + per);
      size_t lo_i = i0, hi_i = i0;
      bool gap = false;
      for (size_t i = i0; i < i1; ++i) {
        if (!std::isfinite(s.y[i])) {
          gap = true;
          continue;
        }
        if (!std::isfinite(s.y[lo_i]) || s.y[i] < s.y[lo_i]) lo_i = i;
        if (!std::isfinite(s.y[hi_i]) || s.y[i] > s.y[hi_i]) hi_i = i;
      }
      if (gap && per == 1) {
        flush(s.color);
        continue;
      }
      if (!std::isfinite(s.y[lo_i])) continue;
      const size_t first = std::min(lo_i, hi_i), second = std::max(lo_i, hi_i);
      pts.push_back(ImVec2(sx(double(first)), sy(s.y[first])));
      if (second != first) pts.push_back(ImVec2(sx(double(second)), sy(s.y[second])));
    }
    flush(s.color);
  }
  dl->PopClipRect();
  // Legend inside the plot area, top right, with the hover read-out when there is one.
  std::vector<std::string> texts;
  float wmax = 0;
  for (const auto& s : series) {
    std::string text = s.label;
    if (opt.hover >= 0 && size_t(opt.hover) < s.y.size()) text += " = " + fmt(s.y[size_t(opt.hover)]);
    wmax = std::max(wmax, ImGui::CalcTextSize(text.c_str()).x);
    texts.push_back(text);
  }
  const float lx = b.x - wmax - 30;
  float ly = a.y + 3;
  if (!series.empty())
    dl->AddRectFilled(ImVec2(lx - 4, ly - 1), ImVec2(b.x - 2, ly + float(series.size()) * (lh + 1) + 1),
                      IM_COL32(255, 255, 255, 210));
  for (size_t i = 0; i < series.size(); ++i) {
    dl->AddLine(ImVec2(lx, ly + 0.5f * lh), ImVec2(lx + 18, ly + 0.5f * lh), series[i].color, 3.f);
    dl->AddText(ImVec2(lx + 24, ly), colors::kText, texts[i].c_str());
    ly += lh + 1;
  }
  if (opt.hover >= 0 && size_t(opt.hover) < n) dl->AddLine(ImVec2(sx(opt.hover), a.y), ImVec2(sx(opt.hover), b.y), axis);
}

}  // namespace rodcarry::ui
