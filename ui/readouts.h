#pragma once
// The Training tab's validation lines and the Observe tab's cells, as text
// (tested against the run's own record and the simulation in
// tests/test_readouts.cpp).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/learn/snapshot.h"

namespace rodcarry::ui {

// "validation 0.915 at 1.00 M per member (every 0.25 M)",
// "validation: first at 0.25 M interactions per member", or "validation off
// (train.select_every = 0)".
std::string validation_line(const Snapshot& s);
// Time to policy, a line per level of kPolicyLevels: "reached 0.90: 2.00 M
// interactions in all, 3.2 min" (interactions of all members together) or
// "reached 0.95: not yet"; none when validation is off.
std::vector<std::string> time_to_policy_lines(const Snapshot& s);

// What robot `robot` (0 or 1) saw at `step` of an episode: its 18 inputs
// (docs/design.md §2: itself, the rod, its teammate, each x, y, θ, ẋ, ẏ, θ̇),
// the observation the policy acted on at that step; at the final frame, which
// no action follows, the last one. None when the episode recorded none.
std::optional<std::array<float, kObsSize>> seen_at(const EpisodeRecord& ep, int step, int robot);
// A body's six inputs in the Observe tab's units: metres, degrees, m/s, °/s
// ("1.23", "-45", "0.50", "-12").
std::array<std::string, 6> observation_cells(const float* six);

}  // namespace rodcarry::ui
