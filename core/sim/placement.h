#pragma once
// Placing the robots by hand (docs/design.md §8), apart from any UI: which part of the
// assembly a point is on, dragging a robot or the rod, rotating the rod or a
// robot's heading, and whether the result is a valid start. The app maps mouse
// events to these calls; the tests call them directly.
#include <optional>
#include <string>

#include "core/sim/config.h"
#include "core/sim/geometry.h"

namespace rodcarry {

enum class Part { None = -1, Robot1 = 0, Robot2 = 1, Rod = 2 };

// The part under world point p: a robot disc first, then the rod (within
// `rod_pick` metres of its centre line), else None.
Part hit_test(const TaskConfig& task, const InitialCondition& ic, Vec2 p, double rod_pick = 0.15);

// Drags `part` by the mouse moving from `from` to `to` (world metres). The rod
// moves rigidly; a robot swings the rod about the other robot, which stays put
// (the rod length is fixed), and both headings turn with the rod.
InitialCondition drag(const TaskConfig& task, const InitialCondition& ic, Part part, Vec2 from,
                      Vec2 to);

// Rotates by `angle` radians: the rod about its centre (headings turn with it),
// or one robot's heading alone.
InitialCondition rotate(const InitialCondition& ic, Part part, double angle);

// Validity of a hand-placed start: empty when valid, else the offending part
// and the reason in words (the rules of check_start).
std::optional<StartProblem> placement_problem(const TaskConfig& task, const InitialCondition& ic);

}  // namespace rodcarry
