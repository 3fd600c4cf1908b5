// "Q-values now": every action's Q for each robot at the step on screen (the
// live step, the replayed step, or the placed start), the greedy one marked;
// the centralized controller's 16 joint actions as a 4 × 4 table.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/sim/learner_layout.h"
#include "core/sim/stats.h"
#include "ui/app.h"

namespace rodcarry::ui {

namespace {
const char* kActionNames[] = {"forward-left", "forward-right", "backward-left", "backward-right"};
const char* kShort[] = {"F-L", "F-R", "B-L", "B-R"};
constexpr ImU32 kGrey = IM_COL32(120, 120, 120, 255);
}  // namespace

void App::draw_q_panel(const Snapshot& s, float height) {
  const float lh = ImGui::GetTextLineHeight();
  const ImVec2 o = ImGui::GetCursorScreenPos();
  const float width = ImGui::GetContentRegionAvail().x;
  ImDrawList* dl = ImGui::GetWindowDrawList();
  // What to show.
  const float* q = nullptr;
  int C = 2, A = 4;
  std::string title = "Q-values now";
  double dq = NAN;
  std::vector<float> probe_values;
  int driven = -1, driven_action = -1;  // the robot a person drove at the step shown, and how
  if (placement_.on) {
    title = "Q-values at the placed start";
    if (s.probe && placement_.probed && s.probe->start == placement_.pose) {
      probe_values = s.probe->action_q;
      C = s.probe->controllers, A = s.probe->actions;
      q = probe_values.data();
      if (C == 2) {
        const GreedyDecision g = greedy_decision(q, C, A);
        dq = std::abs(g.max_q[0] - g.max_q[1]);
      }
    }
  } else {
    int step = 0;
    const EpisodeRecord* ep = shown(s, step);
    if (ep && !ep->action_q.empty()) {
      C = ep->controllers, A = ep->actions;
      const size_t per = size_t(C * A), n = ep->action_q.size() / per;
      size_t k = n - 1;
      if (replay_.record) {
        k = std::min(k, size_t(std::max(0, step)));
        // The last frame is the state the episode ended in: no action was
        // taken there, so its Q-values are those of the step before.
        title = "Q-values at step " + std::to_string(k) +
                (size_t(step) > k ? ", the last action" : " of the replay");
      }
      q = ep->action_q.data() + k * per;
      if (k < ep->driven.size() && ep->driven[k]) {
        driven = ep->driven[k] - 1;
        if (replay_.record && k < ep->tape.actions.size())
          driven_action = ep->tape.actions[k][size_t(driven)];
        else if (!replay_.record)
          driven_action = s.last_actions[size_t(driven)];
      }
      // The running ΔQ up to the step shown (the replayed one, not the live one).
      DeltaQ acc;
      for (size_t i = 0; i <= k && i < ep->max_q.size(); ++i)
        acc.add(ep->max_q[i][0], ep->max_q[i][1]);
      if (C == 2) dq = acc.mean();
    }
  }
  dl->AddText(o, colors::kText, title.c_str());
  if (std::isfinite(dq)) {
    char buf[48];
    // At a placed start ΔQ is of that one state; along an episode its running mean.
    std::snprintf(buf, sizeof buf, placement_.on ? "ΔQ here %.2f" : "running ΔQ %.2f", dq);
    dl->AddText(ImVec2(o.x + width - ImGui::CalcTextSize(buf).x, o.y), kGrey, buf);
  }
  float y = o.y + lh + 6;
  if (!q) {
    const char* why = !placement_.on ? "no Q-values yet"
                      : placement_problem(config_.task, placement_.pose)
                          ? "(an invalid start has no Q-values)"
                      : !(s.has_policy || s.has_trainer) ? "(no model: load one or start training)"
                                                         : "(computing…)";
    dl->AddText(ImVec2(o.x, y), kGrey, why);
  } else if (C == 2) {
    float lo = 1e30f, hi = -1e30f;
    for (int i = 0; i < C * A; ++i) lo = std::min(lo, q[i]), hi = std::max(hi, q[i]);
    if (hi - lo < 1e-3f) hi = lo + 1;
    const float base = lo - 0.15f * (hi - lo);
    float label_w = 0;
    for (const char* n : kActionNames) label_w = std::max(label_w, ImGui::CalcTextSize(n).x);
    label_w = std::max(label_w, ImGui::CalcTextSize("robot 1 (you)").x);
    // The policy's values, also for a robot a person drives: "you" marks their action.
    const float value_w = ImGui::CalcTextSize("-000.0  greedy  you").x;
    const float x0 = o.x + label_w + 8, bar_w = std::max(20.f, width - label_w - 8 - value_w - 6);
    // The bars share one scale, which does not start at zero (the values
    // are close together, far from it): its two ends are labelled on robot
    // 1's row, above the bars' left and right edges.
    char from[24], to[24];
    std::snprintf(from, sizeof from, "%.1f", double(base));
    std::snprintf(to, sizeof to, "%.1f", double(hi));
    const float to_x = x0 + bar_w - ImGui::CalcTextSize(to).x;
    for (int c = 0; c < 2; ++c) {
      const ImU32 colour = c == 0 ? colors::kRobot1 : colors::kRobot2;
      dl->AddText(ImVec2(o.x, y), colour,
                  c == driven ? (c == 0 ? "robot 1 (you)" : "robot 2 (you)")
                              : (c == 0 ? "robot 1" : "robot 2"));
      if (c == 0 && to_x > x0 + ImGui::CalcTextSize(from).x + 8) {
        dl->AddText(ImVec2(x0, y), kGrey, from);
        dl->AddText(ImVec2(to_x, y), kGrey, to);
        dl->AddLine(ImVec2(x0, y + lh - 1), ImVec2(x0, y + lh + 2), kGrey);
        dl->AddLine(ImVec2(x0 + bar_w, y + lh - 1), ImVec2(x0 + bar_w, y + lh + 2), kGrey);
      }
      y += lh + 2;
      const int best = greedy_decision(q, C, A).chosen[size_t(c)];
      for (int a = 0; a < A; ++a) {
        const float v = q[c * A + a];
        const float x1 = x0 + bar_w * (v - base) / (hi - base);
        dl->AddText(ImVec2(o.x, y), a == best ? colors::kText : kGrey, kActionNames[a]);
        dl->AddRectFilled(ImVec2(x0, y + 2), ImVec2(std::max(x0 + 1, x1), y + lh - 1),
                          a == best ? colour : colors::with_alpha(colour, 90));
        char t[48];
        std::snprintf(t, sizeof t, "%.1f%s", double(v), a == best ? "  greedy" : "");
        dl->AddText(ImVec2(x0 + bar_w + 6, y), colors::kText, t);
        if (c == driven && a == driven_action)
          dl->AddText(ImVec2(x0 + bar_w + 6 + ImGui::CalcTextSize(t).x + 8, y), colors::kDriven,
                      "you");
        y += lh + 2;
      }
      y += 4;
    }
  } else {
    // Centralized: rows robot 1's action, columns robot 2's; each cell the joint Q.
    const float head_w = ImGui::CalcTextSize("robot 1 B-R").x + 8;
    const float cell_w = std::floor((width - head_w) / 4), cell_h = lh + 6;
    dl->AddText(ImVec2(o.x + head_w, y), colors::kRobot2, "robot 2 →");
    y += lh + 2;
    for (int b = 0; b < 4; ++b)
      dl->AddText(ImVec2(o.x + head_w + b * cell_w + 4, y), colors::kRobot2, kShort[b]);
    y += lh + 2;
    float lo = 1e30f, hi = -1e30f;
    for (int i = 0; i < kJointActions; ++i) lo = std::min(lo, q[i]), hi = std::max(hi, q[i]);
    const int best = greedy_decision(q, C, A).chosen[0];
    if (hi - lo < 1e-3f) hi = lo + 1;
    for (int a = 0; a < 4; ++a) {
      const std::string row = std::string("robot 1 ") + kShort[a];
      dl->AddText(ImVec2(o.x, y + 3), colors::kRobot1, row.c_str());
      for (int b = 0; b < 4; ++b) {
        const int i = joint_action({a, b});
        const float t = (q[i] - lo) / (hi - lo);
        const ImVec2 p0(o.x + head_w + b * cell_w, y), p1(p0.x + cell_w - 2, y + cell_h - 2);
        dl->AddRectFilled(p0, p1, IM_COL32(int(255 - 150 * t), int(255 - 80 * t), 255, 255));
        if (i == best) dl->AddRect(p0, p1, colors::kText, 0, 0, 2.f);
        char v[24];
        std::snprintf(v, sizeof v, "%.1f", double(q[i]));
        dl->AddText(ImVec2(p0.x + 4, p0.y + 2), colors::kText, v);
      }
      y += cell_h;
    }
    dl->AddText(ImVec2(o.x, y + 2), kGrey, "greedy: the outlined joint action");
  }
  ImGui::Dummy(ImVec2(width, height - 4));
}

}  // namespace rodcarry::ui
