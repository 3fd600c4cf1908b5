#include "core/sim/starts.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include "core/sim/error.h"

namespace rodcarry {

double start_gap(const TaskConfig& task, const InitialCondition& ic) {
  const auto c = robot_centres(task, ic.x, ic.y, ic.phi);
  return std::min(disc_clearance(task, c[0], nullptr), disc_clearance(task, c[1], nullptr));
}

namespace {
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace

std::optional<std::string> start_distribution_problem(const TaskConfig& task,
                                                      StartDistribution dist, double depth) {
  if (dist == StartDistribution::Tight && !(task.start_clearance < kTightBand))
    return "tight starts put a robot within " + num(kTightBand) +
           " m of a wall, but task.start_clearance = " + num(task.start_clearance) +
           " keeps every robot at least that far from the walls (accepted: task.start_clearance "
           "below " +
           num(kTightBand) + " with tight starts, or other starts)";
  // The rod needs room between the walls' clearances, lying flat.
  const double room = 2 * (task.room_half_size - task.robot_radius - task.start_clearance);
  if (!(task.rod_length < room))
    return "task.rod_length = " + num(task.rod_length) +
           " does not fit in the room (task.room_half_size = " + num(task.room_half_size) +
           ") with task.robot_radius = " + num(task.robot_radius) +
           " and task.start_clearance = " + num(task.start_clearance) + " at both ends";
  if (depth < std::numeric_limits<double>::infinity() &&
      !(depth > task.robot_radius + task.start_clearance))
    return "train.door_start_depth = " + num(depth) +
           " leaves no room for a robot by the south wall: it must exceed task.robot_radius + "
           "task.start_clearance = " +
           num(task.robot_radius + task.start_clearance);
  return std::nullopt;
}

InitialCondition draw_start(const TaskConfig& task, StartDistribution dist, Rng& rng,
                            double depth) {
  // Uniform over (x_s, y_s, φ) subject to both discs having the clearance: draw
  // the rod centre where a disc could be at all, keep the draw if both fit.
  const double lim = task.room_half_size - task.robot_radius - task.start_clearance;
  const double y_max = std::min(lim, -task.room_half_size + depth);
  for (int attempt = 0;; ++attempt) {
    if (attempt == kMaxStartDraws) {
      const auto why = start_distribution_problem(task, dist, depth);
      throw InputError("no " + std::string(name_of(dist)) + " start found in " +
                       std::to_string(kMaxStartDraws) + " draws: " +
                       (why ? *why
                            : "task.start_clearance = " + num(task.start_clearance) +
                                  ", task.robot_radius = " + num(task.robot_radius) +
                                  " and task.rod_length = " + num(task.rod_length) +
                                  " leave almost no room for one (accepted: a smaller "
                                  "task.start_clearance)"));
    }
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
