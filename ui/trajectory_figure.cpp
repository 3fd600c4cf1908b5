#include "ui/trajectory_figure.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/sim/error.h"
#include "core/sim/stats.h"
#include "ui/offscreen.h"
#include "ui/plot.h"
#include "ui/scene_view.h"
#include "ui/value_map_view.h"

namespace rodcarry::ui {

namespace {
constexpr ImU32 kDq = IM_COL32(120, 60, 170, 255);

std::vector<Series> q_series(const TrialResult& trial) {
  std::vector<Series> s;
  if (trial.q.empty()) return s;
  s.resize(2);
  s[0].label = "robot 1 max Q", s[0].color = colors::kRobot1;
  s[1].label = "robot 2 max Q", s[1].color = colors::kRobot2;
  for (const auto& q : trial.q) s[0].y.push_back(q[0]), s[1].y.push_back(q[1]);
  return s;
}

// Two controllers (a decentralized policy): the robots' max-Q differ somewhere.
bool two_controllers(const TrialResult& trial) {
  for (const auto& q : trial.q)
    if (q[0] != q[1]) return true;
  return false;
}

Series running_dq(const TrialResult& trial) {
  Series d;
  d.label = "running ΔQ", d.color = kDq;
  DeltaQ acc;
  for (const auto& q : trial.q) {
    acc.add(q[0], q[1]);
    d.y.push_back(float(acc.mean()));
  }
  return d;
}

// A scene fitted into [min, max] with an episode up to `step` (all: -1).
void scene_at(ImDrawList* dl, const TaskConfig& task, const std::vector<Frame>& frames, ImVec2 min,
              ImVec2 max, int step) {
  const SceneTransform tf = fit_scene(task, min, max);
  draw_room(dl, tf, task);
  if (frames.empty()) return;
  if (step < 0 || step >= int(frames.size()) - 1) {
    draw_episode(dl, tf, task, frames, 10);
    return;
  }
  const std::vector<Frame> head(frames.begin(), frames.begin() + step + 1);
  draw_live(dl, tf, task, head, 200);
}
}  // namespace

std::string trial_summary(const TrialResult& t, bool has_q) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s in %d steps, %.1f m travelled", outcome_name(t.outcome),
                t.steps, t.distance);
  std::string s = buf;
  if (t.outcome == Outcome::Wall)
    s +=
        std::string(" (robot ") + std::to_string(t.wall_robot + 1) + ", " + wall_name(t.wall) + ")";
  if (has_q) {
    std::snprintf(buf, sizeof buf, ", ΔQ %.2f", t.delta_q);
    s += buf;
  }
  return s;
}

PlotLayout draw_trajectory_curves(const TaskConfig& task, const TrialResult& trial,
                                  const std::vector<Series>& curves, const std::string& title,
                                  const std::string& plot_title) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float lh = ImGui::GetTextLineHeight();
  dl->AddRectFilled(ImVec2(0, 0), size, colors::kBackground);
  dl->AddText(ImVec2(10, 6), colors::kText, title.c_str());
  const bool has_q = !curves.empty();
  const float plot_h = has_q ? std::max(160.f, 0.28f * size.y) : 0.f;
  scene_at(dl, task, trial.trajectory, ImVec2(10, lh + 14),
           ImVec2(size.x - 10, size.y - plot_h - 14), -1);
  PlotLayout layout;
  if (has_q) {
    PlotOptions opt;
    opt.title = plot_title;
    opt.x_label = "step";
    opt.integer_x = true;
    layout = draw_plot(dl, ImVec2(10, size.y - plot_h - 4), ImVec2(size.x - 10, size.y - 6), curves,
                       opt);
  }
  return layout;
}

PlotLayout draw_trajectory_figure(const TaskConfig& task, const TrialResult& trial,
                                  const std::string& title) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float lh = ImGui::GetTextLineHeight();
  dl->AddRectFilled(ImVec2(0, 0), size, colors::kBackground);
  dl->AddText(ImVec2(10, 6), colors::kText, title.c_str());
  const std::vector<Series> q = q_series(trial);
  const bool two = two_controllers(trial);
  const float plot_h = q.empty() ? 0.f : std::max(180.f, 0.32f * size.y);
  scene_at(dl, task, trial.trajectory, ImVec2(10, lh + 14),
           ImVec2(size.x - 10, size.y - plot_h - 14), -1);
  PlotLayout layout;
  if (q.empty()) return layout;
  const float top = size.y - plot_h - 4, split = two ? std::floor(0.64f * plot_h) : plot_h;
  PlotOptions opt;
  opt.title = "max-Q along the episode (the paper's reward scale)";
  opt.x_label = two ? "" : "step";
  opt.integer_x = true;
  std::vector<Series> curves = q;
  if (!two) curves.resize(1), curves[0].label = "max Q (one controller)";
  layout = draw_plot(dl, ImVec2(10, top), ImVec2(size.x - 10, top + split - 2), curves, opt);
  if (two) {
    PlotOptions d;
    d.title = "ΔQ, running mean along the episode";
    d.x_label = "step";
    d.integer_x = true;
    d.legend = false;
    draw_plot(dl, ImVec2(10, top + split + 2), ImVec2(size.x - 10, size.y - 6), {running_dq(trial)},
              d);
  }
  return layout;
}

namespace {
// Room above the cells: the title line and a line of column titles.
constexpr int kGridTopMax = 64;  // 2 lines of at most 22 px, plus 20
constexpr int kGridCellW = 400, kGridCellH = 430;
constexpr int kGridLineWraps = 3,
              kGridLabelLines = 5;  // lines a label line may wrap onto; lines of a label in all

int grid_rows(int cells, int cols) { return (cells + cols - 1) / std::max(1, cols); }
int grid_width(int cols, int cell) { return 10 + cols * cell; }
int grid_height(int rows, int cell) { return kGridTopMax + 4 + rows * cell; }
// The largest cell a side of `pixels` gives `count` columns (or rows).
int cell_width(int pixels, int cols) { return (pixels - 10) / cols; }
int cell_height(int pixels, int rows) { return (pixels - kGridTopMax - 4) / rows; }
bool grid_fits(int cells, int cell) {
  const int cols = grid_columns(cells), rows = grid_rows(cells, cols);
  return grid_width(cols, cell) <= kMaxImageSide && grid_height(rows, cell) <= kMaxImageSide;
}

// `text` word-wrapped to `width` px: at most `max_lines` lines, the last one
// elided when more remained; a word wider than a line is elided on its own.
std::vector<std::string> wrapped(const std::string& text, float width, int max_lines) {
  std::vector<std::string> lines;
  std::string line, word;
  std::istringstream words(text);
  while (words >> word) {
    const std::string joined = line.empty() ? word : line + " " + word;
    if (line.empty() || ImGui::CalcTextSize(joined.c_str()).x <= width) {
      line = joined;
      continue;
    }
    if (int(lines.size()) + 1 == max_lines) {
      line = joined;  // the rest goes on the last line, elided below
      continue;
    }
    lines.push_back(elided(line, width));
    line = word;
  }
  lines.push_back(elided(line, width));
  return lines;
}

std::string counted(int n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// Refuses more cells than any grid within kMaxImageSide holds.
void check_grid_count(int cells, const std::string& file) {
  if (grid_fits(cells, kGridMinCell)) return;
  int most = 9;
  while (grid_fits(most + 1, kGridMinCell)) ++most;
  throw InputError("--all-cases: " + file + " holds " + std::to_string(cells) +
                   " starts; a grid holds at most " + std::to_string(most) +
                   " (cells of at least " + std::to_string(kGridMinCell) + " px within " +
                   std::to_string(kMaxImageSide) + " px a side): show one with --case K");
}
}  // namespace

int grid_columns(int cells) { return cells <= 9 ? 3 : int(std::ceil(std::sqrt(double(cells)))); }

void grid_default_size(int cells, bool video, const std::string& file, int& width, int& height) {
  if (cells <= 9) {
    // The shipped cases' figure; fewer starts keep its cells, in fewer rows.
    const int missing_rows = 3 - grid_rows(std::max(1, cells), 3);
    width = video ? 1200 : 1500,
    height = video ? 1240 - missing_rows * 390 : 1560 - missing_rows * 497;
    return;
  }
  check_grid_count(cells, file);
  const int cols = grid_columns(cells), rows = grid_rows(cells, cols);
  // The default cell, or the largest square cell that fits.
  width = grid_width(cols, std::min(kGridCellW, cell_width(kMaxImageSide, cols)));
  height = grid_height(rows, std::min(kGridCellH, cell_height(kMaxImageSide, rows)));
}

void check_grid_size(int cells, int width, int height, const std::string& size_text,
                     const std::string& file) {
  check_grid_count(cells, file);
  const int cols = grid_columns(cells), rows = grid_rows(cells, cols);
  if (cell_width(width, cols) >= kGridMinCell && cell_height(height, rows) >= kGridMinCell) return;
  throw InputError("--size " + size_text + ": " + counted(cells, "start", "starts") + " in " +
                   std::to_string(cols) + " columns and " + counted(rows, "row", "rows") +
                   " need at least " + std::to_string(grid_width(cols, kGridMinCell)) + "x" +
                   std::to_string(grid_height(rows, kGridMinCell)) + " (cells of " +
                   std::to_string(kGridMinCell) + " px)");
}

std::vector<std::string> grid_title_lines(const std::string& title, float width, int lines,
                                          const std::string& path) {
  auto words = [](const std::string& text) {
    std::vector<std::string> v;
    std::istringstream in(text);
    for (std::string w; in >> w;) v.push_back(w);
    return v;
  };
  // Whether `text` wraps whole into `shown`: its lines hold all its words.
  std::vector<std::string> shown;
  auto fits = [&](const std::string& text) {
    shown = wrapped(text, width, lines);
    std::string all;
    for (const auto& l : shown) all += l + " ";
    return words(all) == words(text);
  };
  if (fits(title)) return shown;
  const size_t at = path.empty() ? std::string::npos : title.rfind(path);
  if (at == std::string::npos) return shown;  // the end elided
  // Too long: the path loses its beginning, as little of it as makes the
  // title fit (a binary search over its character boundaries).
  std::vector<size_t> cuts;
  for (size_t i = 1; i < path.size(); ++i)
    if ((static_cast<unsigned char>(path[i]) & 0xC0) != 0x80) cuts.push_back(i);
  if (cuts.empty()) return shown;
  auto cut_at = [&](size_t k) {
    return title.substr(0, at) + "…" + path.substr(cuts[k]) + title.substr(at + path.size());
  };
  size_t lo = 0, hi = cuts.size() - 1;
  if (!fits(cut_at(hi))) return shown;  // not even the path's last character fits: the end elided
  while (lo < hi) {
    const size_t mid = (lo + hi) / 2;
    if (fits(cut_at(mid)))
      hi = mid;
    else
      lo = mid + 1;
  }
  fits(cut_at(lo));
  return shown;
}

namespace {
// A video's step counter sits in a place of its own at the right, wide
// enough for any step, so it neither covers the title nor moves as it counts.
void draw_grid_title(ImDrawList* dl, const std::string& title, const std::string& path, int lines,
                     int step) {
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float lh = ImGui::GetTextLineHeight();
  float width = size.x - 20;
  if (step >= 0) {
    const float counter =
        ImGui::CalcTextSize("step 0000000").x;  // task.horizon is at most 1,000,000
    width -= counter + 12;
    dl->AddText(ImVec2(size.x - 10 - counter, 6), colors::kText,
                ("step " + std::to_string(step)).c_str());
  }
  const std::vector<std::string> shown = grid_title_lines(title, width, lines, path);
  for (size_t k = 0; k < shown.size(); ++k)
    dl->AddText(ImVec2(10, 6 + float(k) * lh), colors::kText, shown[k].c_str());
}

void draw_grid_cells(const TaskConfig& task, const std::vector<GridCell>& cells, int cols, int step,
                     const std::string& title, const std::string& path, int title_lines) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float lh = ImGui::GetTextLineHeight();
  dl->AddRectFilled(ImVec2(0, 0), size, colors::kBackground);
  draw_grid_title(dl, title, path, title_lines, step);
  const int rows = grid_rows(int(cells.size()), cols);
  const float top = 2 * lh + 20;
  const float cw = (size.x - 10) / float(cols), ch = (size.y - top - 4) / float(std::max(1, rows));
  // Each line of a label wrapped within its cell (at most 3 lines each, 5 in
  // all), so no label runs into the next cell or is cut at its edge; every room sits
  // under as many lines as the longest label has, so the rooms line up.
  std::vector<std::string> labels(cells.size());
  int most_lines = 1;
  for (size_t i = 0; i < cells.size(); ++i) {
    std::vector<std::string> lines;
    std::string line;
    std::istringstream in(cells[i].label);
    while (std::getline(in, line))
      for (const std::string& l : wrapped(line, cw - 12, kGridLineWraps)) lines.push_back(l);
    if (int(lines.size()) > kGridLabelLines) {
      // The last line shown takes the rest, elided: a label never pushes the rooms out.
      std::string rest = lines[kGridLabelLines - 1];
      for (size_t k = kGridLabelLines; k < lines.size(); ++k) rest += " " + lines[k];
      lines.resize(kGridLabelLines);
      lines.back() = elided(rest, cw - 12);
    }
    for (size_t k = 0; k < lines.size(); ++k) labels[i] += (k ? "\n" : "") + lines[k];
    most_lines = std::max(most_lines, int(lines.size()));
  }
  // One borderless window per cell: each has its own draw list, so the
  // vertex count of a list stays within the 16-bit indices of the OpenGL2 backend.
  for (size_t i = 0; i < cells.size(); ++i) {
    const float x0 = 10 + float(int(i) % cols) * cw, y0 = top + float(int(i) / cols) * ch;
    ImGui::SetNextWindowPos(ImVec2(x0, y0));
    ImGui::SetNextWindowSize(ImVec2(cw, ch));
    ImGui::Begin(("##cell" + std::to_string(i)).c_str(), nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoBackground |
                     ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_NoSavedSettings);
    ImDrawList* cl = ImGui::GetWindowDrawList();
    cl->PushClipRect(ImVec2(x0, y0), ImVec2(x0 + cw, y0 + ch));
    cl->AddText(ImVec2(x0 + 2, y0), colors::kText, labels[i].c_str());
    if (cells[i].trial)
      scene_at(cl, task, cells[i].trial->trajectory, ImVec2(x0, y0 + float(most_lines) * lh + 2),
               ImVec2(x0 + cw - 8, y0 + ch - 6), step);
    cl->PopClipRect();
    ImGui::End();
  }
}

}  // namespace

void draw_grid_figure(const TaskConfig& task, const std::vector<GridCell>& cells, int cols,
                      const std::string& title, const std::vector<std::string>& column_titles,
                      const std::string& path) {
  draw_grid_cells(task, cells, cols, -1, title, path, column_titles.empty() ? 2 : 1);
  if (column_titles.empty()) return;
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float lh = ImGui::GetTextLineHeight(), cw = (size.x - 10) / float(cols);
  for (size_t c = 0; c < column_titles.size() && int(c) < cols; ++c)
    dl->AddText(
        ImVec2(10 + float(c) * cw + 0.5f * (cw - ImGui::CalcTextSize(column_titles[c].c_str()).x),
               lh + 12),
        colors::kText, column_titles[c].c_str());
}

void draw_grid_frame(const TaskConfig& task, const std::vector<GridCell>& cells, int cols, int step,
                     const std::string& title, const std::string& path) {
  draw_grid_cells(task, cells, cols, step, title, path, 2);
}

void draw_trajectory_frame(const TaskConfig& task, const TrialResult& trial, int step,
                           const std::string& title) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float lh = ImGui::GetTextLineHeight();
  dl->AddRectFilled(ImVec2(0, 0), size, colors::kBackground);
  char caption[64];
  std::snprintf(caption, sizeof caption, "   step %d of %d", step, trial.steps);
  dl->AddText(ImVec2(10, 6), colors::kText, (title + caption).c_str());
  // The scene on the left (as tall as the frame), the curves on the right.
  const float scene_w = std::min(size.x * 0.58f, (size.y - lh - 20) * 0.95f);
  scene_at(dl, task, trial.trajectory, ImVec2(10, lh + 14), ImVec2(10 + scene_w, size.y - 6), step);
  std::vector<Series> q = q_series(trial);
  if (q.empty()) return;
  const bool two = two_controllers(trial);
  if (!two) q.resize(1), q[0].label = "max Q (one controller)";
  // The curves up to the step: the rest stays blank, so the plot's axes do not move.
  for (auto& s : q)
    for (size_t i = size_t(std::max(0, step)) + 1; i < s.y.size(); ++i) s.y[i] = NAN;
  const float x0 = 20 + scene_w, top = lh + 14, h = size.y - top - 6;
  PlotOptions opt;
  opt.title = "max-Q (paper scale)";
  opt.x_label = "step";
  opt.integer_x = true;
  opt.hover = std::min(step, int(trial.q.size()) - 1);
  // Fix the range to the whole episode's, so nothing rescales while it plays.
  float lo = 1e30f, hi = -1e30f;
  for (const auto& m : trial.q) lo = std::min({lo, m[0], m[1]}), hi = std::max({hi, m[0], m[1]});
  opt.fixed_y = true, opt.y_min = lo, opt.y_max = hi;
  Series pad;  // keeps the x axis at the whole episode's length
  pad.y.assign(trial.q.size(), NAN);
  q.push_back(pad);
  draw_plot(dl, ImVec2(x0, top), ImVec2(size.x - 10, top + (two ? 0.62f * h : h)), q, opt);
  if (two) {
    Series d = running_dq(trial);
    float dmax = 0;
    for (float v : d.y) dmax = std::max(dmax, v);
    for (size_t i = size_t(std::max(0, step)) + 1; i < d.y.size(); ++i) d.y[i] = NAN;
    PlotOptions o;
    o.title = "running ΔQ";
    o.x_label = "step";
    o.integer_x = true;
    o.legend = false;
    o.fixed_y = true, o.y_min = 0, o.y_max = std::max(1.f, dmax);
    draw_plot(dl, ImVec2(x0, top + 0.62f * h + 6), ImVec2(size.x - 10, size.y - 6), {d, pad}, o);
  }
}

ImVec4 draw_value_map_figure(const TaskConfig& task, const ValueMap& map, double x, double y,
                             const std::string& title) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float lh = ImGui::GetTextLineHeight();
  dl->AddRectFilled(ImVec2(0, 0), size, colors::kBackground);
  dl->AddText(ImVec2(10, 6), colors::kText, title.c_str());
  const SceneTransform tf = fit_scene(task, ImVec2(10, lh + 14), ImVec2(size.x - 10, size.y - 6));
  draw_room(dl, tf, task);
  const ImVec4 legend = draw_value_map(dl, tf, map, ImVec2(size.x - 12, lh + 22));
  const auto c = robot_centres(task, x, y, map.request.phi);
  draw_rod(dl, tf, task, Pose2{x, y, map.request.phi}, colors::kRod, 4.f);
  draw_robot(dl, tf, task, Pose2{c[0].x, c[0].y, map.request.theta1}, colors::kRobot1);
  draw_robot(dl, tf, task, Pose2{c[1].x, c[1].y, map.request.theta2}, colors::kRobot2);
  return legend;
}

}  // namespace rodcarry::ui
