#pragma once
// The team potential for potential-based shaping (docs/design.md §4): F = γΦ(s') − Φ(s),
// Φ = −k (d1 + d2), where d is a robot's path length to the exit line through
// the doorway, and Φ = 0 at terminal states. One Φ is shared by both robots,
// so it leaves the optimal policy and ΔQ unchanged; Q on the paper's reward
// scale is Q_shaped(s, a) + Φ(s).
#include "core/sim/config.h"

namespace rodcarry {

// Distance to go of a robot centre at (x, y): to the doorway mouth, then
// through it to the line where the robot counts as out.
double distance_to_go(const TaskConfig& task, double x, double y);

// Φ of an observation of robot 1 or 2 (both robots' positions are in it).
double team_potential(const TaskConfig& task, double scale, const float* obs);

// A learner's Q back on the paper's reward scale: Q / reward_scale + Φ(s).
inline double paper_scale_q(double q, double reward_scale, double phi) {
  return q / reward_scale + phi;
}

}  // namespace rodcarry
