#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/sim/evaluator.h"

using namespace rodcarry;

TEST(Evaluator, RandomPolicyRarelySucceedsAndOutcomesAddUp) {
  TaskConfig t;
  EvalOptions opt;
  opt.trials = 300;
  opt.seed = 1;
  EvalResult r = evaluate(t, RandomPolicy{}, opt);
  EXPECT_EQ(r.success + r.wall + r.timeout, 300);
  EXPECT_LE(r.success_rate, 0.02);
  EXPECT_GT(r.wall, 150);  // random play mostly ends on a wall
  EXPECT_FALSE(r.delta_q_mean);  // no Q-values, no ΔQ
  auto j = nlohmann::json::parse(eval_json(r));
  EXPECT_EQ(j["trials"], 300);
  EXPECT_EQ(j["outcomes"]["wall"], r.wall);
  EXPECT_FALSE(j.contains("delta_q"));
}

TEST(Evaluator, ResultsDoNotDependOnThreadsOrBatch) {
  TaskConfig t;
  EvalOptions a;
  a.trials = 40;
  a.seed = 3;
  a.threads = 1;
  a.batch = 7;
  EvalOptions b = a;
  b.threads = 2;
  b.batch = 16;
  EvalResult ra = evaluate(t, RandomPolicy{}, a), rb = evaluate(t, RandomPolicy{}, b);
  ASSERT_EQ(ra.per_trial.size(), rb.per_trial.size());
  for (size_t i = 0; i < ra.per_trial.size(); ++i) {
    EXPECT_EQ(ra.per_trial[i].outcome, rb.per_trial[i].outcome) << i;
    EXPECT_EQ(ra.per_trial[i].steps, rb.per_trial[i].steps) << i;
    EXPECT_EQ(ra.per_trial[i].distance, rb.per_trial[i].distance) << i;
  }
}

TEST(Evaluator, NoiseAndActionRandomnessChangeTheRunDeterministically) {
  TaskConfig t;
  EvalOptions base;
  base.trials = 20;
  base.seed = 4;
  EvalOptions noisy = base;
  noisy.action_random = 0.5;
  EvalResult r0 = evaluate(t, RandomPolicy{}, base);
  EvalResult r1 = evaluate(t, RandomPolicy{}, noisy), r2 = evaluate(t, RandomPolicy{}, noisy);
  int differ = 0;
  for (int i = 0; i < 20; ++i) {
    differ += r0.per_trial[i].steps != r1.per_trial[i].steps;
    EXPECT_EQ(r1.per_trial[i].steps, r2.per_trial[i].steps);
  }
  EXPECT_GT(differ, 5);
  // Every trial starts from trial_start(seed, i).
  EvalOptions keep = base;
  keep.trials = 3;
  keep.keep_trajectories = true;
  EvalResult rk = evaluate(t, RandomPolicy{}, keep);
  EXPECT_NEAR(rk.per_trial[2].trajectory.front().rod.x, trial_start(t, 4, 2).x, 1e-6);
}
