// A model's failed trials written as a presets file (`eval --failures`) start
// the same trials again: the greedy network fails each the same way, at the
// same step.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/sim/evaluator.h"
#include "core/sim/presets.h"
#include "tests/scratch.h"

using namespace rodcarry;

TEST(Replay, AShippedModelsFailedTrialsFailAgainStepForStepFromTheirPresetsFile) {
  TaskConfig t;
  ModelPolicy policy(load_model(std::string(RODCARRY_SOURCE_DIR) + "/assets/models/heterogeneous"),
                     t);
  EvalOptions opt;
  opt.trials = 400;
  opt.seed = 7;
  opt.distribution = StartDistribution::Any;
  const EvalResult r = evaluate(t, policy, opt);
  const std::vector<Preset> failed = failed_trials(r, {}, "any starts, seed 7,");
  ASSERT_GE(failed.size(), 5u);  // the model fails about 6 % of these starts
  ASSERT_EQ(int(failed.size()), r.wall + r.timeout);

  const std::filesystem::path dir = scratch::path("replay");
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "failures.toml").string();
  save_presets(file, failed);
  const std::vector<Preset> loaded = load_presets(file, t);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(loaded.size(), failed.size());

  EvalOptions replay;
  replay.trials = int(loaded.size());
  for (const Preset& p : loaded) replay.starts.push_back(p.start);
  const EvalResult again = evaluate(t, policy, replay);
  size_t k = 0;
  for (const TrialResult& first : r.per_trial) {
    if (first.outcome == Outcome::Success) continue;
    const TrialResult& second = again.per_trial[k];
    EXPECT_EQ(loaded[k].name, failed[k].name);
    EXPECT_EQ(second.outcome, first.outcome) << loaded[k].name;
    EXPECT_EQ(second.steps, first.steps) << loaded[k].name;
    EXPECT_EQ(second.wall_robot, first.wall_robot) << loaded[k].name;
    EXPECT_EQ(second.distance, first.distance) << loaded[k].name;
    ++k;
  }
  EXPECT_EQ(again.success, 0);
}
