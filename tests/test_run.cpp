#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/learn/members.h"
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

TEST(Run, AnEnsembleRunsFinalHoldsBothNetworksOfEachSnapshotAndResumesFromThem) {
  Config c = small(Algo::Homogeneous);
  c.train.ensemble = 2;
  c.train.steps = 2000;
  c.train.checkpoint_every = 1000;
  c.train.select_every = 0;
  c.train.save_memory = false;
  c.train.ensemble_lag = 1000;
  const std::string dir = tmpdir("ensemble_lag");
  RunSetup setup;
  setup.dir = dir;
  ASSERT_TRUE(train_run(c, 3, setup));
  LoadedModel fin = load_model(dir), at1 = load_model(dir + "/checkpoints/step_1000"),
              at2 = load_model(dir + "/checkpoints/step_2000");
  EXPECT_EQ(at2.meta.members, 2);  // a checkpoint: the two networks
  ASSERT_EQ(fin.meta.members, 4);  // final/: them and the two of 1000 interactions before
  ASSERT_EQ(fin.nets.size(), 4u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_TRUE(same_weights(fin.nets[k], at2.nets[k])) << k;
    EXPECT_TRUE(same_weights(fin.nets[2 + k], at1.nets[k])) << k;
  }
  // A resume from that final/ takes up its first two networks, the final ones.
  Trainer t(c, 3);
  t.load_checkpoint(dir + "/final");
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_TRUE(same_weights(t.learners()[k]->model(), fin.nets[k])) << k;
    EXPECT_FALSE(same_weights(t.learners()[k]->model(), fin.nets[2 + k])) << k;
  }
  c.train.steps = 3000;
  ASSERT_TRUE(train_run(c, 3, setup));
  LoadedModel fin2 = load_model(dir);
  ASSERT_EQ(fin2.meta.members, 4);
  EXPECT_EQ(fin2.meta.interactions, 3000);
  for (size_t k = 0; k < 2; ++k) EXPECT_TRUE(same_weights(fin2.nets[2 + k], at2.nets[k])) << k;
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

// Two runs that trained the same: progress.csv's rows (but their wall
// times) and every network of their models equal.
void expect_same_training(const std::string& dir, const std::string& reference) {
  EXPECT_EQ(progress_rows(dir), progress_rows(reference));
  LoadedModel a = load_model(reference), b = load_model(dir);
  ASSERT_EQ(a.nets.size(), b.nets.size());
  for (size_t i = 0; i < a.nets.size(); ++i) EXPECT_TRUE(same_weights(a.nets[i], b.nets[i])) << i;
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
  // train.members and train.update_every left unset: a heterogeneous run
  // trains 3 members, each network updating every 32 interactions
  // (train.heterogeneous_update_every; train.update_every resolves to 16),
  // and its config.toml says so, so that it reads the same under a later
  // default.
  Config c = small(Algo::Heterogeneous);
  c.train.members = kLearnersOwn;
  c.train.steps = 2000;
  c.train.select_every = 0;
  RunSetup setup;
  setup.dir = tmpdir("own_members");
  auto run = Run::create(c, 5, setup);
  EXPECT_EQ(run->members(), 3);
  const Config recorded = load_run_config(setup.dir + "/config.toml");
  EXPECT_EQ(recorded.train.members, 3);
  EXPECT_EQ(recorded.train.update_every, 16);
  EXPECT_EQ(update_period(recorded.train), 32);
  EXPECT_EQ(nlohmann::json::parse(read_text(setup.dir + "/run.json")).at("members").get<int>(), 3);
  // Member 1 updates as a one-member trainer of the same seed updating every
  // 32 interactions does, and less often than one updating every 16.
  while (run->trainer().interactions() < 1200) run->step();
  const int64_t n = run->trainer().interactions(), updates = run->trainer().times().updates;
  const auto updates_every = [&](int u) {
    Config one = c;
    one.train.members = 1;
    one.train.heterogeneous_update_every = u;
    Trainer t(one, 5);
    while (t.interactions() < n) t.step();
    return t.times().updates;
  };
  EXPECT_GT(updates, 0);
  EXPECT_EQ(updates, updates_every(32));
  EXPECT_LT(updates, updates_every(16));
  run->finish(true);
  run.reset();
  // A resume with the keys unset changes nothing, and leaves config.toml as it was.
  const std::string file = read_text(setup.dir + "/config.toml");
  auto again = Run::resume(setup, [](Config& k) {
    k.train.members = kLearnersOwn;
    k.train.update_every = kLearnersOwn;
  });
  EXPECT_EQ(again->members(), 3);
  EXPECT_GE(again->trainer().interactions(), n);  // where the members met at the stop
  EXPECT_EQ(again->trainer().interactions(), load_model(setup.dir).meta.interactions);
  EXPECT_EQ(again->member(0).config().train.update_every, 16);
  EXPECT_EQ(update_period(again->member(0).config().train), 32);
  EXPECT_EQ(read_text(setup.dir + "/config.toml"), file);
  again.reset();
  // A heterogeneous run recorded under another profile (2 members, each
  // network every 48) resumes with its own values.
  Config before = c;
  before.train.members = 2;
  before.train.heterogeneous_update_every = 48;
  RunSetup old;
  old.dir = tmpdir("own_members_before");
  auto first = Run::create(before, 5, old);
  while (first->trainer().interactions() < 400) first->step();
  first->finish(true);
  first.reset();
  auto resumed = Run::resume(old, nullptr);
  EXPECT_EQ(resumed->members(), 2);
  EXPECT_EQ(update_period(resumed->member(0).config().train), 48);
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
  expect_same_training(split.dir, straight.dir);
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

// The app copies a training run's networks once a second (its value map,
// its probes): the copy stops the other members at their next vector step
// (Members::interrupt_chunks), and a run copied after every step trains the same rows
// and networks as one never copied.
TEST(Run, CopiesOfTheNetworksWhileTwoMembersTrainChangeNothingTheyTrain) {
  Config c = two_members();
  RunSetup straight;
  straight.dir = tmpdir("members_uncopied");
  ASSERT_TRUE(train_run(c, 6, straight));
  RunSetup copied;
  copied.dir = tmpdir("members_copied");
  {
    auto run = Run::create(c, 6, copied);
    int copies = 0;
    while (run->advance()) {
      const LoadedModel m = run->model_copy();
      ASSERT_EQ(m.meta.trainings, 2);
      ++copies;
    }
    EXPECT_GE(copies, 400);
  }
  expect_same_training(copied.dir, straight.dir);
}

// interrupt_chunks() ends a member's chunk at its next vector step, where
// quiesce() waits for the chunk's end: a chunk given 1000 interactions
// beyond member 0 stops far short of them (the run is 2000 long), and the
// next step() goes on.
TEST(Run, InterruptedChunksStopAtTheirNextVectorStep) {
  Config c = two_members();
  std::vector<std::unique_ptr<Trainer>> trainers;
  trainers.push_back(std::make_unique<Trainer>(c, 8));
  trainers.push_back(std::make_unique<Trainer>(c, 9));
  Members members(std::move(trainers), 1);
  members.step(1000000, 1000);  // member 1's chunk: to 1000 beyond member 0's 0
  members.interrupt_chunks();
  const int64_t stopped = members[1].interactions();
  EXPECT_LT(stopped, 1000 / 4) << "it ran (nearly) to its target";
  members.step(1000000, 1000);
  members.quiesce();
  // (Its target: member 0's count when it began, one vector step, + 1000.)
  EXPECT_EQ(members[1].interactions(), c.train.num_envs + 1000) << "the next chunk ran out";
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
