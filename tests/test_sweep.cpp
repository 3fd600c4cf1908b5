// Sweep files (core/learn/sweep.h): what parse_sweep refuses, up front and by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/learn/run.h"
#include "core/learn/sweep.h"
#include "core/learn/trainer.h"
#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/shaping.h"
#include "core/sim/starts.h"
#include "tests/learn_test_util.h"
#include "tests/scratch.h"

using namespace rodcarry;
using namespace rodcarry::test_util;

TEST(Sweep, EveryShippedSweepFileLoadsIntoItsJobs) {
  // The sweep files a user is told to run (docs/sweeps.md, docs/learning.md)
  // parse, and each job's config takes the file's settings.
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(RODCARRY_SOURCE_DIR) + "/assets/sweeps")) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    const SweepSpec spec = load_sweep(entry.path().string());
    const auto jobs = sweep_jobs(spec);
    // smoke.toml: 2 learners x 2 seeds; door70.toml and heterogeneous5.toml:
    // one learner x 5 seeds; mirror5.toml: 2 settings x 3 learners x 5 seeds;
    // the others: 3 learners x 5 seeds.
    const std::string stem = entry.path().stem().string();
    EXPECT_EQ(jobs.size(), stem == "smoke"                                  ? 4u
                           : (stem == "door70" || stem == "heterogeneous5") ? 5u
                           : stem == "mirror5"                              ? 30u
                                                                            : 15u);
    for (const auto& job : jobs) {
      const Config c = job_config(spec, job);
      EXPECT_EQ(c.train.algo, job.learner);
      if (stem == "door70") {
        EXPECT_EQ(c.train.door_starts, 0.7);
      }
      if (stem == "mirror5") {
        EXPECT_EQ(member_count(c.train), 1);
        EXPECT_EQ(c.train.steps, 2000000);
      }
      if (stem == "heterogeneous5") {
        EXPECT_EQ(c.train.algo, Algo::Heterogeneous);
        EXPECT_EQ(member_count(c.train), 3);  // the learner's own default
      }
    }
    ++files;
  }
  EXPECT_GE(files, 4);
}

namespace {
// The message parse_sweep refuses `text` with ("" when it accepts it).
std::string refusal(const std::string& text) {
  try {
    parse_sweep(text, "s.toml", ".");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
const std::string kHead = "learners = [\"homogeneous\"]\nseeds = [1, 2]\n";
}  // namespace

TEST(Sweep, AGridTooLargeIsRefusedBeforeItIsBuilt) {
  // 7 keys of 10 values: 10 million combinations, 20 million jobs. Built
  // before the count was checked, they took 5.7 GB; counted first, the file
  // is refused at once.
  std::string grid = "[grid]\n";
  const char* keys[] = {"train.lr",      "train.gamma",         "train.tau",        "train.eps_end",
                        "train.shaping", "train.priority_beta", "train.door_starts"};
  for (const char* k : keys) {
    grid += std::string("\"") + k + "\" = [";
    for (int v = 0; v < 10; ++v) grid += (v ? ", " : "") + std::to_string(0.01 + 0.01 * v);
    grid += "]\n";
  }
  const std::string m = refusal(kHead + grid);
  EXPECT_NE(m.find("more than 100000 jobs"), std::string::npos) << m;
}

TEST(Sweep, ADuplicateGridValueIsRefused) {
  const std::string m = refusal(kHead + "[grid]\n\"train.n_step\" = [3, 5, 3]\n");
  EXPECT_NE(m.find("[grid] train.n_step: the value 3 is listed twice"), std::string::npos) << m;
  // 0.001 and 1e-3 are one value.
  const std::string m2 = refusal(kHead + "[grid]\n\"train.lr\" = [0.001, 1e-3]\n");
  EXPECT_NE(m2.find("listed twice"), std::string::npos) << m2;
  EXPECT_EQ(refusal(kHead + "[grid]\n\"train.n_step\" = [3, 5]\n"), "");
}

TEST(Sweep, ASeedRangeTakesFromAndToOnly) {
  const std::string m =
      refusal("learners = [\"homogeneous\"]\nseeds = { from = 1, to = 3, step = 2 }\n");
  EXPECT_NE(m.find("seeds: unknown key 'step'"), std::string::npos) << m;
  EXPECT_EQ(refusal("learners = [\"homogeneous\"]\nseeds = { from = 1, to = 3 }\n"), "");
}

TEST(Sweep, TrainAlgoIsGivenByLearnersOnly) {
  const std::string m = refusal(kHead + "[set]\n\"train.algo\" = \"centralized\"\n");
  EXPECT_NE(m.find("[set] train.algo"), std::string::npos) << m;
  EXPECT_NE(m.find("learners"), std::string::npos) << m;
  const std::string m2 = refusal(kHead + "[grid]\n\"train.algo\" = [\"centralized\"]\n");
  EXPECT_NE(m2.find("[grid] train.algo"), std::string::npos) << m2;
}

TEST(Sweep, AKeyIsEitherSetOrGridded) {
  const std::string m =
      refusal(kHead + "[set]\n\"train.n_step\" = 1\n[grid]\n\"train.n_step\" = [3, 5]\n");
  EXPECT_NE(m.find("[grid] train.n_step is also in [set]"), std::string::npos) << m;
  // Nested tables name the same key.
  const std::string m2 =
      refusal(kHead + "[set.train]\nn_step = 1\n[grid.train]\nn_step = [3, 5]\n");
  EXPECT_NE(m2.find("is also in [set]"), std::string::npos) << m2;
}

TEST(Sweep, DuplicateEvalCellsAreRefused) {
  const std::string m = refusal(kHead + "[eval]\nstarts = [\"paper\", \"paper\"]\n");
  EXPECT_NE(m.find("eval.starts: 'paper' is listed twice"), std::string::npos) << m;
  const std::string m2 = refusal(kHead + "[eval]\nstate_noise = [0.1, 0.1]\n");
  EXPECT_NE(m2.find("eval.state_noise: 0.1 is listed twice"), std::string::npos) << m2;
  EXPECT_EQ(refusal(kHead + "[eval]\nstarts = [\"paper\", \"tight\"]\n"), "");
}

// A job's progress is each member's interactions against train.steps, so a
// finished job of two members reads 100 % (it read 200 %: the count of all
// members against one member's length).
TEST(Sweep, AFinishedJobOfTwoMembersReportsAllOfItsLengthAndNoMore) {
  const std::string text = R"(learners = ["homogeneous"]
seeds = [1]
[set]
"train.members" = 2
"train.steps" = 1200
"train.num_envs" = 4
"train.demo_envs" = 1
"train.replay_size" = 20000
"train.batch" = 32
"train.learning_starts" = 300
"train.checkpoint_every" = 1200
"train.select_every" = 0
"train.ensemble_lag" = 0
[eval]
trials = 4
seed = 7
starts = ["paper"]
)";
  const SweepSpec spec = parse_sweep(text, "test", ".");
  const auto jobs = sweep_jobs(spec);
  ASSERT_EQ(jobs.size(), 1u);
  const std::string out = scratch::path("sweep_progress");
  std::filesystem::remove_all(out);
  JobProgress progress;
  const auto r = run_job(out, spec, jobs[0], nullptr, 1, &progress, nullptr);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->interactions, 2 * 1200);  // result.json: every member's
  EXPECT_EQ(progress.total.load(), 1200);
  EXPECT_EQ(progress.interactions.load(), 1200);
}
