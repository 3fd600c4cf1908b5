#pragma once
// The Training tab's validation lines, as text (tested against the run's
// own record in tests/test_readouts.cpp).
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

}  // namespace rodcarry::ui
