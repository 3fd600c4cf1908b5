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
#include "tests/scratch.h"

using namespace rodcarry;

namespace {
Config small(Algo algo) {
  Config c;
  c.train.algo = algo;
  c.train.num_envs = 4;
  c.train.batch = 32;
  c.train.learning_starts = 200;
  c.train.replay_size = 20000;
  c.train.n_step = 1;
  c.train.shaping = 0;
  c.train.torch_threads = 1;
  c.train.demo_envs = 0;
  c.train.reward_scale = 1;
  c.train.members = 1;  // one training; the Run tests of train.members set it
  return c;
}
std::string tmpdir(const std::string& name) { return scratch::path("trainer_" + name); }
std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
// The message of the InputError that `f` throws, or "no error".
template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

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

TEST(Model, SaveLoadRoundTripGivesTheSameQValues) {
  Trainer t(small(Algo::Heterogeneous), 5);
  for (int k = 0; k < 100; ++k) t.step();
  const std::string dir = tmpdir("hetero");
  t.save(dir + "/final");
  LoadedModel m = load_model(dir);  // a run directory: its final/ model
  EXPECT_EQ(m.meta.algorithm, Algo::Heterogeneous);
  EXPECT_EQ(m.meta.interactions, 400);
  ASSERT_EQ(m.nets.size(), 2u);
  std::vector<float> x(kObsSize, 0.3f);
  for (int r = 0; r < 2; ++r) {
    // The saved model is the averaged network (train.average_over, on by default).
    torch::NoGradGuard g;
    auto want =
        t.learners()[size_t(r)]->model()->forward(torch::from_blob(x.data(), {1, kObsSize}));
    auto q = m.nets[size_t(r)]->forward(torch::from_blob(x.data(), {1, kObsSize}));
    for (int a = 0; a < 4; ++a) EXPECT_FLOAT_EQ(want[0][a].item<float>(), q[0][a].item<float>());
  }
}

TEST(Model, BadModelFilesAreRefusedWithTheirPath) {
  Trainer t(small(Algo::Homogeneous), 6);
  const std::string dir = tmpdir("bad");
  t.save(dir);
  auto message = [](const std::string& p) { return input_error_of([&] { load_model(p); }); };
  EXPECT_NE(message(dir + "/nope").find("no such file"), std::string::npos);
  // Truncated weights.
  std::filesystem::resize_file(dir + "/weights.pt", 100);
  EXPECT_NE(message(dir).find("truncated"), std::string::npos) << message(dir);
  // Wrong observation size.
  t.save(dir);
  std::string meta = read_text(dir + "/model.json");
  const auto at = meta.find("\"obs_size\": 18");
  ASSERT_NE(at, std::string::npos);
  meta.replace(at, 14, "\"obs_size\": 20");
  std::ofstream(dir + "/model.json") << meta;
  EXPECT_NE(message(dir).find("obs_size 20"), std::string::npos) << message(dir);
  std::filesystem::remove(dir + "/model.json");
  EXPECT_NE(message(dir).find("no model.json"), std::string::npos);
}

TEST(Model, PythonTorchLoadsTheSavedStateDict) {
  // Debian's python3-torch is the same 1.13.1 as libtorch: a saved model must
  // load with torch.load as a state dict and give the same Q-values, with
  // either head.
  for (const QHead head : {QHead::Plain, QHead::Dueling}) {
    Config c = small(Algo::Homogeneous);
    c.train.head = head;
    Trainer t(c, 7);
    for (int k = 0; k < 100; ++k) t.step();
    const std::string dir = tmpdir(std::string("python_") + name_of(head));
    t.save(dir);
    std::vector<float> x(kObsSize);
    for (int k = 0; k < kObsSize; ++k) x[size_t(k)] = 0.1f * float(k) - 0.7f;
    std::vector<float> q(4);
    {
      torch::NoGradGuard g;  // the saved network is the averaged one
      auto out = t.learners()[0]->model()->forward(torch::from_blob(x.data(), {1, kObsSize}));
      for (int a = 0; a < 4; ++a) q[size_t(a)] = out[0][a].item<float>();
    }
    std::ofstream ref(dir + "/ref.txt");
    ref.precision(9);
    for (float v : x) ref << v << " ";
    ref << "\n";
    for (float v : q) ref << v << " ";
    ref << "\n";
    ref.close();
    // Debian's interpreter, where python3-torch is installed (not whatever python3 is on PATH).
    const std::string cmd =
        "/usr/bin/python3 " + std::string(RODCARRY_SOURCE_DIR) + "/tests/load_model.py " + dir;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
}

TEST(Model, ADuelingModelSavesItsHeadAndLoadsWithTheSameQValues) {
  Config c = small(Algo::Centralized);
  c.train.head = QHead::Dueling;
  Trainer t(c, 8);
  for (int k = 0; k < 100; ++k) t.step();
  const std::string dir = tmpdir("dueling");
  t.save(dir);
  std::string meta = read_text(dir + "/model.json");
  EXPECT_NE(meta.find("\"head\": \"dueling\""), std::string::npos) << meta;
  LoadedModel m = load_model(dir);
  EXPECT_EQ(m.meta.head, QHead::Dueling);
  ASSERT_EQ(m.nets.size(), 1u);
  std::vector<float> x(kObsSize);
  for (int k = 0; k < kObsSize; ++k) x[size_t(k)] = 0.07f * float(k) - 0.5f;
  {
    torch::NoGradGuard g;
    auto want = t.learners()[0]->model()->forward(torch::from_blob(x.data(), {1, kObsSize}));
    auto got = m.nets[0]->forward(torch::from_blob(x.data(), {1, kObsSize}));
    ASSERT_EQ(got.size(1), 16);
    EXPECT_TRUE(torch::equal(want, got));
  }
  // Read as a plain network, its weights do not fit: refused by name.
  const auto at = meta.find("\"head\": \"dueling\",\n  ");
  ASSERT_NE(at, std::string::npos);
  std::ofstream(dir + "/model.json") << meta.substr(0, at) + meta.substr(at + 21);
  const std::string lost = input_error_of([&] { load_model(dir); });
  EXPECT_NE(lost.find("weights.pt lacks 'out.weight'"), std::string::npos) << lost;
  std::string bad = meta;
  bad.replace(bad.find("\"dueling\""), 9, "\"duel\"");
  std::ofstream(dir + "/model.json") << bad;
  const std::string unknown = input_error_of([&] { load_model(dir); });
  EXPECT_NE(unknown.find("unknown head 'duel' (expected plain or dueling)"), std::string::npos)
      << unknown;
}

namespace {
// Q of every output of `net` for one observation.
std::vector<float> q_of(QNetwork& net, std::vector<float> x) {
  torch::NoGradGuard g;
  auto q = net->forward(torch::from_blob(x.data(), {1, kObsSize})).contiguous();
  return std::vector<float>(q.data_ptr<float>(), q.data_ptr<float>() + q.numel());
}
bool same_weights(QNetwork& a, QNetwork& b) {
  auto pa = a->parameters(), pb = b->parameters();
  if (pa.size() != pb.size()) return false;
  for (size_t i = 0; i < pa.size(); ++i)
    if (!torch::equal(pa[i], pb[i])) return false;
  return true;
}
}  // namespace

TEST(Model, AnEnsembleKeepsItsMembersAndActsOnTheirMeanQ) {
  // Two heterogeneous models from different seeds: four networks.
  Trainer t1(small(Algo::Heterogeneous), 11), t2(small(Algo::Heterogeneous), 12);
  for (int k = 0; k < 100; ++k) {
    t1.step();
    t2.step();
  }
  const std::string dir = tmpdir("ensemble");
  t1.save(dir + "/one");
  EXPECT_EQ(read_text(dir + "/one/model.json").find("members"),
            std::string::npos);  // a single model: as before
  std::vector<LoadedModel> parts;
  parts.push_back(t1.model_copy());
  parts.push_back(t2.model_copy());
  LoadedModel e = ensemble_of(std::move(parts), {"a", "b"});
  ASSERT_EQ(e.meta.members, 2);
  save_model(dir + "/ens", e.meta, e.nets);
  EXPECT_NE(read_text(dir + "/ens/model.json").find("\"members\": 2"), std::string::npos);
  LoadedModel back = load_model(dir + "/ens");
  ASSERT_EQ(back.meta.members, 2);
  ASSERT_EQ(back.nets.size(), 4u);
  std::vector<float> x(kObsSize);
  for (int k = 0; k < kObsSize; ++k) x[size_t(k)] = 0.05f * float(k) - 0.4f;
  // Member by member, robot by robot: the networks come back in their order.
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(q_of(back.nets[size_t(r)], x), q_of(t1.learners()[size_t(r)]->model(), x));
    EXPECT_EQ(q_of(back.nets[size_t(2 + r)], x), q_of(t2.learners()[size_t(r)]->model(), x));
  }
  // The policy's Q is the members' mean, and it acts greedily on it.
  ModelPolicy p1(t1.model_copy(), Config().task), p2(t2.model_copy(), Config().task),
      pe(std::move(back), Config().task);
  std::vector<float> obs(2 * kObsSize);
  for (size_t k = 0; k < obs.size(); ++k) obs[k] = 0.03f * float(k % 23) - 0.3f;
  const auto a = p1.action_values(obs.data()), b = p2.action_values(obs.data()),
             m = pe.action_values(obs.data());
  ASSERT_EQ(m.size(), 8u);
  bool differ = false;
  for (size_t i = 0; i < m.size(); ++i) {
    EXPECT_NEAR(m[i], 0.5f * (a[i] + b[i]), 1e-4f * (1 + std::abs(m[i])));
    differ = differ || std::abs(a[i] - b[i]) > 1e-3f;
  }
  EXPECT_TRUE(differ);  // two seeds: a mean that is neither member
  Decision d;
  pe.act(obs.data(), 1, nullptr, &d);
  for (int r = 0; r < 2; ++r) {
    const auto* row = m.data() + 4 * r;
    EXPECT_EQ(d.actions[size_t(r)], int(std::max_element(row, row + 4) - row));
  }
}

TEST(Model, AnEnsembleOfUnlikeModelsIsRefusedNamingTheField) {
  Trainer h(small(Algo::Homogeneous), 1), c(small(Algo::Centralized), 1);
  std::vector<LoadedModel> parts;
  parts.push_back(h.model_copy());
  parts.push_back(c.model_copy());
  const std::string algorithm = input_error_of([&] {
    ensemble_of(std::move(parts), {"runs/h", "runs/c"});
  });
  EXPECT_NE(
      algorithm.find("model runs/c: its algorithm centralized differs from runs/h's homogeneous"),
      std::string::npos)
      << algorithm;
  Config dc = small(Algo::Homogeneous);
  dc.train.head = QHead::Dueling;
  Trainer d(dc, 1);
  parts.clear();
  parts.push_back(h.model_copy());
  parts.push_back(d.model_copy());
  const std::string head = input_error_of([&] {
    ensemble_of(std::move(parts), {"runs/h", "runs/d"});
  });
  EXPECT_NE(head.find("model runs/d: its head dueling differs from runs/h's plain"),
            std::string::npos)
      << head;
  // A model file declaring more members than it holds, or too many.
  const std::string dir = tmpdir("members");
  h.save(dir);
  std::string meta = read_text(dir + "/model.json");
  meta.replace(meta.find("\"version\""), 0, "\"members\": 2,\n  ");
  std::ofstream(dir + "/model.json") << meta;
  const std::string lacks = input_error_of([&] { load_model(dir); });
  EXPECT_NE(lacks.find("weights.pt lacks 'member1."), std::string::npos) << lacks;
  // Anything but an integer in [1, 16] is refused by name, not rounded or wrapped.
  for (const std::string bad : {"17", "0", "2.5", "\"two\"", "true", "4294967298", "1e20"}) {
    std::string m = meta;
    m.replace(m.find("\"members\": 2"), 12, "\"members\": " + bad);
    std::ofstream(dir + "/model.json") << m;
    try {
      load_model(dir);
      ADD_FAILURE() << bad << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("model.json \"members\" is "), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(": expected an integer in [1, 16]"), std::string::npos)
          << e.what();
    }
  }
}

TEST(Run, EnsembleLagMakesFinalTheFinalNetworkAndAnOlderCheckpoints) {
  Config c = small(Algo::Homogeneous);
  c.train.steps = 3000;  // 4 envs: 750 steps
  c.train.checkpoint_every = 1000;
  c.train.select_every = 0;
  c.train.save_memory = false;
  c.train.ensemble_lag = 1500;  // the newest checkpoint at or before 1500: step_1000
  const std::string dir = tmpdir("lag");
  std::vector<std::string> said;
  RunSetup setup;
  setup.dir = dir;
  setup.say = [&](const std::string& s) { said.push_back(s); };
  ASSERT_TRUE(train_run(c, 3, setup));
  LoadedModel fin = load_model(dir);
  ASSERT_EQ(fin.meta.members, 2);
  ASSERT_EQ(fin.nets.size(), 2u);
  EXPECT_EQ(fin.meta.interactions, 3000);
  LoadedModel at3 = load_model(dir + "/checkpoints/step_3000"),
              at1 = load_model(dir + "/checkpoints/step_1000"),
              at2 = load_model(dir + "/checkpoints/step_2000");
  EXPECT_TRUE(same_weights(fin.nets[0], at3.nets[0]));
  EXPECT_TRUE(same_weights(fin.nets[1], at1.nets[0]));
  EXPECT_FALSE(same_weights(fin.nets[1], at2.nets[0]));
  EXPECT_EQ(at3.meta.members, 1);  // checkpoints stay single networks
  ASSERT_FALSE(said.empty());
  EXPECT_NE(said.back().find("final/ is the ensemble of the final network and the one of"),
            std::string::npos)
      << said.back();
  // Training on from the ensemble final/: it resumes from its member 0, and
  // the new final/ pairs the new network with step_2000 (the newest at or before 2500).
  c.train.steps = 4000;
  ASSERT_TRUE(train_run(c, 3, setup));
  LoadedModel fin2 = load_model(dir);
  ASSERT_EQ(fin2.meta.members, 2);
  EXPECT_EQ(fin2.meta.interactions, 4000);
  EXPECT_TRUE(same_weights(fin2.nets[0], load_model(dir + "/checkpoints/step_4000").nets[0]));
  EXPECT_TRUE(same_weights(fin2.nets[1], at2.nets[0]));
  // No checkpoint that old (a run shorter than the lag, as a short run is
  // under the default lag): final/ is the network alone, and the run says so.
  Config d = small(Algo::Homogeneous);
  d.train.steps = 1000;
  d.train.checkpoint_every = 1000;
  d.train.select_every = 0;
  d.train.ensemble_lag = 5000;
  RunSetup s2 = setup;
  s2.dir = tmpdir("lag_none");
  said.clear();
  ASSERT_TRUE(train_run(d, 3, s2));
  EXPECT_EQ(load_model(s2.dir).meta.members, 1);
  ASSERT_FALSE(said.empty());
  EXPECT_NE(said.back().find("no checkpoint is that much older"), std::string::npos) << said.back();
}

// progress.csv's rows without their wall-clock times.
std::vector<std::string> progress_rows(const std::string& dir) {
  std::vector<std::string> out;
  for (EpisodeRow r : read_progress(dir + "/progress.csv")) {
    r.wall_time = 0;
    out.push_back(progress_line(r));
  }
  return out;
}

Config two_members() {
  Config c = small(Algo::Homogeneous);
  c.train.members = 2;
  c.train.steps = 2000;  // 4 envs: 500 steps
  c.train.checkpoint_every = 1000;
  c.train.ensemble_lag = 1000;
  c.train.select_every = 1000;
  c.train.select_trials = 4;
  return c;
}

TEST(Run, TwoMembersTrainSideBySideAndFinalIsTheirEnsemble) {
  // Member 1 of a two-member run is the one-member run of the same seed, bit
  // for bit; member 2 has a seed of its own; final/ holds both members' lag
  // ensembles and progress.csv every member's episodes, numbered through.
  Config c = two_members();
  RunSetup setup;
  setup.dir = tmpdir("members2");
  ASSERT_TRUE(train_run(c, 3, setup));
  Config one = c;
  one.train.members = 1;
  RunSetup setup1;
  setup1.dir = tmpdir("members1");
  ASSERT_TRUE(train_run(one, 3, setup1));

  LoadedModel fin = load_model(setup.dir), single = load_model(setup1.dir);
  EXPECT_EQ(fin.meta.members, 4);  // two members, each with its lagged network
  EXPECT_EQ(fin.meta.trainings, 2);
  EXPECT_EQ(fin.meta.interactions, 2000);  // each member's
  EXPECT_EQ(single.meta.trainings, 1);
  ASSERT_EQ(single.nets.size(), 2u);
  LoadedModel m1 = load_model(setup.dir + "/final/member1"),
              m2 = load_model(setup.dir + "/final/member2");
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE(same_weights(m1.nets[i], single.nets[i])) << i;
    EXPECT_TRUE(same_weights(fin.nets[i], m1.nets[i])) << i;
    EXPECT_TRUE(same_weights(fin.nets[2 + i], m2.nets[i])) << i;
  }
  EXPECT_FALSE(same_weights(m1.nets[0], m2.nets[0]));

  const auto run = nlohmann::json::parse(read_text(setup.dir + "/run.json"));
  EXPECT_EQ(run.at("members").get<int>(), 2);
  EXPECT_EQ(run.at("member_seeds").get<std::vector<uint64_t>>(),
            (std::vector<uint64_t>{3, member_seed(3, 1)}));
  EXPECT_NE(member_seed(3, 1), member_seed(3, 2));

  const auto rows = read_progress(setup.dir + "/progress.csv");
  ASSERT_EQ(int64_t(rows.size()), m1.meta.episodes + m2.meta.episodes);
  EXPECT_EQ(fin.meta.episodes, int64_t(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i].episode, int64_t(i + 1));
  EXPECT_LE(rows.back().step, 2000);  // "step" counts each member's interactions
  EXPECT_GT(rows.back().step, 1000);
  // A checkpoint's model is the members' networks as they were; best/ the
  // ensemble that validated best.
  EXPECT_EQ(load_model(setup.dir + "/checkpoints/step_1000").meta.members, 2);
  EXPECT_EQ(load_model(setup.dir + "/best").meta.members, 2);
  EXPECT_TRUE(std::filesystem::exists(setup.dir + "/best/selection.json"));
}

TEST(Run, ARunOfTheDefaultTrainsTheLearnersOwnMembersAndRecordsThem) {
  // train.members and train.update_every left at 0: a centralized run trains
  // 3 members updating every 24 interactions, and its config.toml says so,
  // so that it reads the same under a later default.
  Config c = small(Algo::Centralized);
  c.train.members = 0;
  c.train.steps = 2000;
  c.train.select_every = 0;
  RunSetup setup;
  setup.dir = tmpdir("own_members");
  auto run = Run::create(c, 5, setup);
  EXPECT_EQ(run->members(), 3);
  const Config recorded = load_run_config(setup.dir + "/config.toml");
  EXPECT_EQ(recorded.train.members, 3);
  EXPECT_EQ(recorded.train.update_every, 24);
  EXPECT_EQ(nlohmann::json::parse(read_text(setup.dir + "/run.json")).at("members").get<int>(), 3);
  // Member 1 updates as a one-member trainer of the same seed updating every
  // 24 interactions does, and less often than one updating every 16.
  while (run->trainer().interactions() < 1200) run->step();
  const int64_t n = run->trainer().interactions(), updates = run->trainer().times().updates;
  const auto updates_every = [&](int u) {
    Config one = c;
    one.train.members = 1;
    one.train.update_every = u;
    Trainer t(one, 5);
    while (t.interactions() < n) t.step();
    return t.times().updates;
  };
  EXPECT_GT(updates, 0);
  EXPECT_EQ(updates, updates_every(24));
  EXPECT_LT(updates, updates_every(16));
  run->finish(true);
  run.reset();
  // A resume with the default's 0 changes nothing, and leaves config.toml as it was.
  const std::string file = read_text(setup.dir + "/config.toml");
  auto again = Run::resume(setup, [](Config& k) {
    k.train.members = 0;
    k.train.update_every = 0;
  });
  EXPECT_EQ(again->members(), 3);
  EXPECT_GE(again->trainer().interactions(), n);  // where the members met at the stop
  EXPECT_EQ(again->trainer().interactions(), load_model(setup.dir).meta.interactions);
  EXPECT_EQ(again->member(0).config().train.update_every, 24);
  EXPECT_EQ(read_text(setup.dir + "/config.toml"), file);
  again.reset();
  // A centralized run recorded before the default changed (2 members, every
  // 16) resumes with its own values.
  Config before = c;
  before.train.members = 2;
  before.train.update_every = 16;
  RunSetup old;
  old.dir = tmpdir("own_members_before");
  auto first = Run::create(before, 5, old);
  while (first->trainer().interactions() < 400) first->step();
  first->finish(true);
  first.reset();
  auto resumed = Run::resume(old, nullptr);
  EXPECT_EQ(resumed->members(), 2);
  EXPECT_EQ(resumed->member(0).config().train.update_every, 16);
  EXPECT_EQ(load_run_config(old.dir + "/config.toml").train.members, 2);
}

TEST(Run, AStoppedTwoMemberRunResumesAsIfNeverStopped) {
  Config c = two_members();
  RunSetup straight;
  straight.dir = tmpdir("members_straight");
  ASSERT_TRUE(train_run(c, 4, straight));

  RunSetup split;
  split.dir = tmpdir("members_split");
  {  // stopped as a Ctrl-C stops it, once member 1 is past 1200
    auto run = Run::create(c, 4, split);
    while (run->trainer().interactions() < 1200) run->step();
    run->finish(true);
  }
  // Where it stopped: where the members met, member 2 perhaps up to 64
  // vector steps ahead of member 1 (the rows and networks do not depend on it).
  const int64_t at = load_model(split.dir).meta.interactions;
  EXPECT_GE(at, 1200);
  EXPECT_LE(at, 1200 + 64 * c.train.num_envs);
  const std::string stopped = split.dir + "/checkpoints/step_" + std::to_string(at);
  EXPECT_TRUE(std::filesystem::exists(stopped + "/member2/trainer.json"));
  // The newest checkpoint (final/, written after it) alone keeps the members' memories.
  EXPECT_TRUE(std::filesystem::exists(split.dir + "/final/member2/memory0.bin"));
  EXPECT_FALSE(std::filesystem::exists(stopped + "/member2/memory0.bin"));
  ASSERT_TRUE(train_run(c, 4, split));
  EXPECT_EQ(progress_rows(split.dir), progress_rows(straight.dir));
  LoadedModel a = load_model(straight.dir), b = load_model(split.dir);
  ASSERT_EQ(a.nets.size(), b.nets.size());
  for (size_t i = 0; i < a.nets.size(); ++i) EXPECT_TRUE(same_weights(a.nets[i], b.nets[i])) << i;
  // A member that does not load sends the resume to the next older checkpoint.
  std::filesystem::remove(split.dir + "/final/member2/trainer.pt");
  std::filesystem::remove_all(split.dir + "/checkpoints/step_2000/member2");
  std::vector<std::string> said;
  split.say = [&](const std::string& s) { said.push_back(s); };
  auto resumed = Run::resume(split, [](Config& k) { k.train.steps = 3000; });
  EXPECT_EQ(resumed->resumed_from(), stopped);
  EXPECT_EQ(resumed->trainer().interactions(), at);
  EXPECT_EQ(resumed->members(), 2);
  EXPECT_EQ(resumed->total_interactions(), 2 * at);
  ASSERT_FALSE(said.empty());
  EXPECT_NE(said[0].find("member2"), std::string::npos) << said[0];
}

TEST(Run, ADivergedMemberStopsTheRunAndTheRunEndsCleanly) {
  // Member 2's loss turns NaN on its own thread: the run's next step throws,
  // and the run, destroyed with a chunk perhaps still running, waits for it.
  Config c = two_members();
  c.train.steps = 100000;
  c.train.select_every = 0;
  RunSetup setup;
  setup.dir = tmpdir("members_nan");
  auto run = Run::create(c, 8, setup);
  while (run->trainer().interactions() < 1000) run->step();  // the members meet at the checkpoint
  ASSERT_EQ(run->member(1).interactions(), run->trainer().interactions());
  {
    torch::NoGradGuard g;
    run->member(1).learners()[0]->online()->fc1->weight[0][0] =
        std::numeric_limits<float>::quiet_NaN();
  }
  EXPECT_THROW(
      {
        for (int k = 0; k < 200; ++k) run->step();
      },
      TrainingDiverged);
  run.reset();
  // train.episodes measures a member, and members end at different counts.
  Config e = two_members();
  e.train.episodes = 50;
  EXPECT_NE(input_error_of([&] { validate(e); }).find("train.episodes = 50 with train.members = 2"),
            std::string::npos);
}

TEST(Run, AResumeOfACompleteRunRebuildsAFinalThatIsMissingDamagedOrMadeWithAnotherLag) {
  Config c = small(Algo::Homogeneous);
  c.train.steps = 3000;
  c.train.checkpoint_every = 1000;  // step_3000 is the final network
  c.train.select_every = 0;
  c.train.ensemble_lag = 0;
  const std::string dir = tmpdir("rebuild");
  RunSetup setup;
  setup.dir = dir;
  ASSERT_TRUE(train_run(c, 5, setup));
  LoadedModel at3 = load_model(dir + "/checkpoints/step_3000"),
              at2 = load_model(dir + "/checkpoints/step_2000");
  ASSERT_TRUE(same_weights(load_model(dir).nets[0], at3.nets[0]));
  {  // intact and unchanged: nothing to rebuild
    auto run = Run::resume(setup, nullptr);
    EXPECT_TRUE(run->done());
    EXPECT_FALSE(run->final_outdated());
  }
  {  // another lag: final/ becomes the ensemble with step_2000
    auto run = Run::resume(setup, [](Config& k) { k.train.ensemble_lag = 1000; });
    ASSERT_TRUE(run->final_outdated());
    EXPECT_TRUE(run->lag_changed());
    run->rewrite_final();
  }
  LoadedModel e = load_model(dir);
  ASSERT_EQ(e.meta.members, 2);
  EXPECT_TRUE(same_weights(e.nets[0], at3.nets[0]));
  EXPECT_TRUE(same_weights(e.nets[1], at2.nets[0]));
  // final/ without its trainer state (a kill mid-write of an older build, a
  // user's cleanup): the resume comes from step_3000 and rebuilds final/, and
  // the sweep's path (train_run) does the same.
  for (int via_train_run = 0; via_train_run < 2; ++via_train_run) {
    std::filesystem::remove(dir + "/final/trainer.json");
    if (via_train_run) {
      Config k = c;
      k.train.ensemble_lag = 1000;
      ASSERT_TRUE(train_run(k, 5, setup));
    } else {
      auto run = Run::resume(setup, nullptr);
      ASSERT_TRUE(run->final_outdated());
      EXPECT_FALSE(run->lag_changed());
      EXPECT_EQ(run->resumed_from(),
                (std::filesystem::path(dir) / "checkpoints" / "step_3000").string());
      run->rewrite_final();
    }
    ASSERT_TRUE(std::filesystem::exists(dir + "/final/trainer.json"));
    LoadedModel f = load_model(dir);
    ASSERT_EQ(f.meta.members, 2);
    EXPECT_EQ(f.meta.interactions, 3000);
    EXPECT_TRUE(same_weights(f.nets[0], at3.nets[0]));
    EXPECT_TRUE(same_weights(f.nets[1], at2.nets[0]));
    auto again = Run::resume(setup, nullptr);
    EXPECT_FALSE(again->final_outdated()) << "resumed from " << again->resumed_from();
  }
  // The checkpoint the lag picks (step_2000 for 500) is damaged: the next
  // older one joins the final network, not none.
  std::filesystem::resize_file(dir + "/checkpoints/step_2000/weights.pt", 100);
  std::vector<std::string> said;
  setup.say = [&](const std::string& s) { said.push_back(s); };
  {
    auto run = Run::resume(setup, [](Config& k) { k.train.ensemble_lag = 500; });
    ASSERT_TRUE(run->final_outdated());
    run->rewrite_final();
  }
  LoadedModel g = load_model(dir);
  ASSERT_EQ(g.meta.members, 2);
  EXPECT_TRUE(same_weights(g.nets[0], at3.nets[0]));
  EXPECT_TRUE(same_weights(g.nets[1], load_model(dir + "/checkpoints/step_1000").nets[0]));
  ASSERT_GE(said.size(), 2u);
  EXPECT_NE(said[said.size() - 2].find("trying the next older checkpoint"), std::string::npos)
      << said[said.size() - 2];
}

namespace {
// A small homogeneous run of 2000 interactions, trained to the end in
// tmpdir(name), checkpoints at 1000 and 2000, final/ the network alone.
Config finished_run(const std::string& name, RunSetup& setup, bool save_memory = true) {
  Config c = small(Algo::Homogeneous);
  c.train.steps = 2000;
  c.train.checkpoint_every = 1000;
  c.train.select_every = 0;
  c.train.ensemble_lag = 0;
  c.train.save_memory = save_memory;
  setup.dir = tmpdir(name);
  EXPECT_TRUE(train_run(c, 5, setup));
  return c;
}
}  // namespace

TEST(Run, AResumeToFewerStepsOrEpisodesThanTrainedIsRefusedAndACompleteOneReportsItsLength) {
  RunSetup setup;
  const Config c = finished_run("shorter", setup);
  ASSERT_FALSE(HasFailure());
  const std::string config_before = read_file(setup.dir + "/config.toml", 1 << 20, "config");
  const std::string progress_before = read_file(setup.dir + "/progress.csv", 1 << 24, "progress");
  const int64_t episodes = Run::resume(setup, nullptr)->trainer().episodes();
  ASSERT_GT(episodes, 1);
  try {
    Run::resume(setup, [](Config& k) { k.train.steps = 1500; });
    FAIL() << "a resume to 1500 of 2000 trained interactions was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("train.steps 1500 is fewer than the 2000 interactions"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("accepted: 2000 or more"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Run::resume(setup, [&](Config& k) { k.train.episodes = episodes - 1; }), InputError);
  EXPECT_EQ(read_file(setup.dir + "/config.toml", 1 << 20, "config"), config_before);
  EXPECT_EQ(read_file(setup.dir + "/progress.csv", 1 << 24, "progress"), progress_before);
  // The sweep's path reports a complete run as all done, without training.
  int64_t seen = -1;
  ASSERT_TRUE(
      train_run(c, 5, setup, [&](const rodcarry::Run& r) { seen = r.trainer().interactions(); }));
  EXPECT_EQ(seen, 2000);
  // The same length, or more, is accepted.
  EXPECT_TRUE(Run::resume(setup, [](Config& k) { k.train.steps = 2000; })->done());
  EXPECT_FALSE(Run::resume(setup, [&](Config& k) { k.train.episodes = episodes + 1; })->done());
}

TEST(Run, ARefilledMemoryIsReportedOnlyWhenTheRunTrainsOn) {
  RunSetup setup;
  finished_run("refilled", setup, /*save_memory=*/false);
  ASSERT_FALSE(HasFailure());
  std::vector<std::string> said;
  setup.say = [&](const std::string& s) { said.push_back(s); };
  auto refilled = [&] {
    for (const std::string& s : said)
      if (s.find("refilled replay memory") != std::string::npos) return true;
    return false;
  };
  {  // complete, final/ rebuilt for another lag: nothing is trained, nothing goes on differently
    auto run = Run::resume(setup, [](Config& k) { k.train.ensemble_lag = 1000; });
    ASSERT_TRUE(run->final_outdated());
    run->rewrite_final();
  }
  EXPECT_FALSE(refilled());
  auto run = Run::resume(setup, [](Config& k) { k.train.steps = 3000; });
  EXPECT_FALSE(run->done());
  EXPECT_TRUE(refilled());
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
static void expect_exact_resume(bool prioritized) {
  Config c = small(Algo::Heterogeneous);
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
  const std::string dir =
      tmpdir(prioritized ? "exact_prioritized" : "exact");  // the two tests may run at once
  b.save_checkpoint(dir);
  Trainer resumed(c, 5);
  EXPECT_TRUE(resumed.load_checkpoint(dir));
  rows_of(resumed, 300 - 137, split);
  EXPECT_EQ(straight, split);
  ASSERT_GT(straight.size(), 10u);
  for (int l = 0; l < 2; ++l) {
    auto pa = a.learners()[size_t(l)]->online()->parameters(),
         pb = resumed.learners()[size_t(l)]->online()->parameters();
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
  // Heterogeneous: the second robot's network runs on a helper thread; the
  // batches are drawn in the same order, so the run is the same bit for bit.
  auto run = [](int threads) {
    Config c = small(Algo::Heterogeneous);
    c.task.horizon = 80;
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
  EXPECT_EQ(a.first, b.first);
  ASSERT_EQ(a.second.size(), b.second.size());
  for (size_t i = 0; i < a.second.size(); ++i)
    EXPECT_TRUE(torch::equal(a.second[i], b.second[i])) << i;
}

TEST(Trainer, DefaultTrainingStartsArePinned) {
  // The default mix (any starts, 30 % paper, half near the door, no tight
  // share) over a few hundred episodes: a change to how training starts are
  // drawn changes this value. Update it only on purpose, and say why.
  Config c;
  c.train.replay_size = 20000;
  c.train.learning_starts = 1000000;  // no updates: only the starts matter
  c.task.horizon = 20;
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
