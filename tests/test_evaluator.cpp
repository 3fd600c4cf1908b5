#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/sim/evaluator.h"
#include "core/sim/stats.h"

using namespace rodcarry;

TEST(Evaluator, RandomPolicyRarelySucceedsAndOutcomesAddUp) {
  TaskConfig t;
  EvalOptions opt;
  opt.trials = 300;
  opt.seed = 1;
  EvalResult r = evaluate(t, RandomPolicy{}, opt);
  EXPECT_EQ(r.success + r.wall + r.timeout, 300);
  EXPECT_LE(r.success_rate, 0.02);
  EXPECT_GT(r.wall, 150);        // random play mostly ends on a wall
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

TEST(Evaluator, FailedTrialsAreTheStartsOfTheTrialsThatDidNotSucceedNamedByHowTheyEnded) {
  TaskConfig t;
  EvalOptions opt;
  opt.trials = 60;
  opt.seed = 5;
  opt.distribution = StartDistribution::Any;
  const EvalResult r = evaluate(t, RandomPolicy{}, opt);
  const std::vector<Preset> failed = failed_trials(r, {}, "any starts, seed 5,");
  ASSERT_EQ(int(failed.size()), r.wall + r.timeout);
  ASSERT_GT(r.wall, 0);
  size_t k = 0;
  for (int i = 0; i < opt.trials; ++i) {
    const TrialResult& tr = r.per_trial[size_t(i)];
    if (tr.outcome == Outcome::Success) continue;
    const Preset& p = failed[k++];
    const InitialCondition s = trial_start(t, 5, i, StartDistribution::Any);
    EXPECT_EQ(p.start.x, s.x);
    EXPECT_EQ(p.start.y, s.y);
    EXPECT_EQ(p.start.phi, s.phi);
    EXPECT_EQ(p.start.theta1, s.theta1);
    EXPECT_EQ(p.start.theta2, s.theta2);
    const std::string head = "any starts, seed 5, trial " + std::to_string(i) + ": ";
    EXPECT_EQ(p.name.rfind(head, 0), 0u) << p.name;
    if (tr.outcome == Outcome::Wall)
      EXPECT_EQ(p.name, head + "wall (robot " + std::to_string(tr.wall_robot + 1) + ", " +
                            wall_name(tr.wall) + ", step " + std::to_string(tr.steps) + ")");
    else
      EXPECT_EQ(p.name, head + "timeout (" + std::to_string(tr.steps) + " steps)");
  }
  // Given starts keep their names; a start run more than once also names its trial.
  EvalOptions given = opt;
  given.trials = 4;
  given.starts = {failed[0].start, failed[1].start};
  const EvalResult g = evaluate(t, RandomPolicy{}, given);
  const std::vector<Preset> again = failed_trials(g, {"a", "b"}, "unused");
  ASSERT_FALSE(again.empty());
  for (const Preset& p : again)
    EXPECT_TRUE(p.name.rfind("a (trial ", 0) == 0 || p.name.rfind("b (trial ", 0) == 0) << p.name;
  EXPECT_TRUE(failed_trials(g, {"a", "b", "c", "d"}, "").front().name.find("(trial") ==
              std::string::npos);
  // A failures file run again names each start once, with its new outcome.
  std::vector<std::string> names;
  EvalOptions rerun = opt;
  rerun.trials = int(failed.size());
  for (const Preset& p : failed) {
    names.push_back(p.name);
    rerun.starts.push_back(p.start);
  }
  const EvalResult r2 = evaluate(t, RandomPolicy{}, rerun);
  const std::vector<Preset> twice = failed_trials(r2, names, "unused");
  ASSERT_FALSE(twice.empty());
  for (const Preset& p : twice) {
    const size_t colon = p.name.find(": ", p.name.find("trial "));
    ASSERT_NE(colon, std::string::npos) << p.name;
    EXPECT_EQ(p.name.find(": ", colon + 2), std::string::npos) << p.name;
    EXPECT_EQ(p.name.rfind("any starts, seed 5, trial ", 0), 0u) << p.name;
  }
}

TEST(Evaluator, WilsonIntervalOfASuccessRate) {
  // 940 of 1000: the textbook 95 % Wilson interval.
  const Interval a = wilson_interval(940, 1000);
  EXPECT_NEAR(a.lo, 0.923529, 1e-6);
  EXPECT_NEAR(a.hi, 0.953104, 1e-6);
  // No and every success: the bound on that side is exactly 0 or 1, for
  // every count (in floating point c - h and c + h miss it by a rounding).
  for (int n = 1; n <= 2000; ++n) {
    EXPECT_EQ(wilson_interval(0, n).lo, 0.0) << n;
    EXPECT_EQ(wilson_interval(n, n).hi, 1.0) << n;
    EXPECT_GT(wilson_interval(0, n).hi, 0.0) << n;
    EXPECT_LT(wilson_interval(n, n).lo, 1.0) << n;
  }
}

TEST(Evaluator, ReportJsonAddsWhatTheEvaluationRanWithInEvalsOrder) {
  TaskConfig t;
  EvalOptions opt;
  opt.trials = 20;
  opt.seed = 5;
  const EvalResult r = evaluate(t, RandomPolicy{}, opt);
  EvalSetup setup;
  setup.random_policy = true;
  setup.starts = "paper";
  auto j = nlohmann::ordered_json::parse(eval_report_json(r, setup));
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  const std::vector<std::string> want = {
      "trials", "seed",   "success_rate",       "outcomes",    "seconds",
      "model",  "starts", "success_interval95", "state_noise", "action_random"};
  EXPECT_EQ(keys, want);
  EXPECT_EQ(j["model"], "random");
  const Interval iv = wilson_interval(r.success, r.trials);
  EXPECT_EQ(j["success_interval95"][0].get<double>(), iv.lo);

  // Given starts under a deterministic policy, no noise: one outcome each, no
  // interval; two models are a list, and the failures file is reported.
  EvalSetup given;
  given.random_starts = false;
  given.names = {"a"};
  given.models = {"m1", "m2"};
  given.members = 4;
  given.starts = "pose";
  given.has_failures = true;
  given.failures_file = "f.toml";
  given.failures_count = 3;
  EXPECT_FALSE(given.drawn());
  j = nlohmann::ordered_json::parse(eval_report_json(r, given));
  EXPECT_FALSE(j.contains("success_interval95"));
  EXPECT_EQ(j["members"], 4);
  EXPECT_EQ(j["model"], nlohmann::ordered_json::array({"m1", "m2"}));
  EXPECT_EQ(j["cases"].size(), 20u);
  EXPECT_EQ(j["failures"]["count"], 3);
  given.state_noise = 0.1;
  EXPECT_TRUE(given.drawn());
}

namespace {
// Random actions, and max-Q values made from the observation, so that ΔQ is
// defined and differs from trial to trial.
class QFromObservation : public Policy {
 public:
  std::string name() const override { return "q-from-obs"; }
  int controllers() const override { return 2; }
  bool has_q() const override { return true; }
  void act(const float* obs, int n, Rng* rngs, Decision* out) override {
    for (int e = 0; e < n; ++e) {
      out[e].actions = {rngs[e].below(kActions), rngs[e].below(kActions)};
      out[e].max_q = {obs[e * 2 * kObsSize], obs[e * 2 * kObsSize + kObsSize + 1]};
    }
  }
  std::unique_ptr<Policy> clone() const override { return std::make_unique<QFromObservation>(); }
};
}  // namespace

TEST(Evaluator, StreamedTrialsGiveTheSameFiguresBitForBit) {
  TaskConfig t;
  t.horizon = 60;
  EvalOptions opt;
  opt.trials = 1000;
  opt.seed = 11;
  opt.distribution = StartDistribution::Any;
  opt.batch = 16;
  opt.threads = 2;
  const EvalResult kept = evaluate(t, QFromObservation{}, opt);
  opt.keep_per_trial = false;
  opt.keep_failures = 1000000;
  const EvalResult streamed = evaluate(t, QFromObservation{}, opt);
  EXPECT_TRUE(streamed.per_trial.empty());
  EXPECT_EQ(kept.per_trial.size(), 1000u);
  EXPECT_EQ(streamed.success, kept.success);
  EXPECT_EQ(streamed.wall, kept.wall);
  EXPECT_EQ(streamed.timeout, kept.timeout);
  ASSERT_TRUE(kept.delta_q_mean && streamed.delta_q_mean);
  EXPECT_EQ(*streamed.delta_q_mean, *kept.delta_q_mean);
  EXPECT_EQ(*streamed.delta_q_std, *kept.delta_q_std);
  EXPECT_EQ(streamed.mean_steps_success.has_value(), kept.mean_steps_success.has_value());
  if (kept.mean_steps_success) EXPECT_EQ(*streamed.mean_steps_success, *kept.mean_steps_success);
  // The failures kept while streaming are the same presets, in the same order.
  const auto a = failed_trials(kept, {}, "any starts, seed 11,");
  const auto b = failed_trials(streamed, {}, "any starts, seed 11,");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 0u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].start.x, b[i].start.x);
  }
}
