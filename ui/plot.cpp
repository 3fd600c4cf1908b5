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
  if (lo > hi) lo = 0, hi = 1;
  if (hi - lo < 1e-6) lo -= 0.5, hi += 0.5;
  const double pad = 0.05 * (hi - lo);
  lo -= pad, hi += pad;
  const ImVec2 a(min.x + 52, min.y + lh + 8), b(max.x - 10, max.y - lh - 10);  // plot area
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
  for (double v : nice_ticks(0, std::max(1e-9, xmax), 5)) {
    const float x = sx(v / opt.x_scale);
    dl->AddLine(ImVec2(x, b.y), ImVec2(x, b.y + 4), axis);
    const std::string t = fmt(v);
    dl->AddText(ImVec2(x - 0.5f * ImGui::CalcTextSize(t.c_str()).x, b.y + 4), axis, t.c_str());
  }
  if (!opt.x_label.empty())
    dl->AddText(ImVec2(b.x - ImGui::CalcTextSize(opt.x_label.c_str()).x, max.y - lh - 1), axis, opt.x_label.c_str());
  dl->AddRect(a, b, axis);
  dl->PushClipRect(a, b, true);
  for (const auto& s : series)
    for (size_t i = 1; i < s.y.size(); ++i)
      if (std::isfinite(s.y[i - 1]) && std::isfinite(s.y[i]))
        dl->AddLine(ImVec2(sx(double(i - 1)), sy(s.y[i - 1])), ImVec2(sx(double(i)), sy(s.y[i])), s.color, 1.8f);
  dl->PopClipRect();
  // Legend, top right, with the hover read-out when there is one.
  float ly = min.y + 3;
  for (const auto& s : series) {
    std::string text = s.label;
    if (opt.hover >= 0 && size_t(opt.hover) < s.y.size()) text += " = " + fmt(s.y[size_t(opt.hover)]);
    const float w = ImGui::CalcTextSize(text.c_str()).x;
    dl->AddLine(ImVec2(max.x - w - 34, ly + 0.5f * lh), ImVec2(max.x - w - 16, ly + 0.5f * lh), s.color, 3.f);
    dl->AddText(ImVec2(max.x - w - 10, ly), colors::kText, text.c_str());
    ly += lh + 1;
  }
  if (opt.hover >= 0 && size_t(opt.hover) < n) dl->AddLine(ImVec2(sx(opt.hover), a.y), ImVec2(sx(opt.hover), b.y), axis);
}

}  // namespace rodcarry::ui
