#pragma once
// The value map (docs/app.md, "Using it", the value map): a policy's values over a grid of
// rod-centre positions for one rod angle and pair of headings, in one batched
// forward pass per network. Grid cells whose start the placement check
// refuses are NaN.
#include "core/learn/model_policy.h"
#include "core/learn/snapshot.h"

namespace rodcarry {

ValueMap compute_value_map(ModelPolicy& policy, const TaskConfig& task,
                           const ValueMapRequest& request);

// The observations of a start, both robots (2 × 18 floats), all at rest.
std::array<Obs, 2> start_observation(const TaskConfig& task, const InitialCondition& ic);

}  // namespace rodcarry
