// A real wall contact for the tests: both robots driven forward, turning left
// and right in turn, until the episode ends (within 100 steps).
#pragma once

#include "core/sim/env.h"

namespace rodcarry::test_util {

// The rod north-south near the east wall (inner face x = 5), both robots
// facing east: driven forward they end at that wall.
inline const InitialCondition kFacingTheEastWall{3.9, 0, kPi / 2, 0, 0};

inline StepResult drive_forward_until_done(Env& env, const InitialCondition& start) {
  env.reset(start);
  StepResult r;
  for (int k = 0; k < 100 && !env.done(); ++k)
    r = env.step({k % 2 ? kForwardLeft : kForwardRight, k % 2 ? kForwardLeft : kForwardRight});
  return r;
}

}  // namespace rodcarry::test_util
