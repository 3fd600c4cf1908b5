#pragma once
// Named start distributions (docs/design.md §3), shared by training,
// evaluation, validation, reproduce and the app:
// - paper: the rod centre and angle uniform over the valid set, both headings
//   perpendicular to the rod and facing the same (random) side;
// - any:   every start the placement check accepts: the rod centre and angle
//   uniform over the valid set, each heading uniform in (-π, π] on its own;
// - tight: `any` starts with a robot disc within kTightBand of a wall, a
//   corner or a door jamb.
// All velocities are zero. Draws are rejection sampling, so each distribution
// is uniform over its set.
#include <limits>
#include <optional>
#include <string>

#include "core/sim/config.h"
#include "core/sim/geometry.h"
#include "core/sim/rng.h"

namespace rodcarry {

// StartDistribution is declared with the config's other named choices
// (core/sim/config.h): name_of() and parse_or_throw<StartDistribution>().

// Tight starts: the smallest gap between a robot disc and a wall is at most this (m).
constexpr double kTightBand = 0.5;

// Draws are bounded: a distribution that yields no start in this many
// attempts is refused (InputError naming the keys) rather than sampled forever.
constexpr int kMaxStartDraws = 2000000;

// Why `dist` (with door-side starts within `depth` of the south wall, when
// finite) cannot be drawn for `task`, naming the keys that make it empty;
// nullopt when it can. Checked up front by evaluation and by the config.
std::optional<std::string> start_distribution_problem(
    const TaskConfig& task, StartDistribution dist,
    double depth = std::numeric_limits<double>::infinity());

// A start from `dist`. With `depth` below the room's size, the rod centre is
// drawn within `depth` of the south wall's inner face (the door-side
// curriculum of training). Throws InputError (the reason, naming the keys)
// when no start is found in kMaxStartDraws attempts.
InitialCondition draw_start(const TaskConfig& task, StartDistribution dist, Rng& rng,
                            double depth = std::numeric_limits<double>::infinity());

// The smallest gap between either robot disc and any wall (m).
double start_gap(const TaskConfig& task, const InitialCondition& ic);

}  // namespace rodcarry
