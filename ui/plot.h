#pragma once
// Line plots on an ImDrawList (Debian has no ImPlot): axes with "nice" ticks
// and labels, a legend, and an optional hover read-out.
#include <imgui.h>

#include <string>
#include <vector>

namespace rodcarry::ui {

struct Series {
  std::string label;
  std::vector<float> y;  // one value per x = 0, 1, 2, ... (NaN leaves a gap)
  ImU32 color;
};

struct PlotOptions {
  std::string title, x_label;
  float x_scale = 1.f;    // x shown = index * x_scale
  int hover = -1;         // index to read out (-1: none)
  bool fixed_y = false;   // use [y_min, y_max] instead of the data's range
  double y_min = 0, y_max = 1;
};

// Tick positions for [lo, hi] at 1, 2 or 5 × 10^k spacing.
std::vector<double> nice_ticks(double lo, double hi, int target = 5);

// The data index under screen x `mouse_x` for a plot drawn in [min, max] with
// n points, or -1 when the mouse is outside the plot area.
int plot_hover_index(ImVec2 min, ImVec2 max, size_t n, ImVec2 mouse);

void draw_plot(ImDrawList* dl, ImVec2 min, ImVec2 max, const std::vector<Series>& series, const PlotOptions& opt);

}  // namespace rodcarry::ui
