// The plots panel: on the left the episode on screen (max-Q of both robots,
// and ΔQ in its own plot beneath, so it is not a flat line beside Q); on the
// right, in tabs, the training curves, the overlay of loaded runs and the
// model versions' Q-curves of the replayed episode.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/sim/stats.h"
#include "ui/app.h"

namespace rodcarry::ui {

namespace {
constexpr ImU32 kDq = IM_COL32(120, 60, 170, 255);
constexpr ImU32 kCursor = IM_COL32(90, 90, 90, 200);  // the curves' hover line
constexpr ImU32 kGreen = IM_COL32(40, 150, 70, 255);
constexpr ImU32 kGrey = IM_COL32(120, 120, 120, 255);

}  // namespace

std::string episode_values_text(const std::vector<Series>& q, const std::vector<Series>& dq,
                                int step) {
  std::string out = "step " + std::to_string(step);
  char buf[96];
  for (const auto* group : {&q, &dq})
    for (const Series& s : *group) {
      if (s.label.empty() || size_t(step) >= s.y.size() || !std::isfinite(s.y[size_t(step)]))
        continue;
      std::snprintf(buf, sizeof buf, "\n%s: %.4g", s.label.c_str(), double(s.y[size_t(step)]));
      out += buf;
    }
  return out;
}

namespace {
// A history point's x on an axis; i its index.
float x_of(const HistoryPoint& p, size_t i, XAxis x) {
  switch (x) {
    case XAxis::Interactions:
      return float(p.step);
    case XAxis::Episodes:
      return float(i + 1);
    case XAxis::Minutes:
      return p.seconds / 60.f;
  }
  return 0;
}
const char* x_label_of(XAxis x) {
  return x == XAxis::Interactions ? "interactions"
         : x == XAxis::Episodes   ? "episode"
                                  : "minutes of training";
}
}  // namespace

Series history_series(const History& h, HistoryField f, float width_px, XAxis x, int smooth) {
  Series s;
  const size_t n = h.size();
  if (n == 0) return s;
  const size_t cols = size_t(std::max(16.f, width_px));
  if (n <= 2 * cols) {
    for (size_t i = 0; i < n; ++i) {
      s.x.push_back(x_of(h[i], i, x));
      s.y.push_back(history_value(h[i], f));
    }
  } else {
    const size_t per = (n + cols - 1) / cols;
    for (size_t i0 = 0; i0 < n; i0 += per) {
      const size_t i1 = std::min(n, i0 + per);
      const History::Range r = h.range(f, i0, i1);
      s.x.push_back(x_of(h[(i0 + i1) / 2], (i0 + i1) / 2, x));
      if (r.count == 0) {
        s.y.push_back(NAN), s.lo.push_back(NAN), s.hi.push_back(NAN);
      } else {
        s.y.push_back(float(r.sum / double(r.count)));
        s.lo.push_back(r.min), s.hi.push_back(r.max);
      }
    }
    if (smooth > 1) s.lo.clear(), s.hi.clear();  // the smoothed mean alone
  }
  if (smooth > 1)
    s.y = smoothed(s.y, n <= 2 * cols ? smooth : std::max(2, smooth * int(cols) / int(n) + 1));
  // The members' clocks interleave: minutes as a running maximum, so the
  // line never runs back.
  if (x == XAxis::Minutes)
    for (size_t i = 1; i < s.x.size(); ++i) s.x[i] = std::max(s.x[i], s.x[i - 1]);
  return s;
}

namespace {
const ImU32 kRunColours[] = {IM_COL32(38, 110, 220, 255), IM_COL32(232, 118, 28, 255),
                             IM_COL32(40, 150, 70, 255),  IM_COL32(150, 60, 170, 255),
                             IM_COL32(200, 40, 60, 255),  IM_COL32(20, 150, 160, 255)};
}  // namespace

EpisodeCurves episode_curves(const EpisodeRecord* ep, const EpisodeRecord* original) {
  EpisodeCurves out;
  std::vector<Series>& q = out.q;
  Series q1, q2;
  q1.label = "robot 1 max Q", q1.color = colors::kRobot1;
  q2.label = "robot 2 max Q", q2.color = colors::kRobot2;
  Series d, run;
  d.label = "|Q1 − Q2| per step", d.color = colors::with_alpha(kDq, 110), d.width = 1.2f;
  d.axis = 1;  // its own scale on the right: the running mean keeps the whole left axis
  run.label = "running ΔQ", run.color = kDq;
  if (original) {
    Series o1, o2;
    o1.label = "original, robot 1", o1.color = colors::with_alpha(colors::kRobot1, 90),
    o1.dashed = true;
    o2.label = "original, robot 2", o2.color = colors::with_alpha(colors::kRobot2, 90),
    o2.dashed = true;
    for (const auto& m : original->max_q) o1.y.push_back(m[0]), o2.y.push_back(m[1]);
    q.push_back(o1), q.push_back(o2);
  }
  // A branch begun at rest from an edited placement starts at its original's
  // step branch_step: its curves are drawn from there, on the original's steps
  // (a plain branch carries the original's first steps and lines up as it is).
  out.offset = ep && ep->branch_edited ? ep->branch_step : 0;
  for (Series* line : {&q1, &q2, &d, &run}) line->y.assign(size_t(out.offset), NAN);
  if (ep) {
    DeltaQ acc;
    for (const auto& m : ep->max_q) {
      q1.y.push_back(m[0]);
      q2.y.push_back(m[1]);
      acc.add(m[0], m[1]);
      d.y.push_back(std::abs(m[0] - m[1]));
      run.y.push_back(float(acc.mean()));
    }
  }
  const bool joint = ep && ep->controllers == 1;
  if (joint) q1.label = "max Q of the joint action";  // one network drives both robots
  q.push_back(q1);
  if (!joint) q.push_back(q2);
  // The policy's Q throughout, also where a person drove: the legend names the shading.
  if (ep && std::any_of(ep->driven.begin(), ep->driven.end(), [](uint8_t k) { return k != 0; })) {
    Series band;
    band.label = "driven by hand";
    band.color = colors::with_alpha(colors::kDriven, 110);
    q.push_back(band);
  }
  // Both plots span the longer of the episode and its original, so that a
  // step is at one x in both.
  for (const Series& line : q) out.steps = std::max(out.steps, line.y.size());
  if (!joint) {
    out.dq = {d, run};
    for (Series& line : out.dq) line.y.resize(out.steps, NAN);
  }
  return out;
}

void App::draw_episode_plots(const Snapshot& s, ImVec2 min, ImVec2 max, int only) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  int step = 0;
  const EpisodeRecord* ep = placement_.on ? nullptr : shown(s, step);
  // The branch's original, if any, pale beneath.
  const auto original_record = ep && ep->branch_of ? find_record(s, ep->branch_of) : nullptr;
  const EpisodeRecord* original = original_record.get();
  EpisodeCurves curves = episode_curves(ep, original);
  std::vector<Series>& q = curves.q;
  std::vector<Series>& dq = curves.dq;
  const int offset = curves.offset;
  // Q above ΔQ, or one of them over the whole area (`only` 1: Q, 2: ΔQ).
  const float gap = 4, h = max.y - min.y,
              qh = only == 1   ? h
                   : only == 2 ? -gap
                               : std::floor(0.58f * h);
  const ImVec2 a(min.x, min.y), b(max.x, min.y + qh), c(min.x, min.y + qh + gap);
  const bool show_q = only != 2, show_dq = only != 1;
  PlotOptions opt;
  opt.title = replay_.record ? "Q along the replayed episode (paper scale)"
                             : "Q along the current episode (paper scale)";
  opt.x_name = "step";
  opt.integer_x = true;
  const size_t n = curves.steps;
  opt.hover = show_q ? plot_hover_index(a, b, q, opt, n, mouse) : -1;
  const int under_mouse = opt.hover;
  if (opt.hover < 0 && replay_.record) opt.hover = std::min(step + offset, int(n) - 1);
  plots_.episode = show_q ? draw_plot(dl, a, b, q, opt) : PlotLayout{};
  // Steps where a hand pulled a body (pink) or a person drove a robot (teal): shaded.
  auto bands = [&](const std::vector<uint8_t>& marked, ImU32 colour) {
    if (!ep || marked.empty() || n <= 1) return;
    const ImVec2 pa = plots_.episode.area_min, pb = plots_.episode.area_max;
    // One band per run of marked steps, from half a step before its first to
    // half a step after its last, so that a long push is one even band.
    const float dx = (pb.x - pa.x) / float(n - 1);
    const size_t m = std::min(marked.size(), n - size_t(offset));
    for (size_t k = 0; k < m; ++k) {
      if (!marked[k]) continue;
      size_t e = k;
      while (e + 1 < m && marked[e + 1]) ++e;
      const float x0 = std::max(pa.x, pa.x + (float(k + size_t(offset)) - 0.5f) * dx),
                  x1 = std::min(pb.x, pa.x + (float(e + size_t(offset)) + 0.5f) * dx);
      dl->AddRectFilled(ImVec2(x0, pa.y + 1), ImVec2(std::max(x1, x0 + 2), pb.y - 1), colour);
      k = e;
    }
  };
  if (ep && show_q) {
    bands(ep->perturbed, IM_COL32(200, 30, 120, 60));
    bands(ep->driven, colors::with_alpha(colors::kDriven, 55));
  }
  PlotOptions dopt;
  dopt.title = ep && ep->controllers == 1
                   ? "ΔQ: not defined for the centralized controller"
                   : "ΔQ: running mean (dark, left) · |Q1 − Q2| (pale, right)";
  dopt.x_label = "step";
  dopt.integer_x = true;
  dopt.legend = false;
  dopt.hover = opt.hover;
  plots_.delta_q = show_dq ? draw_plot(dl, c, max, dq, dopt) : PlotLayout{};
  // The mouse over either plot: the step's values in a tooltip (the title row
  // has room for few of them), and in a replay a click seeks to that step.
  int hovered = under_mouse;
  if (hovered < 0 && !dq.empty() && show_dq)
    hovered = plot_hover_index(c, max, dq, dopt, dq.front().y.size(), mouse);
  if (hovered >= 0 && ImGui::IsWindowHovered()) {
    std::string text = episode_values_text(q, dq, hovered);
    if (offset > 0 && hovered >= offset)
      text.insert(text.find('\n') == std::string::npos ? text.size() : text.find('\n'),
                  " of #" + std::to_string(ep->branch_of) + " (" +
                      std::to_string(hovered - offset) + " of the branch)");
    ImGui::SetTooltip("%s", text.c_str());
    if (replay_.record && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
      replay_.step =
          std::clamp(hovered - offset, 0, std::max(0, int(replay_.record->frames.size()) - 1));
      replay_.playing = false;
    }
  }
}

namespace {
// The curves of the curve menu (Training curves and Runs), in its order.
struct Curve {
  const char* name;
  HistoryField field;
  ImU32 color;
  bool unit;  // on [0, 1]
};
const Curve kCurves[] = {
    {"averaged total reward R_m", HistoryField::AvgReturn, colors::kRobot1, false},
    {"success rate, last 100 episodes", HistoryField::Success100, kGreen, true},
    {"ΔQ per training episode", HistoryField::DeltaQ, kDq, false},
    {"TD loss", HistoryField::Loss, colors::kRobot2, false},
    {"exploration ε", HistoryField::Epsilon, kGrey, true}};
const Curve& curve_of(int i) { return kCurves[std::clamp(i, 0, int(std::size(kCurves)) - 1)]; }
}  // namespace

// A curve's value after each row of a run's progress.csv.
std::vector<float> run_curve(const std::vector<EpisodeRow>& rows, HistoryField f) {
  if (f == HistoryField::Success100) return windowed_success(rows);
  std::vector<float> v;
  v.reserve(rows.size());
  for (const EpisodeRow& r : rows)
    v.push_back(float(f == HistoryField::AvgReturn ? r.avg_return
                      : f == HistoryField::DeltaQ  ? r.delta_q
                      : f == HistoryField::Loss    ? r.loss
                                                   : r.epsilon));
  return v;
}

Series run_overlay_series(const LoadedRun& run, HistoryField field, XAxis axis, int smooth,
                          int points) {
  Series m;
  int64_t longest = 0;
  size_t most = 0;
  double slowest = 0;  // minutes
  for (const auto& r : run.runs)
    if (!r.empty())
      longest = std::max(longest, r.back().step), most = std::max(most, r.size()),
      slowest = std::max(slowest, r.back().wall_time / 60);
  if (longest == 0) return m;
  // Per run: its values and their prefix sums over the finite ones (NaN: no
  // ΔQ, no loss yet), so that any span's mean costs O(1).
  struct Prefix {
    std::vector<double> sum;
    std::vector<int> count;
    double mean(size_t a, size_t b) const {  // rows [a, b)
      const int n = count[b] - count[a];
      return n > 0 ? (sum[b] - sum[a]) / n : NAN;
    }
  };
  std::vector<Prefix> pre;
  for (const auto& r : run.runs) {
    const std::vector<float> v = run_curve(r, field);
    Prefix p;
    p.sum.assign(v.size() + 1, 0);
    p.count.assign(v.size() + 1, 0);
    for (size_t i = 0; i < v.size(); ++i) {
      const bool ok = std::isfinite(v[i]);
      p.sum[i + 1] = p.sum[i] + (ok ? v[i] : 0);
      p.count[i + 1] = p.count[i] + (ok ? 1 : 0);
    }
    pre.push_back(std::move(p));
  }
  // Each run's clock in minutes, as a running maximum.
  std::vector<std::vector<double>> clocks;
  for (const auto& r : run.runs) {
    std::vector<double> t(r.size());
    double most_t = 0;
    for (size_t i = 0; i < r.size(); ++i) t[i] = most_t = std::max(most_t, r[i].wall_time / 60);
    clocks.push_back(std::move(t));
  }
  // The rows before a point of the common grid (interactions, episodes or minutes).
  auto rows_before = [&](const std::vector<EpisodeRow>& rows, double at) -> size_t {
    if (axis == XAxis::Episodes) return std::min(rows.size(), size_t(std::max(0.0, at)));
    if (axis == XAxis::Minutes) {
      // The members' clocks interleave: the rows before the first that ended
      // later than `at` (a running maximum, so the search is well defined).
      const std::vector<double>& t = clocks[size_t(&rows - run.runs.data())];
      return size_t(std::upper_bound(t.begin(), t.end(), at) - t.begin());
    }
    return size_t(std::upper_bound(rows.begin(), rows.end(), int64_t(at),
                                   [](int64_t x, const EpisodeRow& e) { return x < e.step; }) -
                  rows.begin());
  };
  const double span = axis == XAxis::Interactions ? double(longest)
                      : axis == XAxis::Episodes   ? double(most)
                                                  : slowest;
  if (!(span > 0)) return m;
  for (int k = 1; k <= points; ++k) {
    const double x = double(k) / points * span, x0 = double(k - 1) / points * span;
    std::vector<float> v;
    for (size_t r = 0; r < run.runs.size(); ++r) {
      const auto& rows = run.runs[r];
      const size_t end = rows_before(rows, x);  // the point is at the episode end-1
      if (end == 0) continue;
      double y;
      if (smooth > 1) {
        // The centred mean of `smooth` episodes about the point's episode.
        const size_t i = end - 1, half = size_t(smooth / 2);
        y = pre[r].mean(i >= half ? i - half : 0, std::min(rows.size(), i + half + 1));
      } else {
        // The mean of the episodes since the previous point (at least the last).
        const size_t begin = std::min(rows_before(rows, x0), end - 1);
        y = pre[r].mean(begin, end);
      }
      if (std::isfinite(y)) v.push_back(float(y));
    }
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    auto q = [&](double p) {
      const double pos = p * double(v.size() - 1);
      const size_t i = size_t(pos);
      return float(i + 1 < v.size() ? v[i] + (pos - double(i)) * (v[i + 1] - v[i]) : v[i]);
    };
    m.x.push_back(float(x));
    m.y.push_back(q(0.5));
    if (run.runs.size() > 1) m.lo.push_back(q(0.25)), m.hi.push_back(q(0.75));
  }
  return m;
}

void App::draw_training_curves(const Snapshot& s, ImVec2 min, ImVec2 max) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const Curve& cv = curve_of(plots_.curve);
  Series ser = history_series(s.history, cv.field, max.x - min.x, plots_.x_axis, plots_.smooth);
  ser.label = "";
  ser.color = cv.color;
  PlotOptions o;
  o.title = std::string(cv.name) + (plots_.smooth > 1 ? " (smoothed)" : "");
  o.x_label = x_label_of(plots_.x_axis);
  o.integer_x = plots_.x_axis != XAxis::Minutes;
  o.fixed_y = cv.unit;
  o.legend = false;
  // After Reset the run trained here is still on disk (and may be the policy
  // watched): say where its curves are rather than that there was none.
  const std::string reset_note = "Reset cleared the curves of the run trained here (" + s.run_dir +
                                 ");\nadd that folder on the Runs tab to see them again.";
  if (s.history.empty())
    o.empty_note =
        !s.run_dir.empty() && !s.has_trainer
            ? reset_note
            : "No run trained in this session yet: Start training (Training tab),\nor overlay "
              "saved runs and sweeps (Runs tab).";
  plots_.curves = draw_plot(dl, min, max, {ser}, o);
  ser.label = cv.name;  // (no legend: the title names it) the tooltip says what the value is
  curve_hover({ser});
}

namespace {
// The index of a curve's point nearest x (its x sorted; -1: no point).
int nearest_point(const Series& s, float x) {
  if (s.x.empty()) return -1;
  // Past either end by more than half a spacing: the curve has no point there
  // (a run that ended earlier than the x hovered).
  if (s.x.size() == 1) return 0;
  const float half = 0.5f * (s.x.back() - s.x.front()) / float(s.x.size() - 1);
  if (x > s.x.back() + half || x < s.x.front() - half) return -1;
  const size_t i = size_t(std::lower_bound(s.x.begin(), s.x.end(), x) - s.x.begin());
  size_t k = std::min(i, s.x.size() - 1);
  if (i > 0 && (i == s.x.size() || std::abs(s.x[i - 1] - x) <= std::abs(s.x[i] - x))) k = i - 1;
  return int(k);
}
}  // namespace

void App::curve_hover(const std::vector<Series>& series) {
  // Over the curves: each curve's value at the point nearest the mouse, in a
  // tooltip, and on the plot a cursor line at that x with a dot on each curve
  // (draw_plots clears the line's x each frame).
  const PlotLayout& l = plots_.curves;
  const ImVec2 m = ImGui::GetIO().MousePos;
  if (!ImGui::IsWindowHovered() || m.x < l.area_min.x || m.x > l.area_max.x || m.y < l.area_min.y ||
      m.y > l.area_max.y || l.area_max.x <= l.area_min.x)
    return;
  const double x =
      l.x_min + (l.x_max - l.x_min) * (m.x - l.area_min.x) / (l.area_max.x - l.area_min.x);
  const std::string text = curve_values_text(series, float(x), plots_.x_axis);
  if (text.empty()) return;
  ImGui::SetTooltip("%s", text.c_str());
  auto sx = [&](double v) {
    return l.area_min.x +
           float((v - l.x_min) / (l.x_max - l.x_min)) * (l.area_max.x - l.area_min.x);
  };
  auto sy = [&](double v) {
    return l.area_max.y -
           float((v - l.y_min) / (l.y_max - l.y_min)) * (l.area_max.y - l.area_min.y);
  };
  ImDrawList* dl = ImGui::GetWindowDrawList();
  bool line = false;
  for (const Series& s : series) {
    const int k = nearest_point(s, float(x));
    if (k < 0 || !std::isfinite(s.y[size_t(k)])) continue;
    const float at = std::floor(sx(s.x[size_t(k)]));  // (AddLine centres it on the column)
    if (!line) {  // at the x the tooltip reads (the first curve's point)
      dl->AddLine(ImVec2(at, l.area_min.y + 1), ImVec2(at, l.area_max.y - 1), kCursor, 1.f);
      plots_.curve_cursor = at;
      line = true;
    }
    if (s.axis == 0 && l.y_max > l.y_min)
      dl->AddCircleFilled(ImVec2(at, sy(s.y[size_t(k)])), 3.5f, colors::with_alpha(s.color, 255));
  }
}

std::string curve_values_text(const std::vector<Series>& series, float x, XAxis axis) {
  std::string out;
  char buf[160];
  for (const Series& s : series) {
    const int found = nearest_point(s, x);
    if (found < 0) continue;
    const size_t k = size_t(found);
    if (!std::isfinite(s.y[k])) continue;
    if (out.empty()) {
      if (axis == XAxis::Minutes)
        std::snprintf(buf, sizeof buf, "%.1f min", double(s.x[k]));
      else
        std::snprintf(buf, sizeof buf, "%s %.0f",
                      axis == XAxis::Interactions ? "interactions" : "episode", double(s.x[k]));
      out = buf;
    }
    std::snprintf(buf, sizeof buf, "\n%s%s%.4g", s.label.c_str(), s.label.empty() ? "" : ": ",
                  double(s.y[k]));
    out += buf;
  }
  return out;
}

void App::draw_runs_plot(ImVec2 min, ImVec2 max) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const Curve& cv = curve_of(plots_.curve);
  std::vector<Series> series;
  for (const auto& run : plots_.loaded) {
    // One line per run; a group of runs (a sweep's config): median and the
    // interquartile band over a common grid.
    bool any_rows = false;
    for (const auto& r : run.runs) any_rows = any_rows || (!r.empty() && r.back().step > 0);
    if (!any_rows) continue;
    // Each point the mean of the episodes it stands for (smoothing: the
    // centred mean of that many episodes), then the median across runs.
    Series m = run_overlay_series(run, cv.field, plots_.x_axis, plots_.smooth, 120);
    m.label = run.name;
    m.color = run.color;
    // Nothing to draw for this run: its legend entry says why.
    if (m.y.empty())
      m.label += cv.field == HistoryField::DeltaQ ? " (no ΔQ: one controller)" : " (no values)";
    series.push_back(m);
  }
  const bool groups = std::any_of(plots_.loaded.begin(), plots_.loaded.end(),
                                  [](const LoadedRun& r) { return r.runs.size() > 1; });
  PlotOptions o;
  o.title = groups ? std::string(cv.name) + " (a sweep's seeds: median, band: quartiles)"
                   : std::string(cv.name);
  if (plots_.loaded.empty())
    o.empty_note =
        "Add a run or a sweep directory on the Runs tab\nto overlay its training curves here.";
  o.x_label = x_label_of(plots_.x_axis);
  o.integer_x = plots_.x_axis != XAxis::Minutes;
  o.fixed_y = cv.unit;
  plots_.curves = draw_plot(dl, min, max, series, o);
  curve_hover(series);
}

void App::draw_versions_plot(const Snapshot& s, ImVec2 min, ImVec2 max) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  std::vector<Series> series;
  const VersionCurves* vc =
      s.version_curves && replay_.record && s.version_curves->record == replay_.record->id
          ? s.version_curves.get()
          : nullptr;
  if (vc)
    for (size_t k = 0; k < vc->versions.size(); ++k) {
      const ModelVersion& v = s.versions[size_t(vc->versions[k])];
      const int shade = 80 + int(175 * (k + 1) / vc->versions.size());
      Series r1, r2;
      char label[128];
      std::snprintf(label, sizeof label, "%s: robot 1 (ΔQ %.2f)", v.name.c_str(), vc->delta_q[k]);
      r1.label = label;
      r1.color = colors::with_alpha(colors::kRobot1, shade);
      r2.label = v.name + ": robot 2";
      r2.color = colors::with_alpha(colors::kRobot2, shade);
      r1.dashed = r2.dashed = k % 2 == 1;
      for (const auto& m : vc->max_q[k]) r1.y.push_back(m[0]), r2.y.push_back(m[1]);
      series.push_back(r1), series.push_back(r2);
    }
  PlotOptions o;
  o.title = "max-Q along the replayed episode under each model version";
  // What is missing, said as it is: the versions, the episode, or the curves
  // (the worker computes them once both are chosen).
  if (!vc)
    o.empty_note = s.versions.empty()
                       ? "Open a run's checkpoints in the Model tab\n(its model versions)."
                   : plots_.chosen_versions.empty()
                       ? "Choose versions in the Model tab,\nthen replay an episode (Replay tab)."
                   : !replay_.record
                       ? "Replay an episode (Replay tab) to compare\nthe chosen versions along it."
                       : "Computing the chosen versions' Q-values\nalong the replayed episode…";
  o.x_label = "step";
  o.integer_x = true;
  plots_.curves = draw_plot(dl, min, max, series, o);
}

void App::draw_plots(const Snapshot& s) {
  const ImVec2 whole = ImGui::GetCursorScreenPos();
  const ImVec2 whole_avail = ImGui::GetContentRegionAvail();
  // Side by side, each part needs about 13 characters' width for its titles
  // and options; narrower, one part at a time, chosen on a row above.
  const bool compact = whole_avail.x < 30 * ImGui::GetFontSize();
  plots_.curve_cursor = NAN;  // set again by the curves' hover, where they are drawn
  ImVec2 min = whole, avail = whole_avail;
  float left_w = std::floor(0.44f * avail.x), gap = 6;
  if (compact) {
    ImGui::RadioButton("Q", &plots_.compact_view, 0);
    remember("plots Q");
    ImGui::SameLine();
    ImGui::RadioButton("ΔQ", &plots_.compact_view, 1);
    remember("plots ΔQ");
    ImGui::SameLine();
    ImGui::RadioButton("curves", &plots_.compact_view, 2);
    remember("plots curves");
    min = ImVec2(whole.x, ImGui::GetItemRectMax().y + 4);
    avail = ImVec2(whole_avail.x, whole.y + whole_avail.y - min.y);
    if (plots_.compact_view < 2) {
      draw_episode_plots(s, min, ImVec2(min.x + avail.x, min.y + avail.y), plots_.compact_view + 1);
      ImGui::SetCursorScreenPos(whole);
      ImGui::Dummy(whole_avail);
      remember("plots");
      return;
    }
    left_w = 0, gap = 0;
  } else {
    draw_episode_plots(s, min, ImVec2(min.x + left_w, min.y + avail.y));
  }
  // The right part: tabs, the options, then the plot.
  ImGui::SetCursorScreenPos(ImVec2(min.x + left_w + gap, min.y));
  ImGui::BeginGroup();
  // The tabs, then the options, go in rows: each beside the one before while
  // it fits before the panel's edge, else at the start of the next row (a
  // large UI scale in a small window), so that no label is cut off there.
  const float right = min.x + avail.x, fs = ImGui::GetFontSize();
  bool row_start = true;
  // An item w wide with a label of label_w beside it; `row_start` begins a new row.
  auto place = [&](float w, float label_w = 0) {
    if (!row_start) {
      ImGui::SameLine();
      const float label = label_w > 0 ? ImGui::GetStyle().ItemInnerSpacing.x + label_w : 0;
      if (ImGui::GetCursorScreenPos().x + w + label > right) ImGui::NewLine();
    }
    row_start = false;
  };
  const char* tabs[] = {"Training curves", "Runs", "Model versions"};
  if (compact) {  // one menu, so that the plot keeps the rows
    place(fs * 8.5f);
    ImGui::SetNextItemWidth(fs * 8.5f);
    ImGui::Combo("##plot tab", &plots_.tab, tabs, 3);
    remember("plot tab");
  } else {
    for (int i = 0; i < 3; ++i) {
      place(ImGui::GetFrameHeight(), ImGui::CalcTextSize(tabs[i]).x);
      if (ImGui::RadioButton(tabs[i], plots_.tab == i)) plots_.tab = i;
      remember(std::string("plot tab ") + tabs[i]);
    }
    row_start = true;
  }
  // The model versions' plot is of Q along one episode's steps: these three
  // do not apply to it (greyed, in place).
  ImGui::BeginDisabled(plots_.tab == 2);
  const char* names[] = {"curve: reward", "curve: success", "curve: ΔQ", "curve: TD loss",
                         "curve: ε"};
  // Compact: the curve's bare name, beside the tab's menu.
  const char* short_names[] = {"reward", "success", "ΔQ", "TD loss", "ε"};
  const float curve_w = compact ? fs * 5.5f : fs * 8;
  place(curve_w);
  ImGui::SetNextItemWidth(curve_w);
  ImGui::Combo("##curve", &plots_.curve, compact ? short_names : names, 5);
  remember("curve");
  const float x_w = compact ? fs * 8 : fs * 8.5f;
  place(x_w);
  ImGui::SetNextItemWidth(x_w);
  int x_axis = int(plots_.x_axis);
  const char* axes[] = {"x: interactions", "x: episodes", "x: minutes"};
  if (ImGui::Combo("##xaxis", &x_axis, axes, 3)) plots_.x_axis = XAxis(x_axis);
  remember("x axis");
  // Compact: the slider says what it is, with no label beside it.
  const char* smoothing = compact ? "##smoothing" : "smoothing";
  const float smooth_w = compact ? fs * 6 : fs * 7;
  place(smooth_w, compact ? 0.f : ImGui::CalcTextSize(smoothing).x);
  ImGui::SetNextItemWidth(smooth_w);
  ImGui::SliderInt(smoothing, &plots_.smooth, 0, 200,
                   compact             ? (plots_.smooth > 1 ? "smooth %d" : "smooth off")
                   : plots_.smooth > 1 ? "%d episodes"
                                       : "off");
  remember("smoothing");
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
    ImGui::SetTooltip(
        plots_.tab == 2
            ? "Not used by the model versions' plot: it is along one episode's steps"
            : "A centred moving average over this many episodes (training curves and runs)");
  ImGui::EndDisabled();
  ImGui::EndGroup();
  const ImVec2 top(min.x + left_w + gap, ImGui::GetItemRectMax().y + 4);
  const ImVec2 end(min.x + avail.x, min.y + avail.y);
  if (plots_.tab == 0)
    draw_training_curves(s, top, end);
  else if (plots_.tab == 1)
    draw_runs_plot(top, end);
  else
    draw_versions_plot(s, top, end);
  ImGui::SetCursorScreenPos(whole);
  ImGui::Dummy(whole_avail);
  remember("plots");
}

}  // namespace rodcarry::ui
