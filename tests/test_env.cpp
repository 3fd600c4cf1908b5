#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/sim/env.h"
#include "core/sim/error.h"
#include "core/sim/mirror.h"
#include "core/sim/starts.h"

using namespace rodcarry;

namespace {
uint64_t fnv1a(uint64_t h, const void* data, size_t n) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  return h;
}

// A fixed rollout: random start from seed 42, actions from a fixed stream,
// three episodes; hashes every observation and reward bit for bit.
uint64_t rollout_hash() {
  TaskConfig t;
  Env env(t, false);
  Rng rng(7);
  uint64_t h = 0xcbf29ce484222325ULL;
  for (int ep = 0; ep < 3; ++ep) {
    auto obs = env.reset(42 + ep);
    h = fnv1a(h, obs.data(), sizeof obs);
    while (!env.done()) {
      StepResult r = env.step({rng.below(4), rng.below(4)});
      h = fnv1a(h, r.obs.data(), sizeof r.obs);
      h = fnv1a(h, r.rewards.data(), sizeof r.rewards);
    }
  }
  return h;
}
}  // namespace

TEST(Env, ObservationLayoutIsSelfRodTeammate) {
  TaskConfig t;
  Env env(t);
  auto obs = env.reset(InitialCondition{1.0, 2.0, 0.5, 0.1, -0.2});
  const auto c = robot_centres(t, 1.0, 2.0, 0.5);
  EXPECT_NEAR(obs[0][0], c[0].x, 1e-5);
  EXPECT_NEAR(obs[0][1], c[0].y, 1e-5);
  EXPECT_NEAR(obs[0][2], 0.1, 1e-6);
  EXPECT_NEAR(obs[0][6], 1.0, 1e-5);
  EXPECT_NEAR(obs[0][7], 2.0, 1e-5);
  EXPECT_NEAR(obs[0][8], 0.5, 1e-6);
  EXPECT_NEAR(obs[0][12], c[1].x, 1e-5);
  EXPECT_NEAR(obs[0][14], -0.2, 1e-6);
  // Robot 2 sees itself first and robot 1 last.
  for (int k = 0; k < 6; ++k) {
    EXPECT_FLOAT_EQ(obs[1][k], obs[0][12 + k]);
    EXPECT_FLOAT_EQ(obs[1][12 + k], obs[0][k]);
    EXPECT_FLOAT_EQ(obs[1][6 + k], obs[0][6 + k]);
  }
  for (int k : {3, 4, 5, 9, 10, 11, 15, 16, 17}) EXPECT_EQ(obs[0][k], 0.0f);
  // Angles stay wrapped while the robots spin.
  for (int s = 0; s < 60; ++s) {
    auto r = env.step({kForwardLeft, kBackwardLeft});
    for (int k : {2, 8, 14}) {
      EXPECT_GT(r.obs[0][k], -kPi - 1e-6);
      EXPECT_LE(r.obs[0][k], kPi + 1e-6);
    }
    if (r.terminated) break;
  }
}

TEST(Env, RandomStartsAreValidPerpendicularAndSpread) {
  TaskConfig t;
  Rng rng(3);
  double xmin = 9, xmax = -9, ymin = 9, ymax = -9;
  int sides[2] = {0, 0};
  for (int i = 0; i < 2000; ++i) {
    InitialCondition ic = draw_start(t, StartDistribution::Paper, rng);
    ASSERT_FALSE(check_start(t, ic));
    EXPECT_DOUBLE_EQ(ic.theta1, ic.theta2);
    const double d = wrap_angle(ic.theta1 - ic.phi);
    EXPECT_NEAR(std::abs(d), kPi / 2, 1e-9);
    sides[d > 0]++;
    xmin = std::min(xmin, ic.x), xmax = std::max(xmax, ic.x);
    ymin = std::min(ymin, ic.y), ymax = std::max(ymax, ic.y);
  }
  EXPECT_LT(xmin, -3.4);
  EXPECT_GT(xmax, 3.4);
  EXPECT_LT(ymin, -3.4);
  EXPECT_GT(ymax, 3.4);
  EXPECT_GT(sides[0], 800);
  EXPECT_GT(sides[1], 800);
}

TEST(Env, NearDoorStartsStayInTheSouthBandAndAreValid) {
  TaskConfig t;
  Rng rng(5);
  double ymin = 9, ymax = -9, xmin = 9, xmax = -9;
  for (int i = 0; i < 2000; ++i) {
    InitialCondition ic = draw_start(t, StartDistribution::Paper, rng, 3.0);
    ASSERT_FALSE(check_start(t, ic));
    ASSERT_LE(ic.y, -t.room_half_size + 3.0);
    ymin = std::min(ymin, ic.y), ymax = std::max(ymax, ic.y);
    xmin = std::min(xmin, ic.x), xmax = std::max(xmax, ic.x);
  }
  EXPECT_GT(ymax, -2.1);  // the band is filled up to its edge...
  EXPECT_LT(ymin, -4.3);  // ...and down to the wall's clearance
  EXPECT_LT(xmin, -3.4);
  EXPECT_GT(xmax, 3.4);
  // The full depth is the uniform start, draw for draw.
  Rng a(11), b(11);
  for (int i = 0; i < 50; ++i) {
    InitialCondition u = draw_start(t, StartDistribution::Paper, a),
                     v = draw_start(t, StartDistribution::Paper, b, 2 * t.room_half_size);
    ASSERT_EQ(u.x, v.x);
    ASSERT_EQ(u.y, v.y);
    ASSERT_EQ(u.phi, v.phi);
  }
}

TEST(Env, InvalidStartIsRefusedAndLeavesTheEnvAsItWas) {
  TaskConfig t;
  Env env(t);
  env.reset(7);
  for (int k = 0; k < 5; ++k) env.step({kForwardLeft, kForwardRight});
  const WorldState before = env.state();
  try {
    env.reset(perpendicular_start(-4.0, 0.0, 0.0));  // robot 2 at x = -5
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("west wall"), std::string::npos) << e.what();
  }
  EXPECT_EQ(env.steps(), 5);
  const WorldState after = env.state();
  EXPECT_EQ(before.rod.pose.x, after.rod.pose.x);
  EXPECT_EQ(before.robots[1].pose.y, after.robots[1].pose.y);
}

TEST(Env, TimeCostRewardAndSparseForm) {
  TaskConfig t;
  EXPECT_FLOAT_EQ(Env::reward_for(t, Outcome::Running), -0.1f);
  EXPECT_FLOAT_EQ(Env::reward_for(t, Outcome::Timeout), -0.1f);
  EXPECT_FLOAT_EQ(Env::reward_for(t, Outcome::Wall), -100.0f);
  EXPECT_FLOAT_EQ(Env::reward_for(t, Outcome::Success), 400.0f);
  t.reward = RewardForm::Sparse;
  EXPECT_FLOAT_EQ(Env::reward_for(t, Outcome::Running), 0.0f);
  EXPECT_FLOAT_EQ(Env::reward_for(t, Outcome::Wall), 0.0f);
  EXPECT_FLOAT_EQ(Env::reward_for(t, Outcome::Success), 1.0f);
  Env env(t);
  env.reset(perpendicular_start(0, 0, 0));
  auto r = env.step({kForwardLeft, kForwardLeft});
  EXPECT_FLOAT_EQ(r.rewards[0], 0.0f);
  EXPECT_EQ(r.rewards[0], r.rewards[1]);
}

TEST(Env, HorizonTruncatesWithoutTerminating) {
  TaskConfig t;
  t.horizon = 5;
  Env env(t);
  env.reset(perpendicular_start(0, 0, 0));
  StepResult r;
  for (int k = 0; k < 4; ++k) {
    r = env.step({kForwardLeft, kBackwardRight});
    EXPECT_FALSE(r.truncated);
    EXPECT_FLOAT_EQ(r.rewards[0], -0.1f);
  }
  r = env.step({kForwardLeft, kBackwardRight});
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.info.outcome, Outcome::Timeout);
  EXPECT_TRUE(env.done());
}

TEST(Env, SameSeedGivesABitIdenticalRolloutWithAPinnedHash) {
  const uint64_t a = rollout_hash(), b = rollout_hash();
  EXPECT_EQ(a, b);
  // Pinned: a change to the physics, the drive, the starts or the reward
  // changes this value. Update it only on purpose, and say why in the commit.
  EXPECT_EQ(a, 6022157951713720017ULL) << "rollout hash is " << a;
}

TEST(Env, JointActionIsFourTimesA1PlusA2) {
  TaskConfig t;
  Env a(t), b(t);
  a.reset(11);
  b.reset(11);
  for (int k = 0; k < 30 && !a.done(); ++k) {
    const int a1 = k % 4, a2 = (k / 4) % 4;
    StepResult ra = a.step({a1, a2});
    StepResult rb = b.step_joint(4 * a1 + a2);
    ASSERT_EQ(0, std::memcmp(ra.obs.data(), rb.obs.data(), sizeof ra.obs));
  }
  EXPECT_THROW(b.step_joint(16), InputError);
  EXPECT_THROW(b.step({0, 4}), InputError);
}

TEST(Env, RecordsTheTrajectoryAndDistance) {
  TaskConfig t;
  Env env(t);
  env.reset(perpendicular_start(0, 0, kPi / 2));
  for (int k = 0; k < 10; ++k) env.step({kForwardLeft, kForwardRight});
  ASSERT_EQ(env.trajectory().size(), 11u);
  EXPECT_NEAR(env.trajectory().front().rod.x, 0.0, 1e-6);
  EXPECT_NEAR(env.trajectory().front().robots[0].y, 1.0, 1e-6);
  double path = 0;
  for (size_t k = 1; k < env.trajectory().size(); ++k)
    path += std::hypot(env.trajectory()[k].robots[0].x - env.trajectory()[k - 1].robots[0].x,
                       env.trajectory()[k].robots[0].y - env.trajectory()[k - 1].robots[0].y);
  EXPECT_NEAR(env.distance()[0], path, 1e-4);
  EXPECT_GT(env.total_distance(), 0.5);
}

TEST(Env, RestoringATapeGivesTheExactStateAndTheSameContinuation) {
  // An episode with a hand pulling robot 1 for a while: restoring its tape at
  // step k and stepping the same actions (and pushes) reproduces the
  // recorded continuation bit for bit; the positions and velocities at k are
  // equal too, not just the pose.
  TaskConfig t;
  Env env(t);
  env.reset(perpendicular_start(0.5, 1.0, 0.3));
  Rng rng(4);
  std::vector<WorldState> states;
  for (int k = 0; k < 120 && !env.done(); ++k) {
    if (k == 20) {
      Push p;
      p.part = 0;
      p.anchor = {0.1, 0.0};
      p.target = {3.0, 3.0};
      env.set_push(p);
    }
    if (k == 45) env.set_push(std::nullopt);
    env.step({rng.below(4), rng.below(4)});
    states.push_back(env.state());
  }
  const EnvTape full = env.tape();
  ASSERT_GT(full.actions.size(), 60u);
  ASSERT_EQ(full.pushes.size(), 25u);
  for (int k : {10, 30, 50}) {
    EnvTape head = full;
    head.actions.resize(size_t(k));
    head.pushes.erase(std::remove_if(head.pushes.begin(), head.pushes.end(),
                                     [&](const auto& p) { return p.first >= k; }),
                      head.pushes.end());
    Env branch(t);
    branch.restore(head);
    const WorldState at = branch.state();
    EXPECT_EQ(0, std::memcmp(&at, &states[size_t(k - 1)], sizeof at)) << "state at step " << k;
    // Continue with the recorded actions and pushes.
    size_t next = head.pushes.size();
    for (size_t i = size_t(k); i < full.actions.size(); ++i) {
      if (next < full.pushes.size() && full.pushes[next].first == int(i))
        branch.set_push(full.pushes[next++].second);
      else
        branch.set_push(std::nullopt);
      branch.step(full.actions[i]);
      const WorldState s = branch.state();
      ASSERT_EQ(0, std::memcmp(&s, &states[i], sizeof s))
          << "branch from " << k << " differs at step " << i;
    }
  }
  // The push moved robot 1 against the policy's random drive: towards (3, 3).
  EXPECT_GT(states[44].robots[0].pose.x + states[44].robots[0].pose.y,
            states[19].robots[0].pose.x + states[19].robots[0].pose.y + 0.5);
}

// train.mirror's premise (core/sim/mirror.h): the mirror image of an episode
// about x = 0 is an episode. A start and its mirror, driven by mirrored
// actions, give mirrored observations (to rounding) and the same rewards, for
// both robots, over 120 steps (or to the episode's end, with the same outcome).
TEST(Env, TheMirrorImageOfAnEpisodeIsAnEpisode) {
  TaskConfig t;
  const InitialCondition a = perpendicular_start(1.7, -1.2, 0.6, 1);
  InitialCondition b = a;
  b.x = -a.x;
  b.phi = M_PI - a.phi;
  b.theta1 = M_PI - a.theta1;
  b.theta2 = M_PI - a.theta2;
  Env ea(t, false), eb(t, false);
  auto oa = ea.reset(a), ob = eb.reset(b);
  Rng rng(21);
  int steps = 0;
  double worst = 0;
  for (; steps < 120; ++steps) {
    for (int r = 0; r < 2; ++r) {
      Obs m;
      mirror_observation(oa[size_t(r)].data(), m.data());
      for (int i = 0; i < kObsSize; ++i) {
        double d = std::abs(double(m[size_t(i)]) - ob[size_t(r)][size_t(i)]);
        if (i % 6 == 2) d = std::min(d, 2 * M_PI - d);  // angles: on the circle
        worst = std::max(worst, d);
      }
    }
    // Box2D's float arithmetic is not exactly mirror-symmetric: the two drift
    // apart by rounding, and the drift grows as two nearby rollouts' does
    // (1.7e-5 at step 50, 1.3e-4 at 120, 8e-4 at 140, 2e-2 at 245 on this
    // seed); a transition's
    // mirror image is one to rounding, which is what train.mirror stores.
    ASSERT_LT(worst, steps < 50 ? 5e-5 : 5e-4) << "step " << steps;
    const std::array<int, 2> act = {int(rng.below(4)), int(rng.below(4))};
    const StepResult ra = ea.step(act);
    const StepResult rb = eb.step({mirror_action(act[0]), mirror_action(act[1])});
    EXPECT_NEAR(ra.rewards[0], rb.rewards[0], 1e-4) << "step " << steps;
    ASSERT_EQ(ra.terminated, rb.terminated) << "step " << steps;
    ASSERT_EQ(ra.info.outcome, rb.info.outcome) << "step " << steps;
    oa = ra.obs;
    ob = rb.obs;
    if (ra.terminated || ra.truncated) break;
  }
  EXPECT_GT(steps, 20);
}
