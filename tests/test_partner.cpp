// Cross-play (core/sim/partner.h): the scripted controller as a policy, and
// pairs of controllers, on the real task with the shipped models.
#include <gtest/gtest.h>

#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/sim/assets.h"
#include "core/sim/env.h"
#include "core/sim/partner.h"

using namespace rodcarry;

namespace {
std::unique_ptr<ModelPolicy> model(const std::string& role, const TaskConfig& t) {
  return std::make_unique<ModelPolicy>(
      load_model(std::string(RODCARRY_SOURCE_DIR) + "/assets/models/" + role), t);
}
EvalOptions any_starts(int trials, uint64_t seed) {
  EvalOptions o;
  o.trials = trials;
  o.seed = seed;
  o.distribution = StartDistribution::Any;
  return o;
}
void expect_same_trials(const EvalResult& a, const EvalResult& b) {
  ASSERT_EQ(a.per_trial.size(), b.per_trial.size());
  for (size_t i = 0; i < a.per_trial.size(); ++i) {
    EXPECT_EQ(a.per_trial[i].outcome, b.per_trial[i].outcome) << "trial " << i;
    EXPECT_EQ(a.per_trial[i].steps, b.per_trial[i].steps) << "trial " << i;
    EXPECT_EQ(a.per_trial[i].distance, b.per_trial[i].distance) << "trial " << i;
  }
}
}  // namespace

TEST(Partner, ScriptedPolicyDrivesAsTheControllerOnTheWorldState) {
  // The policy reads the state from robot 1's observation (floats); the
  // controller run by hand reads the world's doubles. They agree trial for trial.
  TaskConfig t;
  const EvalOptions opt = any_starts(60, 11);
  const EvalResult r = evaluate(t, ScriptedPolicy(t), opt);
  Env env(t, false);
  ScriptedController sc(t);
  int same = 0, success = 0;
  for (int i = 0; i < opt.trials; ++i) {
    env.reset(trial_start(t, opt.seed, i, opt.distribution));
    sc.reset();
    StepResult s;
    do s = env.step(sc.act(env.state()));
    while (!s.terminated && !s.truncated);
    same += s.info.outcome == r.per_trial[size_t(i)].outcome &&
            env.steps() == r.per_trial[size_t(i)].steps;
    success += s.info.outcome == Outcome::Success;
  }
  EXPECT_GE(same, opt.trials - 2);
  EXPECT_GT(success, opt.trials / 2);  // it is a real controller, far above random play
  EXPECT_NEAR(r.success, success, 2);
}

TEST(Partner, ScriptedMemoryIsPerTrialWhateverTheThreadsAndBatch) {
  // Its leader and direction are remembered per slot: trials that share a
  // slot one after the other, or run in another batch, end the same.
  TaskConfig t;
  EvalOptions a = any_starts(40, 5);
  a.threads = 1, a.batch = 3;
  EvalOptions b = a;
  b.threads = 2, b.batch = 16;
  expect_same_trials(evaluate(t, ScriptedPolicy(t), a), evaluate(t, ScriptedPolicy(t), b));
}

TEST(Partner, AModelPairedWithACopyOfItselfDrivesAsTheModel) {
  // The diagonal of the cross-play table: each learner, homogeneous (one
  // network for both robots), heterogeneous (one per robot) and centralized
  // (the joint action's halves).
  TaskConfig t;
  for (const char* role :
       {"one-training/homogeneous", "one-training/heterogeneous", "one-training/centralized"}) {
    SCOPED_TRACE(role);
    const EvalOptions opt = any_starts(48, 7);
    const EvalResult alone = evaluate(t, *model(role, t), opt);
    const EvalResult pair = evaluate(t, PairPolicy(model(role, t), model(role, t)), opt);
    expect_same_trials(alone, pair);
    EXPECT_EQ(alone.success, pair.success);
    if (alone.delta_q_mean) {
      ASSERT_TRUE(pair.delta_q_mean);
      EXPECT_EQ(*alone.delta_q_mean, *pair.delta_q_mean);
    }
  }
}

TEST(Partner, EachRobotTakesItsOwnControllersAction) {
  // Heterogeneous robot 1 with a scripted robot 2: step by step robot 1 does
  // what the model's robot-1 network chooses and robot 2 what the scripted
  // controller chooses, at the same observations.
  TaskConfig t;
  PairPolicy pair(model("one-training/heterogeneous", t), std::make_unique<ScriptedPolicy>(t));
  auto m = model("one-training/heterogeneous", t);
  ScriptedPolicy sc(t);
  Env env(t, false);
  env.reset(trial_start(t, 3, 0, StartDistribution::Any));
  pair.begin(0);
  sc.begin(0);
  int differ = 0;
  for (int k = 0; k < 150 && !env.done(); ++k) {
    const auto o = env.observe();
    float obs[2 * kObsSize];
    std::copy(o[0].begin(), o[0].end(), obs);
    std::copy(o[1].begin(), o[1].end(), obs + kObsSize);
    Decision dp, dm, ds;
    pair.act(obs, 1, nullptr, &dp);
    m->act(obs, 1, nullptr, &dm);
    sc.act(obs, 1, nullptr, &ds);
    ASSERT_EQ(dp.actions[0], dm.actions[0]) << "step " << k;
    ASSERT_EQ(dp.actions[1], ds.actions[1]) << "step " << k;
    differ += dm.actions[1] != ds.actions[1];
    env.step(dp.actions);
  }
  EXPECT_GT(differ, 0);        // the model's own robot 2 would have driven otherwise
  EXPECT_FALSE(pair.has_q());  // the scripted robot has no Q-values: no ΔQ
}

TEST(Partner, EpsilonMakesOnlyThePartnerActAtRandom) {
  // ε = 1 on robot 2: robot 1 stays the scripted controller's, robot 2 is
  // uniformly random (each action about a quarter of the time).
  TaskConfig t;
  PairPolicy pair(std::make_unique<ScriptedPolicy>(t), std::make_unique<ScriptedPolicy>(t), {0, 1});
  ScriptedPolicy sc(t);
  Env env(t, false);
  env.reset(trial_start(t, 9, 0, StartDistribution::Any));
  pair.begin(0);
  sc.begin(0);
  Rng rng(9, 1);
  std::array<int, 4> counts{};
  for (int k = 0; k < 400; ++k) {
    const auto o = env.observe();
    float obs[2 * kObsSize];
    std::copy(o[0].begin(), o[0].end(), obs);
    std::copy(o[1].begin(), o[1].end(), obs + kObsSize);
    Decision dp, ds;
    pair.act(obs, 1, &rng, &dp);
    sc.act(obs, 1, nullptr, &ds);
    ASSERT_EQ(dp.actions[0], ds.actions[0]) << "step " << k;
    ++counts[size_t(dp.actions[1])];
  }
  for (int a = 0; a < 4; ++a) EXPECT_NEAR(counts[size_t(a)], 100, 35) << "action " << a;
  // And on the task: a random partner carries far worse than the scripted one.
  const EvalOptions opt = any_starts(60, 2);
  const EvalResult alone = evaluate(t, ScriptedPolicy(t), opt);
  const EvalResult noisy = evaluate(
      t, PairPolicy(std::make_unique<ScriptedPolicy>(t), std::make_unique<RandomPolicy>()), opt);
  EXPECT_LT(noisy.success + 10, alone.success);
}
