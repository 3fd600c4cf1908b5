#pragma once
// The trajectory figure of `rodcarry render` (like the paper's case-study
// figures): the scene with the finished episode, the max-Q curves of both
// robots beneath it, and a title line.
#include <string>

#include "core/config.h"
#include "core/evaluator.h"

namespace rodcarry::ui {

// Draws into the current ImGui frame's background draw list, filling
// the display.
void draw_trajectory_figure(const TaskConfig& task, const TrialResult& trial, const std::string& title);

// "success in 167 steps, 24.4 m travelled, ΔQ 3.21" (ΔQ left out without Q).
std::string trial_summary(const TrialResult& trial, bool has_q);

}  // namespace rodcarry::ui
