#pragma once
// The trajectory figure of `rodcarry render` (like the paper's case-study
// figures): the scene with the finished episode, the max-Q curves of both
// robots beneath it, and a title line.
#include <string>
#include <vector>

#include "core/sim/config.h"
#include "core/sim/evaluator.h"
#include "ui/plot.h"

namespace rodcarry::ui {

// Draws into the current ImGui frame's background draw list, filling
// the display.
void draw_trajectory_figure(const TaskConfig& task, const TrialResult& trial, const std::string& title);

// The same layout with any curves beneath the scene (one value per step).
void draw_trajectory_curves(const TaskConfig& task, const TrialResult& trial, const std::vector<Series>& curves,
                            const std::string& title, const std::string& plot_title);

// A grid of finished episodes (the case-study figures): `cols` columns,
// each cell the room with one episode and its label, under a title line.
struct GridCell {
  const TrialResult* trial = nullptr;
  std::string label;
};
void draw_grid_figure(const TaskConfig& task, const std::vector<GridCell>& cells, int cols, const std::string& title,
                      const std::vector<std::string>& column_titles = {});

// "success in 167 steps, 24.4 m travelled, ΔQ 3.21" (ΔQ left out without Q).
std::string trial_summary(const TrialResult& trial, bool has_q);

}  // namespace rodcarry::ui
