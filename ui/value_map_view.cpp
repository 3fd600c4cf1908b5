#include "ui/value_map_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace rodcarry::ui {

namespace {
// The greedy actions: one robot's action (of the joint action 4·a1 + a2 the
// map holds) picks the colour. Greens forward, purples backward: not the
// robots' blue and orange, which would read as "robot 1" and "robot 2".
ImU32 action_colour(int joint, int robot) {
  static const ImU32 c[4] = {IM_COL32(30, 130, 60, 170), IM_COL32(150, 210, 120, 170),
                             IM_COL32(120, 60, 170, 170), IM_COL32(205, 165, 230, 170)};
  return c[std::clamp(robot == 0 ? joint / kActions : joint % kActions, 0, 3)];
}
const char* kActionShort[] = {"forward-left", "forward-right", "backward-left", "backward-right"};
}  // namespace

ImU32 map_colour(float t, int alpha) {
  static const float stops[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(t, 0.f, 1.f) * 4;
  const int i = std::min(3, int(t));
  const float f = t - float(i);
  float c[3];
  for (int k = 0; k < 3; ++k) c[k] = stops[i][k] + f * (stops[i + 1][k] - stops[i][k]);
  return IM_COL32(int(c[0]), int(c[1]), int(c[2]), alpha);
}

ImVec4 draw_value_map(ImDrawList* dl, const SceneTransform& tf, const ValueMap& m, ImVec2 legend) {
  const int n = m.request.n;
  const bool actions = m.request.kind == MapKind::Action || m.request.kind == MapKind::Action2;
  const int robot = m.request.kind == MapKind::Action2 ? 1 : 0;
  const float span = std::max(1e-6f, m.vmax - m.vmin);
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      const float v = m.value[size_t(iy * n + ix)];
      if (!std::isfinite(v)) continue;
      const double cx = m.x0 + ix * m.cell, cy = m.y0 + iy * m.cell;
      const ImU32 col = actions ? action_colour(int(m.action[size_t(iy * n + ix)]), robot)
                                : map_colour((v - m.vmin) / span);
      dl->AddRectFilled(tf.to_screen(cx - 0.5 * m.cell, cy + 0.5 * m.cell),
                        tf.to_screen(cx + 0.5 * m.cell, cy - 0.5 * m.cell), col);
    }
  // The legend: a title, then the colour bar with its two ends (or the four actions).
  const float lh = ImGui::GetTextLineHeight(), bar_w = 16;
  const std::string title =
      std::string(map_kind_name(m.request.kind)) + (actions ? "" : ", paper scale");
  float width = ImGui::CalcTextSize(title.c_str()).x;
  if (actions)
    for (const char* a : kActionShort)
      width = std::max(width, bar_w + 6 + ImGui::CalcTextSize(a).x);
  const float height = actions ? 5 * (lh + 2) + 4 : lh + 4 + 5 * lh;
  const ImVec2 a(legend.x - width - 8, legend.y - 4), b(legend.x + 4, legend.y + height + 4);
  dl->AddRectFilled(a, b, IM_COL32(255, 255, 255, 230));
  dl->AddRect(a, b, IM_COL32(160, 160, 160, 255));
  float y = legend.y;
  dl->AddText(ImVec2(legend.x - ImGui::CalcTextSize(title.c_str()).x, y), colors::kText,
              title.c_str());
  y += lh + 4;
  if (actions) {
    for (int k = 0; k < 4; ++k) {
      dl->AddRectFilled(ImVec2(legend.x - bar_w, y), ImVec2(legend.x, y + lh - 2),
                        action_colour(k * kActions, 0) | 0xFF000000);
      dl->AddText(ImVec2(legend.x - bar_w - 6 - ImGui::CalcTextSize(kActionShort[k]).x, y),
                  colors::kText, kActionShort[k]);
      y += lh + 2;
    }
  } else {
    const float h = 5 * lh;
    for (int k = 0; k < 32; ++k) {
      const float t0 = float(k) / 32, t1 = float(k + 1) / 32;
      dl->AddRectFilled(ImVec2(legend.x - bar_w, y + h * (1 - t1)),
                        ImVec2(legend.x, y + h * (1 - t0)), map_colour(t0 + 0.5f / 32, 255));
    }
    char hi[32], lo[32];
    std::snprintf(hi, sizeof hi, "%.1f", double(m.vmax));
    std::snprintf(lo, sizeof lo, "%.1f", double(m.vmin));
    dl->AddText(ImVec2(legend.x - bar_w - 6 - ImGui::CalcTextSize(hi).x, y), colors::kText, hi);
    dl->AddText(ImVec2(legend.x - bar_w - 6 - ImGui::CalcTextSize(lo).x, y + h - lh), colors::kText,
                lo);
  }
  return ImVec4(a.x, a.y, b.x, b.y);
}

}  // namespace rodcarry::ui
