#include "core/sim/starts.h"

#include <algorithm>

namespace rodcarry {

double start_gap(const TaskConfig& task, const InitialCondition& ic) {
  const auto c = robot_centres(task, ic.x, ic.y, ic.phi);
  return std::min(disc_clearance(task, c[0], nullptr), disc_clearance(task, c[1], nullptr));
}

InitialCondition draw_start(const TaskConfig& task, StartDistribution dist, Rng& rng,
                            double depth) {
  // Uniform over (x_s, y_s, φ) subject to both discs having the clearance: draw
  // the rod centre where a disc could be at all, keep the draw if both fit.
  const double lim = task.room_half_size - task.robot_radius - task.start_clearance;
  const double y_max = std::min(lim, -task.room_half_size + depth);
  for (;;) {
    const double x = rng.uniform(-lim, lim), y = rng.uniform(-lim, y_max);
    const double phi = rng.uniform(-kPi, kPi);
    InitialCondition ic;
    if (dist == StartDistribution::Paper) {
      const int side = rng.uniform() < 0.5 ? 1 : -1;
      ic = perpendicular_start(x, y, phi, side);
    } else {
      ic = {x, y, wrap_angle(phi), wrap_angle(rng.uniform(-kPi, kPi)),
            wrap_angle(rng.uniform(-kPi, kPi))};
    }
    if (check_start(task, ic)) continue;
    if (dist == StartDistribution::Tight && start_gap(task, ic) > kTightBand) continue;
    return ic;
  }
}

}  // namespace rodcarry
