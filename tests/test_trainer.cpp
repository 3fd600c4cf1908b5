#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>
#include <vector>

#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/learn/run.h"
#include "core/learn/sweep.h"
#include "core/learn/trainer.h"
#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/mirror.h"
#include "core/sim/shaping.h"
#include "core/sim/starts.h"
#include "tests/learn_test_util.h"
#include "tests/scratch.h"

using namespace rodcarry;
using namespace rodcarry::test_util;

TEST(Trainer, HomogeneousStoresBothRobotsTransitionsInOneMemory) {
  Trainer t(small(Algo::Homogeneous), 1);
  ASSERT_EQ(t.memories().size(), 1u);
  for (int k = 0; k < 10; ++k) t.step();
  EXPECT_EQ(t.memories()[0]->pushed(), 2 * 4 * 10);
  EXPECT_EQ(t.interactions(), 40);
}

// The share of a few hundred random-action training episodes (horizon 20, no
// updates) whose start satisfies `near`, with `set` applied to the config.
template <class Set, class Near>
double start_share(Set set, Near near) {
  Config c = small(Algo::Homogeneous);
  c.train.num_envs = 16;
  c.train.learning_starts = 1000000;  // no updates: only the starts matter
  c.task.horizon = 20;
  set(c);
  Trainer t(c, 3);
  int hits = 0, total = 0;
  auto count = [&] {
    for (int e = 0; e < t.env().size(); ++e)
      if (t.interactions() == 0 || t.env().terminated()[e] || t.env().truncated()[e]) {
        ++total;
        hits += near(c.task, t.env().env(e).state());
      }
  };
  count();
  for (int k = 0; k < 200; ++k) {
    t.step();
    count();
  }
  EXPECT_GT(total, 150);
  return double(hits) / total;
}

TEST(Trainer, DoorStartsDrawTrainingStartsNearTheSouthWall) {
  // Episodes that start with the rod centre within 3 m of the south wall (y <= -2).
  auto near_share = [](double share) {
    return start_share([&](Config& c) { c.train.door_starts = share; },
                       [](const TaskConfig&, const WorldState& s) { return s.rod.pose.y <= -2.0; });
  };
  EXPECT_EQ(near_share(1.0), 1.0);
  const double uniform = near_share(0.0);
  EXPECT_GT(uniform, 0.15);  // the band is ≈ 28 % of the uniform starts' area
  EXPECT_LT(uniform, 0.45);
}

TEST(Trainer, TightStartsDrawTrainingStartsNearAWall) {
  // Episodes whose start has a robot disc within the tight band of a wall,
  // a corner or the doorway.
  auto tight_share = [](double share) {
    return start_share(
        [&](Config& c) {
          c.train.door_starts = 0;
          c.train.paper_starts = 0;
          c.train.tight_starts = share;
        },
        [](const TaskConfig& task, const WorldState& s) {
          const Pose2& p = s.rod.pose;
          return start_gap(task, {p.x, p.y, p.theta, s.robots[0].pose.theta,
                                  s.robots[1].pose.theta}) <= kTightBand;
        });
  };
  EXPECT_EQ(tight_share(1.0), 1.0);
  const double none = tight_share(0.0), half = tight_share(0.5);
  EXPECT_LT(none, 0.6);  // `any` starts put a robot in the band less often than not
  EXPECT_GT(half, none + 0.2);
}

TEST(Trainer, PaperAndTightSharesSplitTheTrainingStarts) {
  // Half paper, half tight: every start is one or the other, and both occur.
  auto perpendicular = [](const WorldState& s) {
    const double phi = s.rod.pose.theta;
    const double d1 = std::remainder(s.robots[0].pose.theta - phi, 2 * M_PI);
    const double d2 = std::remainder(s.robots[1].pose.theta - phi, 2 * M_PI);
    return std::abs(std::abs(d1) - M_PI / 2) < 1e-4 &&
           std::abs(d1 - d2) < 1e-4;  // Box2D keeps floats
  };
  auto tight = [](const TaskConfig& task, const WorldState& s) {
    const Pose2& p = s.rod.pose;
    return start_gap(task, {p.x, p.y, p.theta, s.robots[0].pose.theta, s.robots[1].pose.theta}) <=
           kTightBand;
  };
  auto half_and_half = [](Config& c) {
    c.train.door_starts = 0;
    c.train.paper_starts = 0.5;
    c.train.tight_starts = 0.5;
  };
  const double paper = start_share(
      half_and_half, [&](const TaskConfig&, const WorldState& s) { return perpendicular(s); });
  const double either = start_share(half_and_half, [&](const TaskConfig& t, const WorldState& s) {
    return perpendicular(s) || tight(t, s);
  });
  EXPECT_EQ(either, 1.0);
  EXPECT_GT(paper, 0.3);
  EXPECT_LT(paper, 0.7);
}

TEST(Trainer, HeterogeneousKeepsEachRobotsMemoryApart) {
  Config c = small(Algo::Heterogeneous);
  c.train.num_envs = 1;
  Trainer t(c, 2);
  ASSERT_EQ(t.memories().size(), 2u);
  ASSERT_EQ(t.learners().size(), 2u);
  const std::vector<float> before = t.env().obs();
  t.step();
  ASSERT_EQ(t.memories()[0]->pushed(), 1);
  ASSERT_EQ(t.memories()[1]->pushed(), 1);
  Rng rng(1);
  TransitionBatch b0, b1;
  t.memories()[0]->sample(1, rng, b0);
  t.memories()[1]->sample(1, rng, b1);
  for (int k = 0; k < kObsSize; ++k) {
    EXPECT_EQ(b0.obs[k], before[k]);             // robot 1's view only
    EXPECT_EQ(b1.obs[k], before[kObsSize + k]);  // robot 2's view only
  }
}

TEST(Trainer, CentralizedStoresOneJointTransitionPerStep) {
  Trainer t(small(Algo::Centralized), 3);
  for (int k = 0; k < 50; ++k) t.step();
  EXPECT_EQ(t.memories()[0]->pushed(), 4 * 50);
  Rng rng(2);
  TransitionBatch b;
  t.memories()[0]->sample(200, rng, b);
  int high = 0;
  for (auto a : b.action) {
    EXPECT_GE(a, 0);
    EXPECT_LT(a, 16);
    high += a >= 4;
  }
  EXPECT_GT(high, 100);  // joint actions, not per-robot ones
}

TEST(Trainer, NStepReturnsAndTruncationBootstrap) {
  Config c = small(Algo::Homogeneous);
  c.train.n_step = 3;
  c.task.horizon = 20;  // many truncations
  Trainer t(c, 4);
  for (int k = 0; k < 60; ++k) t.step();
  const double g = c.train.gamma;
  const float full = float(-0.1 * (1 + g + g * g));
  Rng rng(3);
  TransitionBatch b;
  t.memories()[0]->sample(500, rng, b);
  int n_full = 0, n_trunc_tail = 0;
  for (int i = 0; i < b.size; ++i) {
    if (b.discount[i] == 0.f) continue;  // a wall contact: terminal
    if (std::abs(b.reward[i] - full) < 1e-5) {
      EXPECT_NEAR(b.discount[i], g * g * g, 1e-6);
      ++n_full;
    } else {
      // The last one or two steps before a truncation: shorter returns that
      // still bootstrap (discount γ or γ²).
      const bool one = std::abs(b.reward[i] + 0.1f) < 1e-5 && std::abs(b.discount[i] - g) < 1e-6;
      const bool two = std::abs(b.reward[i] - float(-0.1 * (1 + g))) < 1e-5 &&
                       std::abs(b.discount[i] - g * g) < 1e-6;
      EXPECT_TRUE(one || two) << b.reward[i] << " " << b.discount[i];
      ++n_trunc_tail;
    }
  }
  EXPECT_GT(n_full, 100);
  EXPECT_GT(n_trunc_tail, 10);
}

TEST(Trainer, SameSeedGivesTheSameProgressForFiftyEpisodes) {
  auto run = [] {
    Config c = small(Algo::Homogeneous);
    c.train.episodes = 50;
    c.task.horizon = 200;
    c.train.shaping = 10;
    c.train.n_step = 3;
    Trainer t(c, 9);
    std::vector<std::string> lines;
    while (!t.done()) {
      t.step();
      for (EpisodeRow x : t.recent()) {
        x.wall_time = 0;  // the only column allowed to differ
        lines.push_back(progress_line(x));
      }
    }
    return lines;
  };
  const auto a = run(), b = run();
  ASSERT_GE(a.size(), 50u);
  EXPECT_EQ(a, b);
}

TEST(Trainer, ShapingPotentialFallsTowardsTheDoor) {
  TaskConfig t;
  EXPECT_NEAR(distance_to_go(t, 0, -6.25), 0, 1e-12);
  EXPECT_NEAR(distance_to_go(t, 0, -5.0), 1.25, 1e-12);
  EXPECT_NEAR(distance_to_go(t, 0.75, -3.0), 2.0 + 1.25, 1e-12);
  EXPECT_NEAR(distance_to_go(t, 3.75, -5.0 + 4.0), 5.0 + 1.25, 1e-12);
  EXPECT_GT(distance_to_go(t, 4, 4), distance_to_go(t, 0, 0));
}

TEST(Trainer, NonFiniteLossStopsTraining) {
  Config c = small(Algo::Homogeneous);
  Trainer t(c, 8);
  while (t.memories()[0]->size() < c.train.learning_starts) t.step();
  {
    torch::NoGradGuard g;
    t.learners()[0]->online()->fc1->weight[0][0] = std::numeric_limits<float>::quiet_NaN();
  }
  EXPECT_THROW(
      {
        for (int k = 0; k < 10; ++k) t.step();
      },
      TrainingDiverged);
}

TEST(Trainer, ResumeRestoresNetworksOptimizerCountersAndRng) {
  Config c = small(Algo::Heterogeneous);
  c.task.horizon = 50;
  c.train.average_over =
      320;  // averaging factor 0.05 per update: the model and the online network differ
  Trainer a(c, 10);
  while (a.episodes() < 5 || a.learners()[0]->updates() < 20) a.step();
  const std::string dir = tmpdir("resume");
  a.save_checkpoint(dir);
  Trainer b(c, 999);  // a different seed: everything must come from the checkpoint
  b.load_checkpoint(dir);
  EXPECT_EQ(b.interactions(), a.interactions());
  EXPECT_EQ(b.episodes(), a.episodes());
  EXPECT_DOUBLE_EQ(b.epsilon(), a.epsilon());
  for (int l = 0; l < 2; ++l) {
    auto pa = a.learners()[size_t(l)]->target()->parameters(),
         pb = b.learners()[size_t(l)]->target()->parameters();
    for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i]));
    auto oa = a.learners()[size_t(l)]->online()->parameters(),
         ob = b.learners()[size_t(l)]->online()->parameters();
    for (size_t i = 0; i < oa.size(); ++i) EXPECT_TRUE(torch::equal(oa[i], ob[i]));
    auto ma = a.learners()[size_t(l)]->model()->parameters(),
         mb = b.learners()[size_t(l)]->model()->parameters();
    for (size_t i = 0; i < ma.size(); ++i) {
      EXPECT_TRUE(torch::equal(ma[i], mb[i]));
      EXPECT_FALSE(torch::equal(ma[i], oa[i]));
    }
    EXPECT_EQ(b.learners()[size_t(l)]->updates(), a.learners()[size_t(l)]->updates());
  }
  // Adam's moments came along: one identical update moves both alike.
  TransitionBatch batch;
  Rng r1(4);
  a.memories()[0]->sample(32, r1, batch);
  a.learners()[0]->update(batch);
  b.learners()[0]->update(batch);
  auto pa = a.learners()[0]->online()->parameters(), pb = b.learners()[0]->online()->parameters();
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::allclose(pa[i], pb[i], 1e-6, 1e-7));
  // And it trains on from there.
  const int64_t before = b.interactions();
  for (int k = 0; k < 10; ++k) b.step();
  EXPECT_EQ(b.interactions(), before + 40);
  EXPECT_THROW(Trainer(small(Algo::Homogeneous), 1).load_checkpoint(dir), InputError);
}

TEST(Trainer, CheckpointWithoutAveragingResumesWithTheAverageStartingFromIt) {
  // A run saved before train.average_over existed (or with it 0) resumes under
  // averaging: the online network and the average both start from its weights.
  Config c = small(Algo::Homogeneous);
  c.task.horizon = 50;
  c.train.average_over = 0;
  Trainer a(c, 3);
  while (a.learners()[0]->updates() < 10) a.step();
  const std::string dir = tmpdir("resume_plain");
  a.save_checkpoint(dir);
  {
    // A checkpoint from before trainer.json recorded its config.
    std::ifstream in(dir + "/trainer.json");
    nlohmann::json j = nlohmann::json::parse(in);
    j.erase("config");
    std::ofstream(dir + "/trainer.json") << j.dump(2);
  }
  c.train.average_over = 320;
  Trainer b(c, 3);
  b.load_checkpoint(dir);
  auto pa = a.learners()[0]->online()->parameters(), po = b.learners()[0]->online()->parameters(),
       pm = b.learners()[0]->model()->parameters();
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_TRUE(torch::equal(pa[i], po[i]));
    EXPECT_TRUE(torch::equal(pa[i], pm[i]));
  }
  const int64_t updates = b.learners()[0]->updates();
  while (b.learners()[0]->updates() < updates + 5) b.step();  // the memory refills first
  EXPECT_FALSE(torch::equal(b.learners()[0]->online()->parameters()[0],
                            b.learners()[0]->model()->parameters()[0]));
}

TEST(Trainer, LearningRateFallsLinearlyToLrEnd) {
  Config c = small(Algo::Homogeneous);
  c.train.lr = 1e-3;
  c.train.lr_end = 1e-4;
  c.train.steps = 400;
  Trainer t(c, 1);
  EXPECT_DOUBLE_EQ(t.learning_rate(), 1e-3);
  for (int i = 0; i < 50; ++i) t.step();  // 200 interactions: half way
  EXPECT_NEAR(t.learning_rate(), 5.5e-4, 1e-12);
  // Adam really uses it once updates run.
  const auto& opts = static_cast<const torch::optim::AdamOptions&>(
      t.learners()[0]->optimizer().param_groups()[0].options());
  EXPECT_NEAR(opts.get_lr(), 5.5e-4, 1e-12);
  for (int i = 0; i < 100; ++i) t.step();
  EXPECT_DOUBLE_EQ(t.learning_rate(), 1e-4);
}

// A run interrupted at a checkpoint and resumed in a new Trainer gives the
// same rows and the same weights as the run that went straight through: the
// envs' episodes in flight, the n-step accumulators and the replay memory
// (with its marks or its priorities) are in the checkpoint.
static void expect_exact_resume(bool prioritized, int ensemble = 1) {
  Config c = small(Algo::Heterogeneous);
  c.train.ensemble = ensemble;
  c.task.horizon = 60;
  c.train.n_step = 3;
  c.train.demo_envs = 1;
  c.train.demo_steps = 400;
  c.train.average_over = 320;
  if (prioritized) {
    c.train.priority = 0.6;  // each slot's priority and the largest so far are in the memory file
  } else {
    c.train.stall_replay =
        0.25;  // the marks and each controller's recent steps are in the checkpoint too
    c.train.stall_steps = 4;
  }
  auto rows_of = [](Trainer& t, int steps, std::vector<std::string>& rows) {
    for (int k = 0; k < steps; ++k) {
      t.step();
      for (EpisodeRow r : t.recent()) {
        r.wall_time = 0;
        rows.push_back(progress_line(r));
      }
    }
  };
  std::vector<std::string> straight, split;
  Trainer a(c, 21);
  rows_of(a, 300, straight);
  Trainer b(c, 21);
  rows_of(b, 137, split);  // mid-episode in every env, mid n-step window
  const std::string dir = tmpdir(prioritized    ? "exact_prioritized"
                                 : ensemble > 1 ? "exact_ensemble"
                                                : "exact");  // the tests may run at once
  b.save_checkpoint(dir);
  Trainer resumed(c, 5);
  EXPECT_TRUE(resumed.load_checkpoint(dir));
  rows_of(resumed, 300 - 137, split);
  EXPECT_EQ(straight, split);
  ASSERT_GT(straight.size(), 10u);
  ASSERT_EQ(a.learners().size(), size_t(2 * ensemble));
  for (size_t l = 0; l < a.learners().size(); ++l) {
    auto pa = a.learners()[l]->online()->parameters(),
         pb = resumed.learners()[l]->online()->parameters();
    for (size_t i = 0; i < pa.size(); ++i)
      EXPECT_TRUE(torch::equal(pa[i], pb[i])) << "learner " << l << " tensor " << i;
  }
  EXPECT_EQ(a.interactions(), resumed.interactions());
  for (int l = 0; l < 2; ++l) {
    EXPECT_EQ(a.memories()[size_t(l)]->prioritized(), prioritized);
    if (prioritized) {
      EXPECT_EQ(a.memories()[size_t(l)]->save(), resumed.memories()[size_t(l)]->save())
          << "learner " << l;
    } else {
      EXPECT_GT(a.memories()[size_t(l)]->marked(), 0);
      EXPECT_EQ(a.memories()[size_t(l)]->marked(), resumed.memories()[size_t(l)]->marked());
    }
  }
  // Without its memory file a checkpoint still resumes, inexactly.
  std::filesystem::remove(dir + "/memory0.bin");
  Trainer inexact(c, 5);
  EXPECT_FALSE(inexact.load_checkpoint(dir));
  EXPECT_EQ(inexact.memories()[0]->size(), 0);
}

TEST(Trainer, ResumeFromACheckpointContinuesExactlyAsWithoutTheInterruption) {
  expect_exact_resume(false);
}

TEST(Trainer, ResumeOfAnEnsembleContinuesExactly) {
  expect_exact_resume(false, 2);  // four networks learning from two memories
}

TEST(Trainer, ResumeOfPrioritizedReplayContinuesExactly) {
  expect_exact_resume(true);
  // And prioritized replay really changes what is learned from the same start.
  Config c = small(Algo::Homogeneous);
  c.task.horizon = 60;
  auto weights = [&](double priority) {
    c.train.priority = priority;
    Trainer t(c, 3);
    for (int k = 0; k < 200; ++k) t.step();
    return t.learners()[0]->online()->parameters()[0].clone();
  };
  EXPECT_FALSE(torch::equal(weights(0.0), weights(0.6)));
}

TEST(Trainer, StallReplayMarksTheLastStepsOfEpisodesThatTimeOut) {
  // train.stall_steps 1 with one-step returns: each timed-out episode marks
  // the last transition of each robot; an episode that ends on a wall, or
  // succeeds, marks none.
  Config c = small(Algo::Homogeneous);
  c.task.horizon = 40;
  c.train.stall_replay = 0.5;
  c.train.stall_steps = 1;
  c.train.learning_starts = 1000000;  // random actions throughout: walls and timeouts
  Trainer t(c, 4);
  int64_t timeouts = 0, others = 0;
  for (int k = 0; k < 1500; ++k) {
    t.step();
    // A timeout's return is 40 steps of -0.1; a wall's includes the -100.
    for (const EpisodeRow& r : t.recent())
      (std::abs(r.ret - 40 * c.task.reward_step) < 1e-3 ? timeouts : others) += 1;
  }
  ASSERT_GT(timeouts, 10);
  ASSERT_GT(others, 10);
  ReplayBuffer& m = *t.memories()[0];
  EXPECT_EQ(m.marked(), 2 * timeouts);
  // Drawn from the marks only: each is the last step before the horizon
  // (bootstrapped: discount γ, reward -0.1), none a wall's (discount 0).
  Rng rng(9);
  TransitionBatch b;
  m.sample(400, rng, b, 400);
  for (int k = 0; k < b.size; ++k) {
    EXPECT_FLOAT_EQ(b.discount[k], float(c.train.gamma));
    EXPECT_FLOAT_EQ(b.reward[k], float(c.task.reward_step));
  }
  // A uniform batch holds the walls too.
  m.sample(400, rng, b);
  EXPECT_GT(std::count(b.discount.begin(), b.discount.end(), 0.f), 0);
}

TEST(Trainer, TwoLearnerThreadsGiveTheSameNumbersAsOne) {
  // Heterogeneous, or an ensemble: every second network runs on a helper
  // thread; the batches are drawn in the same order, so the run is the same
  // bit for bit.
  for (auto [algo, ensemble] :
       {std::pair{Algo::Heterogeneous, 1}, {Algo::Homogeneous, 2}, {Algo::Heterogeneous, 2}}) {
    auto run = [algo = algo, ensemble = ensemble](int threads) {
      Config c = small(algo);
      c.task.horizon = 80;
      c.train.ensemble = ensemble;
      c.train.learner_threads = threads;
      Trainer t(c, 13);
      std::vector<std::string> rows;
      for (int k = 0; k < 250; ++k) {
        t.step();
        for (EpisodeRow r : t.recent()) {
          r.wall_time = 0;
          rows.push_back(progress_line(r));
        }
      }
      std::vector<torch::Tensor> w;
      for (auto& l : t.learners())
        for (auto& p : l->online()->parameters()) w.push_back(p.clone());
      return std::make_pair(rows, w);
    };
    const auto a = run(1), b = run(2);
    EXPECT_EQ(a.first, b.first) << name_of(algo) << " ensemble " << ensemble;
    ASSERT_EQ(a.second.size(), b.second.size());
    for (size_t i = 0; i < a.second.size(); ++i)
      EXPECT_TRUE(torch::equal(a.second[i], b.second[i]))
          << name_of(algo) << " " << ensemble << " " << i;
  }
}

TEST(Trainer, AnEnsembleLearnsItsNetworksFromOneMemoryAndActsOnTheirMeanQ) {
  for (Algo algo : {Algo::Homogeneous, Algo::Heterogeneous}) {
    const size_t N = size_t(network_count(algo));
    Config c = small(algo);
    c.train.ensemble = 2;
    c.train.learning_starts = 1000000;  // no updates yet: the acting alone
    Trainer t(c, 7);
    ASSERT_EQ(t.memories().size(), N) << name_of(algo);
    ASSERT_EQ(t.learners().size(), 2 * N) << name_of(algo);
    for (size_t n = 0; n < N; ++n)  // each starts from weights of its own
      EXPECT_FALSE(same_weights(t.learners()[n]->online(), t.learners()[N + n]->online()));
    t.step();
    // Each controller's Q-values are the mean of its network's two learners'
    // (reward scale 1 and no shaping: paper_q is the raw Q).
    for (int e = 0; e < t.env().size(); ++e) {
      const std::vector<float> q = t.paper_q(e);
      for (int ctl = 0; ctl < 2; ++ctl) {
        const size_t n = size_t(t.layout().network_of(ctl));
        const float* o = t.acted_obs(e) + ctl * kObsSize;
        const std::vector<float> obs(o, o + kObsSize);
        const auto q0 = q_of(t.learners()[n]->online(), obs),
                   q1 = q_of(t.learners()[N + n]->online(), obs);
        for (int a = 0; a < kActions; ++a)
          EXPECT_NEAR(q[size_t(ctl * kActions + a)], 0.5f * (q0[size_t(a)] + q1[size_t(a)]), 1e-5f)
              << name_of(algo) << " env " << e << " controller " << ctl;
        EXPECT_GT(std::abs(q0[0] - q1[0]), 1e-4f);  // two different networks' mean, not one's
      }
    }
    // Trained: every learner takes its updates, and the memory holds each
    // transition once, as with one network.
    c.train.learning_starts = 200;
    Trainer u(c, 7);
    for (int k = 0; k < 150; ++k) u.step();
    EXPECT_GT(u.learners()[0]->updates(), 0) << name_of(algo);
    for (auto& l : u.learners()) EXPECT_EQ(l->updates(), u.learners()[0]->updates());
    EXPECT_EQ(u.memories()[0]->pushed(), (algo == Algo::Homogeneous ? 2 : 1) * 4 * 150);
    // The model is their ensemble: model.json's networks, weights member by member.
    const std::string dir = tmpdir(std::string("ensemble_") + name_of(algo));
    u.save(dir);
    LoadedModel m = load_model(dir);
    EXPECT_EQ(m.meta.members, 2);
    ASSERT_EQ(m.nets.size(), 2 * N);
    for (size_t l = 0; l < 2 * N; ++l)
      EXPECT_TRUE(same_weights(m.nets[l], u.learners()[l]->model()));
    // Two networks of one memory made the same at the start still part: each
    // draws batches of its own.
    Trainer same(c, 7);
    for (size_t n = 0; n < N; ++n) {
      DoubleDqn &a = *same.learners()[n], &b = *same.learners()[N + n];
      copy_parameters(a.online(), b.online());
      copy_parameters(a.target(), b.target());
      copy_parameters(a.model(), b.model());
      ASSERT_TRUE(same_weights(a.online(), b.online()));
    }
    for (int k = 0; k < 150; ++k) same.step();
    for (size_t n = 0; n < N; ++n)
      EXPECT_FALSE(same_weights(same.learners()[n]->online(), same.learners()[N + n]->online()))
          << name_of(algo) << " network " << n;
  }
}

TEST(Trainer, DefaultTrainingStartsArePinned) {
  // The default mix (any starts, 30 % paper, half near the door, no tight
  // share) over a few hundred episodes: a change to how training starts are
  // drawn changes this value. Update it only on purpose, and say why.
  Config c;
  c.train.replay_size = 20000;
  c.train.learning_starts = 1000000;  // no updates: only the starts matter
  c.task.horizon = 20;
  c.train.ensemble = 1;  // one network acting (the hash was taken so; the starts' draw is the same)
  c.train.learner_threads = 1;
  Trainer t(c, 3);
  uint64_t h = 1469598103934665603ULL;  // FNV-1a over the starts' bytes
  auto mix = [&](double v) {
    unsigned char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    for (unsigned char x : b) h = (h ^ x) * 1099511628211ULL;
  };
  int starts = 0;
  auto take = [&] {
    for (int e = 0; e < t.env().size(); ++e)
      if (t.interactions() == 0 || t.env().terminated()[e] || t.env().truncated()[e]) {
        const InitialCondition& s = t.env().env(e).start();
        for (double v : {s.x, s.y, s.phi, s.theta1, s.theta2}) mix(v);
        ++starts;
      }
  };
  take();
  for (int k = 0; k < 200; ++k) {
    t.step();
    take();
  }
  EXPECT_GT(starts, 150);
  EXPECT_EQ(h, 3538885904812309469ULL)
      << "training start hash is " << h << " over " << starts << " starts";
}

// train.mirror: every transition is stored with its mirror image, for the
// robots' own actions and for the centralized joint action.
TEST(Trainer, MirrorStoresEveryTransitionWithItsMirrorImage) {
  for (Algo algo : {Algo::Homogeneous, Algo::Centralized}) {
    Config c = small(algo);
    c.train.mirror = true;
    c.train.learning_starts = 1000000;  // no updates: the memory alone
    Trainer t(c, 5);
    for (int k = 0; k < 10; ++k) t.step();
    const int per_step = algo == Algo::Homogeneous ? 2 * 4 : 4;
    ASSERT_EQ(t.memories()[0]->pushed(), 2 * per_step * 10) << name_of(algo);
    Rng rng(3);
    TransitionBatch b;
    t.memories()[0]->sample(4000, rng, b);  // every stored transition, almost surely
    std::set<std::pair<std::vector<float>, int64_t>> seen;
    for (size_t i = 0; i < b.action.size(); ++i)
      seen.insert({std::vector<float>(b.obs.begin() + long(i) * kObsSize,
                                      b.obs.begin() + long(i + 1) * kObsSize),
                   b.action[i]});
    EXPECT_EQ(seen.size(), size_t(2 * per_step * 10)) << name_of(algo);
    for (const auto& [obs, action] : seen) {
      std::vector<float> m(kObsSize);
      mirror_observation(obs.data(), m.data());
      const int64_t ma =
          algo == Algo::Centralized ? mirror_joint_action(int(action)) : mirror_action(int(action));
      // Stored too, to the rounding of π − θ.
      const bool found = std::any_of(seen.begin(), seen.end(), [&](const auto& other) {
        if (other.second != ma) return false;
        for (int i = 0; i < kObsSize; ++i)
          if (std::abs(other.first[size_t(i)] - m[size_t(i)]) > 1e-5f) return false;
        return true;
      });
      EXPECT_TRUE(found) << name_of(algo) << " action " << action;
    }
  }
}

// A config that leaves the learner-dependent keys out trains with the
// learner's own profile: the homogeneous and centralized learners' two
// networks on two threads share one memory that holds every transition and
// its mirror image; the heterogeneous learner's robots' networks, one per
// memory on one thread, store each once.
TEST(Trainer, KeysLeftOutTrainWithTheLearnersOwnProfile) {
  for (Algo algo : {Algo::Homogeneous, Algo::Heterogeneous, Algo::Centralized}) {
    Config c = small(algo);
    c.train.ensemble = kLearnersOwn;
    c.train.learner_threads = kLearnersOwn;
    c.train.mirror.reset();
    c.train.learning_starts = 1000000;  // no updates: the memory alone
    Trainer t(c, 5);
    for (int k = 0; k < 10; ++k) t.step();
    const bool het = algo == Algo::Heterogeneous;
    // Two learners each: two networks of one memory, or one per robot.
    EXPECT_EQ(t.learners().size(), 2u) << name_of(algo);
    EXPECT_EQ(t.memories().size(), het ? 2u : 1u) << name_of(algo);
    EXPECT_EQ(t.config().train.learner_threads, het ? 1 : 2) << name_of(algo);
    // Transitions a step into the first memory (4 envs): both robots'
    // (homogeneous), the joint one (centralized), robot 1's (heterogeneous);
    // twice that mirrored.
    const int per_step = algo == Algo::Homogeneous ? 2 * 4 : 4;
    EXPECT_EQ(t.memories()[0]->pushed(), (het ? 1 : 2) * per_step * 10) << name_of(algo);
  }
}
