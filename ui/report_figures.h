#pragma once
// The figures of `rodcarry reproduce`, drawn into the current ImGui frame
// (an OffscreenRenderer makes them PNGs): the paper's Fig. 4 (averaged
// reward), the robustness curves beside the paper's, the ΔQ case study and
// the grid of the 9 cases for the three learners.
#include <array>
#include <string>
#include <vector>

#include "core/sim/config.h"
#include "core/sim/evaluator.h"
#include "ui/plot.h"

namespace rodcarry::ui {

// The three learners' colours, in Algo order.
ImU32 learner_color(int learner);

// One curve per learner: x in interactions or episodes, y the averaged
// reward R̄_m (paper Fig. 4).
struct RewardCurve {
  std::string label;
  std::vector<float> x, y;
};
void draw_reward_figure(const std::vector<RewardCurve>& curves, const std::string& x_label);

// Success against σ (left) and against p (right): ours with its 95 % band,
// the paper's dashed with markers.
struct RobustnessCurve {
  std::string label;
  std::array<float, 6> ours, lo, hi, paper;
};
void draw_robustness_figure(const std::vector<RobustnessCurve>& noise,
                            const std::vector<RobustnessCurve>& randomness,
                            const std::string& band_name);

}  // namespace rodcarry::ui
