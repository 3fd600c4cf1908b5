#include "ui/trajectory_figure.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>

#include "ui/plot.h"
#include "ui/scene_view.h"

namespace rodcarry::ui {

std::string trial_summary(const TrialResult& t, bool has_q) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s in %d steps, %.1f m travelled", outcome_name(t.outcome), t.steps, t.distance);
  std::string s = buf;
  if (t.outcome == Outcome::Wall) s += std::string(" (robot ") + std::to_string(t.wall_robot + 1) + ", " + wall_name(t.wall) + ")";
  if (has_q) {
    std::snprintf(buf, sizeof buf, ", dQ %.2f", t.delta_q);
    s += buf;
  }
  return s;
}

void draw_trajectory_curves(const TaskConfig& task, const TrialResult& trial, const std::vector<Series>& curves,
                            const std::string& title, const std::string& plot_title) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float lh = ImGui::GetTextLineHeight();
  dl->AddRectFilled(ImVec2(0, 0), size, colors::kBackground);
  dl->AddText(ImVec2(10, 6), colors::kText, title.c_str());
  const bool has_q = !curves.empty();
  const float plot_h = has_q ? std::max(120.f, 0.24f * size.y) : 0.f;
  const ImVec2 scene_min(10, lh + 14), scene_max(size.x - 10, size.y - plot_h - 14);
  const SceneTransform tf = fit_scene(task, scene_min, scene_max);
  draw_room(dl, tf, task);
  draw_episode(dl, tf, task, trial.trajectory, 10);
  if (has_q) {
    PlotOptions opt;
    opt.title = plot_title;
    opt.x_label = "step";
    draw_plot(dl, ImVec2(10, size.y - plot_h - 4), ImVec2(size.x - 10, size.y - 6), curves, opt);
  }
}

void draw_trajectory_figure(const TaskConfig& task, const TrialResult& trial, const std::string& title) {
  std::vector<Series> s;
  if (!trial.q.empty()) {
    s.resize(2);
    s[0] = {"robot 1 max Q", {}, colors::kRobot1};
    s[1] = {"robot 2 max Q", {}, colors::kRobot2};
    for (const auto& q : trial.q) {
      s[0].y.push_back(q[0]);
      s[1].y.push_back(q[1]);
    }
  }
  draw_trajectory_curves(task, trial, s, title, "max-Q along the episode (paper's reward scale)");
}

void draw_grid_figure(const TaskConfig& task, const std::vector<GridCell>& cells, int cols, const std::string& title,
                      const std::vector<std::string>& column_titles) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float lh = ImGui::GetTextLineHeight();
  dl->AddRectFilled(ImVec2(0, 0), size, colors::kBackground);
  dl->AddText(ImVec2(10, 6), colors::kText, title.c_str());
  const int rows = (int(cells.size()) + cols - 1) / std::max(1, cols);
  const float top = lh + 14 + (column_titles.empty() ? 0.f : lh + 6);
  const float cw = (size.x - 10) / float(cols), ch = (size.y - top - 4) / float(std::max(1, rows));
  for (size_t c = 0; c < column_titles.size() && int(c) < cols; ++c)
    dl->AddText(ImVec2(10 + float(c) * cw + 0.5f * (cw - ImGui::CalcTextSize(column_titles[c].c_str()).x), lh + 12),
                colors::kText, column_titles[c].c_str());
  // One borderless window per cell: each has its own draw list, so the
  // vertex count of a list stays within the 16-bit indices of the OpenGL2 backend.
  for (size_t i = 0; i < cells.size(); ++i) {
    const float x0 = 10 + float(int(i) % cols) * cw, y0 = top + float(int(i) / cols) * ch;
    ImGui::SetNextWindowPos(ImVec2(x0, y0));
    ImGui::SetNextWindowSize(ImVec2(cw, ch));
    ImGui::Begin(("##cell" + std::to_string(i)).c_str(), nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoInputs |
                     ImGuiWindowFlags_NoSavedSettings);
    ImDrawList* cl = ImGui::GetWindowDrawList();
    cl->PushClipRect(ImVec2(x0, y0), ImVec2(x0 + cw, y0 + ch));
    cl->AddText(ImVec2(x0 + 2, y0), colors::kText, cells[i].label.c_str());
    const float lines = float(1 + std::count(cells[i].label.begin(), cells[i].label.end(), '\n'));
    const SceneTransform tf = fit_scene(task, ImVec2(x0, y0 + lines * lh + 2), ImVec2(x0 + cw - 8, y0 + ch - 6));
    draw_room(cl, tf, task);
    if (cells[i].trial) draw_episode(cl, tf, task, cells[i].trial->trajectory, 10);
    cl->PopClipRect();
    ImGui::End();
  }
}

}  // namespace rodcarry::ui
