#include <gtest/gtest.h>

#include "core/sim/vec_env.h"

using namespace rodcarry;

TEST(VecEnv, AutoResetKeepsTheFinalObservation) {
  TaskConfig t;
  t.horizon = 3;
  VecEnv v(t, 4, 9);
  std::vector<int> actions(8, kForwardLeft);
  const std::vector<float> first = v.obs();
  v.step(actions);
  v.step(actions);
  for (int e = 0; e < 4; ++e) EXPECT_FALSE(v.truncated()[e]);
  const std::vector<float> before_last = v.obs();
  v.step(actions);
  for (int e = 0; e < 4; ++e) {
    if (v.terminated()[e]) continue;  // a start next to a wall may end early
    EXPECT_TRUE(v.truncated()[e]);
    EXPECT_EQ(v.episode_steps(e), 3);
    // final_obs is the state the step reached; obs is a fresh start at rest.
    const float* fin = v.final_obs().data() + e * 36;
    const float* now = v.obs().data() + e * 36;
    EXPECT_NE(fin[0], now[0]);
    EXPECT_EQ(now[3], 0.0f);
    EXPECT_NE(fin[3], 0.0f);
  }
}

TEST(VecEnv, SameSeedSameStreamsAndEnvsDiffer) {
  TaskConfig t;
  VecEnv a(t, 3, 5), b(t, 3, 5), c(t, 3, 6);
  EXPECT_EQ(a.obs(), b.obs());
  EXPECT_NE(a.obs(), c.obs());
  EXPECT_NE(a.obs()[0], a.obs()[36]);  // env 0 and env 1 start differently
  std::vector<int> actions = {0, 1, 2, 3, 1, 1};
  for (int k = 0; k < 50; ++k) {
    a.step(actions);
    b.step(actions);
  }
  EXPECT_EQ(a.obs(), b.obs());
  EXPECT_EQ(a.rewards(), b.rewards());
}
