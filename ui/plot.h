#pragma once
// Line plots on an ImDrawList (Debian has no ImPlot). The layout keeps every
// text out of the data: title and hover read-out on the first row, the legend
// on the rows below it, then the data area with the y tick labels to its left
// (and a second axis's to its right), the x tick labels under it and the x
// label under those. draw_plot() returns every box it drew, so tests check
// that no two overlap.
#include <imgui.h>

#include <string>
#include <vector>

namespace rodcarry::ui {

struct Series {
  std::string label;
  std::vector<float> y;  // values (NaN leaves a gap)
  ImU32 color = IM_COL32(0, 0, 0, 255);
  std::vector<float> x;  // x of each value; empty: 0, 1, 2, ... times PlotOptions::x_scale
  std::vector<float> lo,
      hi;                // an optional band (same length as y), drawn translucent under the line
  bool dashed = false;   // dashes, to tell a reference line from ours in print
  bool markers = false;  // a marker on every point (few-point series)
  int axis = 0;          // 0: the left y axis, 1: the right one (its own range)
  float width = 1.8f;
};

struct PlotOptions {
  std::string title, x_label;
  std::string
      x_name;  // what x is called in the hover read-out ("step 23"); empty: x_label, else "x"
  std::string y2_label;  // names the right axis in its legend entries ("right axis: ...")
  float x_scale = 1.f;   // x shown = index * x_scale (for series without x)
  int hover = -1;        // index to read out (-1: none); its values go to the title row
  bool fixed_y = false;  // use [y_min, y_max] for the left axis instead of the data's range
  double y_min = 0, y_max = 1;
  int smooth = 0;          // centred moving average over this many points (0: none)
  bool integer_x = false;  // x counts something (steps, episodes): no ticks between whole numbers
  std::string empty_note;  // said in the data area while no series has a value (lines split at
                           // '\n', centred)
  bool legend = true;
};

struct PlotBox {
  ImVec2 min, max;
  std::string text;  // what was written there
};
struct PlotLayout {
  ImVec2 area_min, area_max;                          // the data area
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;  // what its edges stand for (left axis)
  std::vector<PlotBox> texts;  // every text drawn (title, legend entries, ticks, labels)
};

// Tick positions for [lo, hi] at 1, 2 or 5 × 10^k spacing.
std::vector<double> nice_ticks(double lo, double hi, int target = 5);
// Compact tick text: 15000 → "15k", 2e6 → "2M", 0.25 → "0.25". The unit
// follows the larger of |v| and |axis_max| (the axis's largest tick), so that
// every label of an axis is in one unit: 5000 beside 35k reads "5k".
std::string tick_text(double v, double axis_max = 0);

// The data area of a plot drawn in [min, max] with these series and options.
void plot_area(ImVec2 min, ImVec2 max, const std::vector<Series>& series, const PlotOptions& opt,
               ImVec2& a, ImVec2& b);
// The data index under the mouse for n points (-1 outside the data area).
int plot_hover_index(ImVec2 min, ImVec2 max, const std::vector<Series>& series,
                     const PlotOptions& opt, size_t n, ImVec2 mouse);

// The longest UTF-8 prefix of s that fits in w pixels, with "…" after it
// (s itself when it fits), in the current font.
std::string elided(const std::string& s, float w);

PlotLayout draw_plot(ImDrawList* dl, ImVec2 min, ImVec2 max, const std::vector<Series>& series,
                     const PlotOptions& opt);

// Centred moving average over `window` points, NaN-aware.
std::vector<float> smoothed(const std::vector<float>& y, int window);

}  // namespace rodcarry::ui
