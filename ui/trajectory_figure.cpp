#include "ui/trajectory_figure.h"

#include <imgui.h>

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

void draw_trajectory_figure(const TaskConfig& task, const TrialResult& trial, const std::string& title) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float lh = ImGui::GetTextLineHeight();
  dl->AddRectFilled(ImVec2(0, 0), size, colors::kBackground);
  dl->AddText(ImVec2(10, 6), colors::kText, title.c_str());
  const bool has_q = !trial.q.empty();
  const float plot_h = has_q ? std::max(120.f, 0.24f * size.y) : 0.f;
  const ImVec2 scene_min(10, lh + 14), scene_max(size.x - 10, size.y - plot_h - 14);
  const SceneTransform tf = fit_scene(task, scene_min, scene_max);
  draw_room(dl, tf, task);
  draw_episode(dl, tf, task, trial.trajectory, 10);
  if (has_q) {
    std::vector<Series> s(2);
    s[0] = {"robot 1 max Q", {}, colors::kRobot1};
    s[1] = {"robot 2 max Q", {}, colors::kRobot2};
    for (const auto& q : trial.q) {
      s[0].y.push_back(q[0]);
      s[1].y.push_back(q[1]);
    }
    PlotOptions opt;
    opt.title = "max-Q along the episode (paper's reward scale)";
    opt.x_label = "step";
    draw_plot(dl, ImVec2(10, size.y - plot_h - 4), ImVec2(size.x - 10, size.y - 6), s, opt);
  }
}

}  // namespace rodcarry::ui
