#pragma once
// The figures of `rodcarry render` (like the paper's case-study figures):
// the scene with a finished episode and the max-Q curves of both robots, a
// grid of episodes, the frames of a video (the scene at one step beside the
// curves) and a value map with its scale. Each draws into the current ImGui
// frame, filling the display.
#include <string>
#include <vector>

#include "core/learn/snapshot.h"
#include "core/sim/config.h"
#include "core/sim/evaluator.h"
#include "ui/plot.h"

namespace rodcarry::ui {

// The finished episode above its max-Q curves (and ΔQ in its own plot when
// both robots have Q). Returns the Q plot's layout.
PlotLayout draw_trajectory_figure(const TaskConfig& task, const TrialResult& trial,
                                  const std::string& title);

// The same layout with any curves beneath the scene (one value per step).
PlotLayout draw_trajectory_curves(const TaskConfig& task, const TrialResult& trial,
                                  const std::vector<Series>& curves, const std::string& title,
                                  const std::string& plot_title);

// A grid of finished episodes: `cols` columns, each cell the room with one
// episode and its label, under the title (wrapped onto two lines when it is
// too long, one when column titles take the second).
struct GridCell {
  const TrialResult* trial = nullptr;
  std::string label;
};
void draw_grid_figure(const TaskConfig& task, const std::vector<GridCell>& cells, int cols,
                      const std::string& title, const std::vector<std::string>& column_titles = {},
                      const std::string& path = "");

// The grid of `render --all-cases`. Up to 9 cells: 3 columns (the figure of
// the shipped cases); more: ceil(sqrt(n)) columns, so that a failures file
// of hundreds of starts still gives every cell a legible room and label
// (each label line is wrapped to its cell, never run into the next; a label
// shows at most 5 lines, the last elided).
constexpr int kGridMinCell = 240;  // px a side below which a cell is refused
int grid_columns(int cells);
// The image size when --size is not given: up to 9 cells the fixed figure
// (1500x1560, or 1200x1240 for a video; one or two rows of its cells for
// fewer than 7), else cells of 400x430 px, shrunk
// towards kGridMinCell to stay within kMaxImageSide. Throws InputError
// (naming `file` and the most a grid holds) when n cells cannot fit.
void grid_default_size(int cells, bool video, const std::string& file, int& width, int& height);
// Throws InputError naming `size_text` and the smallest size that fits when a
// width x height image leaves the n cells less than kGridMinCell px a side
// (or, as grid_default_size, naming `file` when no size fits them).
void check_grid_size(int cells, int width, int height, const std::string& size_text,
                     const std::string& file);

// One video frame: the scene at `step` (the path so far) beside the max-Q
// curves with a cursor at that step.
void draw_trajectory_frame(const TaskConfig& task, const TrialResult& trial, int step,
                           const std::string& title);
// A grid's title on at most `lines` lines of `width` px (inside an ImGui
// frame): word-wrapped, and when that is not enough `path` (its last occurrence in the
// title: the --presets file) loses as much of its beginning as it
// must, so the file's name and the count after it stay in view; the rest of
// the title is kept whole. Without `path`, or when even that cannot fit, the
// end is elided. Runs of spaces show as one.
std::vector<std::string> grid_title_lines(const std::string& title, float width, int lines,
                                          const std::string& path = "");
// One video frame of a grid: every cell at `step` (an ended episode stays at its end),
// with the step counted at the top right.
void draw_grid_frame(const TaskConfig& task, const std::vector<GridCell>& cells, int cols, int step,
                     const std::string& title, const std::string& path = "");

// The room with a value map, its legend, and the assembly at the map's pose
// (rod centre x, y).
// Returns the legend's rectangle (min x, min y, max x, max y).
ImVec4 draw_value_map_figure(const TaskConfig& task, const ValueMap& map, double x, double y,
                             const std::string& title);

// "success in 167 steps, 24.4 m travelled, ΔQ 3.21" (ΔQ left out without Q).
std::string trial_summary(const TrialResult& trial, bool has_q);

}  // namespace rodcarry::ui
