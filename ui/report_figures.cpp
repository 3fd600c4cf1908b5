#include "ui/report_figures.h"

#include <imgui.h>

#include "ui/scene_view.h"

namespace rodcarry::ui {

ImU32 learner_color(int learner) {
  static const ImU32 c[3] = {colors::kRobot1, colors::kRobot2, IM_COL32(40, 150, 70, 255)};
  return c[learner % 3];
}

void draw_reward_figure(const std::vector<RewardCurve>& curves, const std::string& x_label) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  dl->AddRectFilled(ImVec2(0, 0), size, colors::kBackground);
  std::vector<Series> s;
  for (size_t i = 0; i < curves.size(); ++i) {
    Series x;
    x.label = curves[i].label;
    x.x = curves[i].x;
    x.y = curves[i].y;
    x.color = learner_color(int(i));
    s.push_back(x);
  }
  PlotOptions o;
  o.title = "averaged total reward R_m per training episode (the paper's reward; its Fig. 4)";
  o.x_label = x_label;
  o.integer_x = true;
  draw_plot(dl, ImVec2(8, 8), ImVec2(size.x - 8, size.y - 8), s, o);
}

void draw_robustness_figure(const std::vector<RobustnessCurve>& noise,
                            const std::vector<RobustnessCurve>& randomness,
                            const std::string& band_name) {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  dl->AddRectFilled(ImVec2(0, 0), size, colors::kBackground);
  const float w = 0.5f * (size.x - 24);
  for (int k = 0; k < 2; ++k) {
    const auto& curves = k == 0 ? noise : randomness;
    std::vector<Series> r;
    for (size_t a = 0; a < curves.size(); ++a) {
      Series ours;
      ours.label = curves[a].label;
      ours.color = learner_color(int(a));
      ours.markers = true;
      Series paper;
      paper.label = "paper " + curves[a].label;
      paper.color = colors::with_alpha(learner_color(int(a)), 200);
      paper.dashed = true;
      paper.markers = true;
      paper.width = 1.5f;
      for (int i = 0; i <= 5; ++i) {
        ours.x.push_back(0.1f * float(i));
        paper.x.push_back(0.1f * float(i));
        ours.y.push_back(curves[a].ours[size_t(i)]);
        ours.lo.push_back(curves[a].lo[size_t(i)]);
        ours.hi.push_back(curves[a].hi[size_t(i)]);
        paper.y.push_back(curves[a].paper[size_t(i)]);
      }
      r.push_back(ours);
      r.push_back(paper);
    }
    PlotOptions o;
    o.title = (k == 0 ? "success against state noise σ" : "success against action randomness p") +
              std::string(" (band: ") + band_name + ")";
    o.x_label = k == 0 ? "σ" : "p";
    o.fixed_y = true;
    o.y_min = 0.3;
    o.y_max = 1.0;
    const float x0 = 8 + (w + 8) * float(k);
    draw_plot(dl, ImVec2(x0, 8), ImVec2(x0 + w, size.y - 8), r, o);
  }
}

}  // namespace rodcarry::ui
