#include <gtest/gtest.h>

#include "core/sim/env.h"
#include "core/sim/evaluator.h"
#include "core/sim/presets.h"
#include "core/sim/scripted.h"

using namespace rodcarry;

namespace {
Outcome run(Env& env, ScriptedController& sc, const InitialCondition& ic) {
  env.reset(ic);
  sc.reset();
  StepResult r;
  do r = env.step(sc.act(env.state()));
  while (!r.terminated && !r.truncated);
  return r.info.outcome;
}
}  // namespace

TEST(Scripted, CarriesTheRodOutFromMostCaseStudyStarts) {
  TaskConfig t;
  Env env(t);
  ScriptedController sc(t);
  auto cases = load_presets(std::string(RODCARRY_SOURCE_DIR) + "/assets/presets/cases.toml", t);
  int ok = 0;
  for (const auto& c : cases) {
    const Outcome o = run(env, sc, c.start);
    ok += o == Outcome::Success;
    std::printf("  %-58s %s in %d steps\n", c.name.c_str(), outcome_name(o), env.steps());
  }
  EXPECT_GE(ok, 5);
}

TEST(Scripted, SolvesMostRandomStarts) {
  // Far above random play (≈0.3 %): the task as specified is solvable with
  // the four discrete actions.
  TaskConfig t;
  Env env(t, false);
  ScriptedController sc(t);
  int ok = 0;
  const int n = 100;
  for (int i = 0; i < n; ++i) ok += run(env, sc, trial_start(t, 1, i)) == Outcome::Success;
  EXPECT_GE(ok, 60);
}
