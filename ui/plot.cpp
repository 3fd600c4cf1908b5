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
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
    out.push_back(std::abs(v) < 1e-12 * step ? 0 : v);
  return out;
}

std::string tick_text(double v, double axis_max) {
  char buf[32];
  if (v == 0) return "0";
  // The unit (M, k or none) is the axis's, so that one axis never mixes "5000" and "10k".
  const double a = std::max(std::abs(v), std::abs(axis_max));
  auto trim = [](std::string s) {
    if (s.find('.') != std::string::npos) {
      while (!s.empty() && s.back() == '0') s.pop_back();
      if (!s.empty() && s.back() == '.') s.pop_back();
    }
    return s;
  };
  if (a >= 1e6) {
    std::snprintf(buf, sizeof buf, "%.2f", v / 1e6);
    return trim(buf) + "M";
  }
  if (a >= 1e4) {
    std::snprintf(buf, sizeof buf, "%.1f", v / 1e3);
    return trim(buf) + "k";
  }
  if (a != 0 && a < 0.01) {
    std::snprintf(buf, sizeof buf, "%.1e", v);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return trim(buf);
}

namespace {
// An axis's tick labels, all in the unit of its largest tick.
std::vector<std::string> tick_labels(const std::vector<double>& ticks) {
  double largest = 0;
  for (double v : ticks) largest = std::max(largest, std::abs(v));
  std::vector<std::string> out;
  for (double v : ticks) out.push_back(tick_text(v, largest));
  return out;
}
}  // namespace

std::vector<float> smoothed(const std::vector<float>& y, int window) {
  if (window <= 1 || y.size() < 3) return y;
  const int half = window / 2;
  std::vector<float> out(y.size());
  // Prefix sums over finite values, so each point costs O(1).
  std::vector<double> sum(y.size() + 1, 0);
  std::vector<int> count(y.size() + 1, 0);
  for (size_t i = 0; i < y.size(); ++i) {
    const bool ok = std::isfinite(y[i]);
    sum[i + 1] = sum[i] + (ok ? y[i] : 0);
    count[i + 1] = count[i] + (ok ? 1 : 0);
  }
  for (size_t i = 0; i < y.size(); ++i) {
    const size_t a = i >= size_t(half) ? i - size_t(half) : 0,
                 b = std::min(y.size(), i + size_t(half) + 1);
    const int n = count[b] - count[a];
    out[i] = !std::isfinite(y[i]) || n == 0 ? NAN : float((sum[b] - sum[a]) / n);
  }
  return out;
}

namespace {

constexpr ImU32 kGrid = IM_COL32(225, 225, 225, 255), kAxis = IM_COL32(110, 110, 110, 255);

float line_height() { return ImGui::GetTextLineHeight(); }
float text_w(const std::string& s) { return ImGui::CalcTextSize(s.c_str()).x; }

struct Range {
  double lo = 1e300, hi = -1e300;
  bool any = false;
  void add(float v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
    any = true;
  }
  void finish() {
    if (!any) lo = 0, hi = 1;
    if (hi - lo < 1e-6) lo -= 0.5, hi += 0.5;
    const double pad = 0.05 * (hi - lo);
    lo -= pad, hi += pad;
  }
};

float x_of(const Series& s, size_t i, float x_scale) {
  return s.x.empty() ? float(i) * x_scale : s.x[i];
}

// Everything about a plot's geometry, computed once for layout and drawing.
struct Geometry {
  ImVec2 a, b;  // data area
  Range y[2];
  bool has_y2 = false;
  double x0 = 0, x1 = 1;
  std::vector<double> yticks[2], xticks;
  std::vector<std::string> ylabels[2], xlabels;  // their texts, one unit per axis
  float legend_top = 0;
  struct Entry {
    ImVec2 pos;
    size_t series;
    std::string text;
  };
  std::vector<Entry> legend;
};

std::string legend_text(const Series& s) {
  return s.axis == 1 ? s.label + " (right axis)" : s.label;
}

Geometry geometry(ImVec2 min, ImVec2 max, const std::vector<Series>& series,
                  const PlotOptions& opt) {
  Geometry g;
  const float lh = line_height();
  // Ranges.
  bool any_x = false;
  g.x0 = 1e300, g.x1 = -1e300;
  for (const auto& s : series) {
    const int ax = s.axis == 1 ? 1 : 0;
    g.has_y2 = g.has_y2 || ax == 1;
    for (size_t i = 0; i < s.y.size(); ++i) {
      g.y[ax].add(s.y[i]);
      if (i < s.lo.size()) g.y[ax].add(s.lo[i]);
      if (i < s.hi.size()) g.y[ax].add(s.hi[i]);
      const float x = x_of(s, i, opt.x_scale);
      if (std::isfinite(x))
        g.x0 = std::min(g.x0, double(x)), g.x1 = std::max(g.x1, double(x)), any_x = true;
    }
  }
  if (!any_x) g.x0 = 0, g.x1 = 1;
  if (g.x1 <= g.x0) g.x1 = g.x0 + std::max(1.0, double(opt.x_scale));
  if (opt.fixed_y) {
    g.y[0].lo = opt.y_min, g.y[0].hi = opt.y_max, g.y[0].any = true;
    const double pad = 0.05 * (opt.y_max - opt.y_min);
    g.y[0].lo -= pad, g.y[0].hi += pad;
  } else {
    g.y[0].finish();
  }
  g.y[1].finish();
  // Legend rows under the title row.
  g.legend_top = min.y + lh + 6;
  float lx = min.x + 6, ly = g.legend_top;
  if (opt.legend)
    for (size_t i = 0; i < series.size(); ++i) {
      if (series[i].label.empty()) continue;
      const std::string t = legend_text(series[i]);
      const float w = 24 + text_w(t);
      if (lx > min.x + 6 && lx + w > max.x - 6) lx = min.x + 6, ly += lh + 2;
      g.legend.push_back({ImVec2(lx, ly), i, t});
      lx += w + 16;
    }
  const float legend_bottom = g.legend.empty() ? g.legend_top - 4 : ly + lh;
  // Vertical: the top tick label is centred on the top edge, so half a line of room.
  g.a.y = legend_bottom + 0.5f * lh + 4;
  g.b.y = max.y - (lh + 6) - (opt.x_label.empty() ? 0.f : lh + 2) - 2;
  const float plot_h = std::max(10.f, g.b.y - g.a.y);
  const int ytarget = std::clamp(int(plot_h / (2.2f * lh)), 2, 6);
  float wl = 0, wr = 0;
  for (int ax = 0; ax < 2; ++ax) {
    if (ax == 1 && !g.has_y2) break;
    // Fewer ticks while two labels would be closer than a line (a short plot
    // at a large UI scale): a coarser step, and at the least every k-th tick.
    auto spacing = [&](const std::vector<double>& t) {
      return t.size() < 2 ? 1e9f : float((t[1] - t[0]) / (g.y[ax].hi - g.y[ax].lo)) * plot_h;
    };
    g.yticks[ax] = nice_ticks(g.y[ax].lo, g.y[ax].hi, ytarget);
    for (int target = ytarget - 1; target >= 1 && spacing(g.yticks[ax]) < 1.1f * lh; --target) {
      auto coarser = nice_ticks(g.y[ax].lo, g.y[ax].hi, target);
      if (coarser.empty()) break;  // a step wider than the range: keep these ticks, thinned below
      g.yticks[ax] = std::move(coarser);
    }
    if (const float gap = spacing(g.yticks[ax]); gap < 1.1f * lh) {
      const size_t k = size_t(std::ceil(1.1f * lh / std::max(gap, 1e-3f)));
      std::vector<double> kept;
      for (size_t i = 0; i < g.yticks[ax].size(); i += k) kept.push_back(g.yticks[ax][i]);
      g.yticks[ax] = kept;
    }
    g.ylabels[ax] = tick_labels(g.yticks[ax]);
    for (const auto& t : g.ylabels[ax])
      (ax == 0 ? wl : wr) = std::max(ax == 0 ? wl : wr, text_w(t));
  }
  g.a.x = min.x + 8 + wl + 6;
  // Room on the right for a second axis, or for half of the last x tick label.
  const double xmax = std::max(std::abs(g.x0), std::abs(g.x1));
  const float half_x_label =
      0.5f * std::max(text_w(tick_text(g.x1, xmax)), text_w(tick_text(g.x0, xmax)));
  g.b.x = g.has_y2 ? max.x - 8 - wr - 6 : max.x - std::max(10.f, half_x_label + 4);
  // x ticks: as many as fit without their labels touching.
  const float plot_w = std::max(10.f, g.b.x - g.a.x);
  for (int target = 8; target >= 1; --target) {
    g.xticks.clear();
    for (double v : nice_ticks(g.x0, g.x1, target)) {
      if (v < g.x0 - 1e-9 * (g.x1 - g.x0) || v > g.x1 + 1e-9 * (g.x1 - g.x0)) continue;
      if (!opt.integer_x)
        g.xticks.push_back(v);
      else if (std::abs(v - std::round(v)) < 1e-6)
        g.xticks.push_back(std::round(v));  // (sums of 0.2 are not exact)
    }
    g.xlabels = tick_labels(g.xticks);
    bool fits = true;
    for (size_t k = 1; k < g.xticks.size() && fits; ++k) {
      const float xa = g.a.x + float((g.xticks[k - 1] - g.x0) / (g.x1 - g.x0)) * plot_w;
      const float xb = g.a.x + float((g.xticks[k] - g.x0) / (g.x1 - g.x0)) * plot_w;
      fits = xa + 0.5f * text_w(g.xlabels[k - 1]) + 10 < xb - 0.5f * text_w(g.xlabels[k]);
    }
    if (fits) break;
  }
  return g;
}

void dashed_polyline(ImDrawList* dl, const std::vector<ImVec2>& pts, ImU32 color, float width) {
  const float on = 9, off = 5;
  float phase = 0;  // distance into the current on/off period
  for (size_t i = 1; i < pts.size(); ++i) {
    ImVec2 p = pts[i - 1];
    const ImVec2 q = pts[i];
    float len = std::hypot(q.x - p.x, q.y - p.y);
    if (len <= 0) continue;
    const ImVec2 dir((q.x - p.x) / len, (q.y - p.y) / len);
    while (len > 0) {
      const bool drawing = phase < on;
      const float left = drawing ? on - phase : on + off - phase;
      const float step = std::min(left, len);
      const ImVec2 r(p.x + dir.x * step, p.y + dir.y * step);
      if (drawing) dl->AddLine(p, r, color, width);
      p = r;
      len -= step;
      phase += step;
      if (phase >= on + off) phase = 0;
    }
  }
}

void marker(ImDrawList* dl, ImVec2 c, int shape, ImU32 color) {
  const float r = 4.5f;
  switch (shape % 4) {
    case 0:
      dl->AddCircleFilled(c, r, color, 12);
      break;
    case 1:
      dl->AddRectFilled(ImVec2(c.x - r, c.y - r), ImVec2(c.x + r, c.y + r), color);
      break;
    case 2:
      dl->AddTriangleFilled(ImVec2(c.x, c.y - r - 1), ImVec2(c.x - r - 1, c.y + r),
                            ImVec2(c.x + r + 1, c.y + r), color);
      break;
    default:
      dl->AddQuadFilled(ImVec2(c.x, c.y - r - 1), ImVec2(c.x + r + 1, c.y),
                        ImVec2(c.x, c.y + r + 1), ImVec2(c.x - r - 1, c.y), color);
  }
}

}  // namespace

// The longest UTF-8 prefix of s that fits in w pixels with "…" after it (s
// itself when it fits), so no title runs past its plot.
std::string elided(const std::string& s, float w) {
  if (text_w(s) <= w) return s;
  size_t n = s.size();
  while (n > 0) {
    do --n;
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80);
    const std::string t = s.substr(0, n) + "…";
    if (text_w(t) <= w) return t;
  }
  return "";
}

void plot_area(ImVec2 min, ImVec2 max, const std::vector<Series>& series, const PlotOptions& opt,
               ImVec2& a, ImVec2& b) {
  const Geometry g = geometry(min, max, series, opt);
  a = g.a;
  b = g.b;
}

int plot_hover_index(ImVec2 min, ImVec2 max, const std::vector<Series>& series,
                     const PlotOptions& opt, size_t n, ImVec2 mouse) {
  ImVec2 a, b;
  plot_area(min, max, series, opt, a, b);
  if (n == 0 || mouse.x < a.x || mouse.x > b.x || mouse.y < a.y || mouse.y > b.y) return -1;
  if (n == 1) return 0;
  return int(std::lround((mouse.x - a.x) / (b.x - a.x) * double(n - 1)));
}

PlotLayout draw_plot(ImDrawList* dl, ImVec2 min, ImVec2 max, const std::vector<Series>& input,
                     const PlotOptions& opt) {
  PlotLayout layout;
  const float lh = line_height();
  std::vector<Series> series = input;
  if (opt.smooth > 1)
    for (auto& s : series) s.y = smoothed(s.y, opt.smooth);
  const Geometry g = geometry(min, max, series, opt);
  layout.area_min = g.a;
  layout.area_max = g.b;
  layout.x_min = g.x0, layout.x_max = g.x1, layout.y_min = g.y[0].lo, layout.y_max = g.y[0].hi;
  auto text = [&](ImVec2 p, ImU32 color, const std::string& t) {
    dl->AddText(p, color, t.c_str());
    layout.texts.push_back({p, ImVec2(p.x + text_w(t), p.y + lh), t});
  };
  dl->AddRectFilled(min, max, IM_COL32(255, 255, 255, 255));
  const std::string title = elided(opt.title, max.x - min.x - 12);
  text(ImVec2(min.x + 6, min.y + 3), colors::kText, title);
  const ImVec2 a = g.a, b = g.b;
  if (b.x - a.x < 10 || b.y - a.y < 10) return layout;
  auto sx = [&](double x) { return a.x + float((x - g.x0) / (g.x1 - g.x0)) * (b.x - a.x); };
  auto sy = [&](int ax, double v) {
    return b.y - float((v - g.y[ax].lo) / (g.y[ax].hi - g.y[ax].lo)) * (b.y - a.y);
  };
  // Without a single value there is no range to show: the frame, the title
  // (which says why it is empty), the legend and the x label, but no ticks
  // that would read as data from 0 to 1.
  const bool has_data = std::any_of(series.begin(), series.end(), [](const Series& s) {
    return std::any_of(s.y.begin(), s.y.end(), [](float v) { return std::isfinite(v); });
  });
  // Grid and tick labels.
  for (size_t i = 0; has_data && i < g.yticks[0].size(); ++i) {
    const double v = g.yticks[0][i];
    const std::string& t = g.ylabels[0][i];
    dl->AddLine(ImVec2(a.x, sy(0, v)), ImVec2(b.x, sy(0, v)), kGrid);
    text(ImVec2(a.x - 6 - text_w(t), sy(0, v) - 0.5f * lh), kAxis, t);
  }
  if (g.has_y2 && has_data)
    for (size_t i = 0; i < g.yticks[1].size(); ++i) {
      const double v = g.yticks[1][i];
      dl->AddLine(ImVec2(b.x, sy(1, v)), ImVec2(b.x + 4, sy(1, v)), kAxis);
      text(ImVec2(b.x + 6, sy(1, v) - 0.5f * lh), kAxis, g.ylabels[1][i]);
    }
  for (size_t i = 0; has_data && i < g.xticks.size(); ++i) {
    const float x = sx(g.xticks[i]);
    dl->AddLine(ImVec2(x, b.y), ImVec2(x, b.y + 4), kAxis);
    const std::string& t = g.xlabels[i];
    const float w = text_w(t);
    const float left = std::clamp(x - 0.5f * w, min.x + 2, max.x - 2 - w);
    text(ImVec2(left, b.y + 5), kAxis, t);
  }
  if (!opt.x_label.empty())
    text(ImVec2(b.x - text_w(opt.x_label), b.y + 5 + lh + 2), kAxis, opt.x_label);
  // Bands, then lines, inside the data area. Long series are reduced to the
  // minimum and maximum of each pixel column (the shape stays exact at screen
  // resolution and the vertex count bounded).
  dl->PushClipRect(a, b, true);
  const size_t cols = size_t(std::max(1.f, b.x - a.x));
  for (const auto& s : series) {
    if (s.lo.size() != s.y.size() || s.hi.size() != s.y.size()) continue;
    const int ax = s.axis == 1 ? 1 : 0;
    const size_t step = std::max<size_t>(1, s.y.size() / cols);
    for (size_t i = step; i < s.y.size(); i += step) {
      const size_t j = i - step;
      if (!std::isfinite(s.lo[j]) || !std::isfinite(s.hi[j]) || !std::isfinite(s.lo[i]) ||
          !std::isfinite(s.hi[i]))
        continue;
      const float x0 = sx(x_of(s, j, opt.x_scale)), x1 = sx(x_of(s, i, opt.x_scale));
      dl->AddQuadFilled(ImVec2(x0, sy(ax, s.hi[j])), ImVec2(x1, sy(ax, s.hi[i])),
                        ImVec2(x1, sy(ax, s.lo[i])), ImVec2(x0, sy(ax, s.lo[j])),
                        colors::with_alpha(s.color, 55));
    }
  }
  int shape = 0;
  for (const auto& s : series) {
    const int ax = s.axis == 1 ? 1 : 0;
    std::vector<ImVec2> pts;
    auto flush = [&] {
      if (pts.size() >= 2) {
        if (s.dashed)
          dashed_polyline(dl, pts, s.color, s.width);
        else  // segment by segment: a thick polyline's joins thin to gaps at the tips of sharp
              // spikes
          for (size_t i = 1; i < pts.size(); ++i) dl->AddLine(pts[i - 1], pts[i], s.color, s.width);
      }
      pts.clear();
    };
    const size_t m = s.y.size();
    const size_t per = m > 2 * cols ? (m + cols - 1) / cols : 1;
    for (size_t i0 = 0; i0 < m; i0 += per) {
      const size_t i1 = std::min(m, i0 + per);
      size_t lo_i = i1, hi_i = i1;
      for (size_t i = i0; i < i1; ++i) {
        if (!std::isfinite(s.y[i])) continue;
        if (lo_i == i1 || s.y[i] < s.y[lo_i]) lo_i = i;
        if (hi_i == i1 || s.y[i] > s.y[hi_i]) hi_i = i;
      }
      if (lo_i == i1) {  // a gap
        flush();
        continue;
      }
      const size_t first = std::min(lo_i, hi_i), second = std::max(lo_i, hi_i);
      pts.push_back(ImVec2(sx(x_of(s, first, opt.x_scale)), sy(ax, s.y[first])));
      if (second != first)
        pts.push_back(ImVec2(sx(x_of(s, second, opt.x_scale)), sy(ax, s.y[second])));
    }
    flush();
    if (s.markers) {
      for (size_t i = 0; i < m; ++i)
        if (std::isfinite(s.y[i]))
          marker(dl, ImVec2(sx(x_of(s, i, opt.x_scale)), sy(ax, s.y[i])), shape, s.color);
      ++shape;
    }
  }
  if (!has_data && !opt.empty_note.empty()) {
    std::vector<std::string> lines;
    for (size_t i = 0, j; i <= opt.empty_note.size(); i = j + 1) {
      j = std::min(opt.empty_note.find('\n', i), opt.empty_note.size());
      lines.push_back(elided(opt.empty_note.substr(i, j - i), b.x - a.x - 12));
    }
    float y = 0.5f * (a.y + b.y) - 0.5f * lh * float(lines.size());
    for (const auto& l : lines) {
      text(ImVec2(0.5f * (a.x + b.x) - 0.5f * text_w(l), y), kAxis, l);
      y += lh;
    }
  }
  dl->PopClipRect();
  dl->AddRect(a, b, kAxis);
  // Legend above the data area.
  int legend_shape = 0;
  for (const auto& e : g.legend) {
    const Series& s = series[e.series];
    const ImVec2 p0(e.pos.x, e.pos.y + 0.5f * lh), p1(e.pos.x + 18, e.pos.y + 0.5f * lh);
    if (s.dashed)
      dashed_polyline(dl, {p0, ImVec2(p0.x + 6, p0.y), ImVec2(p0.x + 9, p0.y), p1}, s.color, 2.5f);
    else
      dl->AddLine(p0, p1, s.color, 3.f);
    if (s.markers) marker(dl, ImVec2(e.pos.x + 9, e.pos.y + 0.5f * lh), legend_shape++, s.color);
    text(ImVec2(e.pos.x + 24, e.pos.y), colors::kText, e.text);
  }
  // Hover: a cursor line, and the values on the title row (right-aligned;
  // what does not fit beside the title is left out).
  if (opt.hover >= 0) {
    size_t n = 0;
    for (const auto& s : series) n = std::max(n, s.y.size());
    if (size_t(opt.hover) < n) {
      const Series* longest = &series.front();
      for (const auto& s : series)
        if (s.y.size() > longest->y.size()) longest = &s;
      const float hx = sx(x_of(*longest, size_t(opt.hover), opt.x_scale));
      dl->AddLine(ImVec2(hx, a.y), ImVec2(hx, b.y), kAxis);
      const std::string& name = !opt.x_name.empty()    ? opt.x_name
                                : !opt.x_label.empty() ? opt.x_label
                                                       : std::string("x");
      std::string read = name + " " + tick_text(x_of(*longest, size_t(opt.hover), opt.x_scale));
      for (const auto& s : series) {
        if (size_t(opt.hover) >= s.y.size() || s.label.empty()) continue;
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.4g", double(s.y[size_t(opt.hover)]));
        const std::string more = read + "   " + s.label + " " + buf;
        if (min.x + 6 + text_w(title) + 16 + text_w(more) > max.x - 6) break;
        read = more;
      }
      if (min.x + 6 + text_w(title) + 16 + text_w(read) <= max.x - 6)
        text(ImVec2(max.x - 6 - text_w(read), min.y + 3), kAxis, read);
    }
  }
  return layout;
}

}  // namespace rodcarry::ui
