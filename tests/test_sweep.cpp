#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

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
    // one learner x 5 seeds; the others: 3 learners x 5 seeds.
    const std::string stem = entry.path().stem().string();
    EXPECT_EQ(jobs.size(), stem == "smoke"                                  ? 4u
                           : (stem == "door70" || stem == "heterogeneous5") ? 5u
                                                                            : 15u);
    for (const auto& job : jobs) {
      const Config c = job_config(spec, job);
      EXPECT_EQ(c.train.algo, job.learner);
      if (stem == "door70") {
        EXPECT_EQ(c.train.door_starts, 0.7);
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
