// The app's learner thread (core/session): commands in, snapshots out, a real
// trainer and a real model, and a clean stop that saves the run. These tests
// also run under ThreadSanitizer (test.sh).
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/learn/model_file.h"
#include "core/learn/session.h"
#include "core/sim/assets.h"
#include "core/sim/presets.h"
#include "tests/scratch.h"

using namespace rodcarry;
namespace fs = std::filesystem;

namespace {
Config small() {
  Config c;
  c.train.num_envs = 4;
  c.train.batch = 32;
  c.train.learning_starts = 200;
  c.train.replay_size = 20000;
  c.train.demo_envs = 1;
  c.train.checkpoint_every = 2000;
  c.train.torch_threads = 1;
  return c;
}
std::string tmpdir(const std::string& name) { return scratch::path("session_" + name); }
// Waits (up to `seconds`) until the predicate holds on a snapshot.
template <class P>
std::shared_ptr<const Snapshot> wait_for(const Session& s, P pred, double seconds = 20) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  auto snap = s.snapshot();
  while (!pred(*snap) && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    snap = s.snapshot();
  }
  return snap;
}
std::string model_dir() { return std::string(RODCARRY_SOURCE_DIR) + "/assets/models/homogeneous"; }
}  // namespace

TEST(Session, WatchesTheLoadedModelAndRunsFromAPlacedStart) {
  Session s(small(), SessionOptions{});
  s.load_model(model_dir());
  s.start();
  auto snap = wait_for(s, [](const Snapshot& x) { return x.live.frames.size() > 3; });
  EXPECT_EQ(snap->activity, Activity::Watching);
  EXPECT_EQ(snap->algo, Algo::Homogeneous);
  ASSERT_GT(snap->live.max_q.size(), 0u);
  EXPECT_EQ(snap->live.action_q.size(),
            snap->live.max_q.size() * 8);  // 2 robots × 4 actions per step
  // An invalid start is refused with the reason; the session keeps going.
  s.command([](PendingCommands& c) { c.run_from = perpendicular_start(4.9, 0, kPi / 2); });
  snap = wait_for(s, [](const Snapshot& x) { return bool(x.error); });
  EXPECT_EQ(snap->error.kind, SessionError::Kind::Input);
  EXPECT_NE(snap->error.message.find("robot"), std::string::npos) << snap->error.message;
  // Case 6 (the centre) as fast as possible: the greedy run ends and stays on screen.
  const auto cases = load_presets(asset_path("presets/cases.toml"), TaskConfig{});
  s.command([&](PendingCommands& c) {
    c.speed = 0;
    c.run_from = cases[5].start;
  });
  snap = wait_for(
      s, [](const Snapshot& x) { return x.activity == Activity::Paused && !x.recorded.empty(); });
  ASSERT_EQ(snap->activity, Activity::Paused);
  const EpisodeRecord& r = *snap->recorded.back();
  EXPECT_NEAR(r.frames.front().rod.x, cases[5].start.x, 1e-6);
  EXPECT_NEAR(r.frames.front().rod.y, cases[5].start.y, 1e-6);
  EXPECT_EQ(r.steps, int(r.max_q.size()));
  EXPECT_EQ(r.frames.size(), r.max_q.size() + 1);
  EXPECT_NE(r.outcome, Outcome::Running);
  EXPECT_NE(snap->status.find("ended in"), std::string::npos) << snap->status;
  s.stop();
}

TEST(Session, TrainsPausesStepsAndSavesTheRunOnStop) {
  const std::string dir = tmpdir("train");
  SessionOptions o;
  o.run_dir = dir;
  Session s(small(), o);
  s.load_model(model_dir());
  s.start();
  s.command([](PendingCommands& c) { c.start_training = Algo::Heterogeneous; });
  auto snap =
      wait_for(s, [](const Snapshot& x) { return x.interactions > 2400 && x.episodes > 0; });
  ASSERT_TRUE(snap->has_trainer);
  EXPECT_EQ(snap->algo, Algo::Heterogeneous);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "config.toml"));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "checkpoints" / "step_2000" / "weights.pt"));
  EXPECT_EQ(snap->history.size(), size_t(snap->episodes));

  s.command([](PendingCommands& c) { c.pause = true; });
  snap = wait_for(s, [](const Snapshot& x) { return x.activity == Activity::Paused; });
  ASSERT_EQ(snap->activity, Activity::Paused);
  const int64_t paused_at = snap->interactions;
  // Two command round trips (each seen in a published snapshot) while
  // paused: the worker has gone round its loop and trained nothing.
  for (double speed : {3.0, 4.0}) {
    s.command([&](PendingCommands& c) { c.speed = speed; });
    snap = wait_for(s, [&](const Snapshot& x) { return x.speed == speed; });
    ASSERT_EQ(snap->speed, speed);
    EXPECT_EQ(snap->interactions, paused_at);
  }
  s.command([](PendingCommands& c) { c.speed = 0; });
  s.command([](PendingCommands& c) { c.single_step = true; });
  snap = wait_for(s, [&](const Snapshot& x) { return x.interactions != paused_at; });
  EXPECT_EQ(snap->interactions, paused_at + 4);  // one vector step of 4 envs
  EXPECT_EQ(snap->activity, Activity::Paused);
  EXPECT_FALSE(snap->steps_per_s.has_value());  // a Step while paused is no rate

  // The learner never waits on the UI: it trains on while the UI holds the
  // command lock.
  s.command([](PendingCommands& c) { c.resume = true; });
  wait_for(s, [](const Snapshot& x) { return x.activity == Activity::Training; });
  const int64_t before = s.snapshot()->interactions;
  bool trained_while_held = false;
  s.command([&](PendingCommands&) {
    // Holding the command lock, wait (with a deadline) for the learner to publish progress.
    trained_while_held = wait_for(s, [&](const Snapshot& x) {
                           return x.interactions > before;
                         })->interactions > before;
  });
  EXPECT_TRUE(trained_while_held);

  // Stopped from a pause, so that where it stands is known: a count read
  // while training is already stale when the stop is taken (the learner
  // steps on meanwhile, by a scheduling-dependent amount).
  s.command([](PendingCommands& c) { c.pause = true; });
  wait_for(s, [](const Snapshot& x) { return x.activity == Activity::Paused; });
  const int64_t asked_at = s.snapshot()->interactions;
  const auto t0 = std::chrono::steady_clock::now();
  s.stop();
  const double stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // A hang guard, not a speed target: this test also runs under
  // ThreadSanitizer on a shared machine.
  EXPECT_LT(stop_s, 30.0);
  snap = s.snapshot();
  // Stop ends the run where it stands: member 1 is brought at most to where
  // the furthest member had run ahead (64 vector steps of 4 envs), plus the few steps
  // taken before the stop was seen; it does not train on to the next
  // checkpoint or the end.
  EXPECT_GE(snap->interactions, asked_at);
  EXPECT_LE(snap->interactions, asked_at + 72 * 4);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "final" / "model.json"));
  // The heterogeneous default's three members (train.members): each one's
  // trainer state, and at the top their ensemble.
  EXPECT_EQ(snap->members, 3);
  for (const char* m : {"member1", "member2", "member3"})
    EXPECT_TRUE(fs::exists(fs::path(dir) / "final" / m / "trainer.json")) << m;
  EXPECT_EQ(load_model(dir).meta.trainings, 3);
  EXPECT_TRUE(
      fs::exists(fs::path(dir) / "checkpoints" / ("step_" + std::to_string(snap->interactions))));
  // progress.csv: a header and one row per episode.
  std::ifstream csv(fs::path(dir) / "progress.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, snap->episodes + 1);
}

// The run's clock counts training only: the seconds progress.csv and the
// episode history record do not count a pause (nor the time to policy).
TEST(Session, APauseIsNotCountedInTheRunsSeconds) {
  const std::string dir = tmpdir("paused_clock");
  SessionOptions o;
  o.run_dir = dir;
  Session s(small(), o);
  s.start();
  s.command([](PendingCommands& c) { c.start_training = Algo::Homogeneous; });
  auto snap = wait_for(
      s, [](const Snapshot& x) { return x.episodes > 0; }, 60);
  ASSERT_GT(snap->episodes, 0);
  // Paused right after an episode ends, so little is counted before the pause.
  const size_t n0 = snap->history.size();
  snap = wait_for(
      s, [&](const Snapshot& x) { return x.history.size() > n0; }, 60);
  s.command([](PendingCommands& c) { c.pause = true; });
  const auto seen0 = std::chrono::steady_clock::now();
  snap = wait_for(s, [](const Snapshot& x) { return x.activity == Activity::Paused; });
  ASSERT_EQ(snap->activity, Activity::Paused);
  // Every episode ended before the pause is in this snapshot.
  const size_t n1 = snap->history.size();
  const double e0 = snap->history.back().seconds;
  // The pause's length is the input here, not a wait for the worker.
  std::this_thread::sleep_until(seen0 + std::chrono::milliseconds(1500));
  s.command([](PendingCommands& c) { c.resume = true; });
  snap = wait_for(
      s, [&](const Snapshot& x) { return x.history.size() > n1; }, 60);
  const double real =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - seen0).count();
  ASSERT_GT(snap->history.size(), n1);
  const double counted = snap->history[n1].seconds - e0;
  EXPECT_GE(counted, 0);
  // At least 1.5 s of the real time between the two episodes was the pause.
  EXPECT_LT(counted, real - 1.0) << "counted " << counted << " s of " << real << " s";
  s.stop();
  // progress.csv's last wall_time is the history's.
  std::ifstream csv(fs::path(dir) / "progress.csv");
  std::string line, last;
  while (std::getline(csv, line)) last = line;
  const double wall = std::stod(last.substr(last.rfind(',') + 1));
  EXPECT_NEAR(wall, s.snapshot()->history.back().seconds, 2e-3);
}

namespace {
// The nice value of each of this process's threads (/proc/self/task/*/stat,
// field 19).
std::vector<int> thread_nice_values() {
  std::vector<int> out;
  for (const auto& e : fs::directory_iterator("/proc/self/task")) {
    std::ifstream f(e.path() / "stat");
    std::string line;
    if (!std::getline(f, line)) continue;  // a thread that has ended
    std::istringstream rest(line.substr(line.rfind(')') + 2));
    std::string field;
    for (int k = 3; k < 19 && rest >> field; ++k) {
    }
    int nice = 0;
    if (rest >> nice) out.push_back(nice);
  }
  return out;
}
}  // namespace

// The app's learner threads run at a higher nice value than its UI thread,
// so a frame gets a core when it asks for one: the session's thread and the
// second member's, which it starts, both have it; the calling thread keeps
// its own.
TEST(Session, ItsLearnerThreadsRunAtTheNiceValueAsked) {
  const int base = getpriority(PRIO_PROCESS, 0);
  ASSERT_LE(base, 14);
  SessionOptions o;
  o.run_dir = tmpdir("nice");
  o.learner_nice = 5;
  Session s(small(), o);  // two homogeneous members: two learner threads
  s.load_model(model_dir());
  s.start();
  s.command([](PendingCommands& c) { c.start_training = Algo::Homogeneous; });
  auto snap = wait_for(s, [](const Snapshot& x) { return x.interactions > 400; });
  ASSERT_TRUE(snap->has_trainer);
  const auto nice = thread_nice_values();
  EXPECT_GE(std::count(nice.begin(), nice.end(), base + 5), 2);
  EXPECT_EQ(getpriority(PRIO_PROCESS, 0), base) << "the caller's own";
  s.stop();
}

// A placed run finished while training is paused stays on screen; a Step
// then trains, into a record of its own (it had appended training's frames
// to the finished run's, with its name and marks).
TEST(Session, AStepAfterAPlacedRunTrainsIntoARecordOfItsOwn) {
  SessionOptions o;
  o.run_dir = tmpdir("step_after_run");
  Session s(small(), o);
  s.load_model(model_dir());
  s.start();
  s.command([](PendingCommands& c) {
    c.start_training = Algo::Homogeneous;
    c.speed = 0;
  });
  auto snap = wait_for(s, [](const Snapshot& x) { return x.interactions > 400; });
  ASSERT_GT(snap->interactions, 400);
  s.command([](PendingCommands& c) { c.pause = true; });
  ASSERT_EQ(wait_for(s, [](const Snapshot& x) { return x.activity == Activity::Paused; })->activity,
            Activity::Paused);
  s.command([](PendingCommands& c) {
    c.run_from = perpendicular_start(0, -2, 0.2);
    c.run_from_name = "case x";
  });
  snap = wait_for(s, [](const Snapshot& x) {
    return x.activity == Activity::Paused && x.live.outcome != Outcome::Running &&
           x.live.start == "case x";
  });
  ASSERT_EQ(snap->live.start, "case x") << snap->status;
  const size_t run_frames = snap->live.frames.size();
  const int64_t at = snap->interactions;
  s.command([](PendingCommands& c) { c.single_step = true; });
  snap = wait_for(s, [&](const Snapshot& x) { return x.interactions != at; });
  ASSERT_GT(snap->interactions, at);
  EXPECT_EQ(snap->live.outcome, Outcome::Running);
  EXPECT_TRUE(snap->live.start.empty()) << snap->live.start;
  EXPECT_LT(snap->live.frames.size(), run_frames);
  EXPECT_LE(snap->live.frames.size(), 2u) << "training's first step: its start and one frame";
  s.stop();
  fs::remove_all(o.run_dir);
}

TEST(Session, BadCommandsLeaveItRunning) {
  Session s(small(), SessionOptions{});
  s.start();  // no model
  auto snap = wait_for(s, [](const Snapshot& x) { return x.version > 0; });
  EXPECT_EQ(snap->activity, Activity::Idle);
  s.command([](PendingCommands& c) { c.run_from = perpendicular_start(0, 0, 0); });
  snap = wait_for(s, [](const Snapshot& x) { return bool(x.error); });
  EXPECT_NE(snap->error.message.find("no policy"), std::string::npos) << snap->error.message;
  s.command([](PendingCommands& c) { c.load_model = "/nonexistent/model"; });
  snap = wait_for(s, [](const Snapshot& x) {
    return x.error.message.find("nonexistent") != std::string::npos;
  });
  EXPECT_EQ(snap->error.kind, SessionError::Kind::Input) << snap->error.message;
  EXPECT_FALSE(snap->has_policy);
  s.stop();
}

TEST(Session, AHandPullsARobotAgainstThePolicyTheEpisodeGoesOnAndTheStepsAreMarked) {
  Session s(small(), SessionOptions{});
  s.load_model(model_dir());
  s.start();
  const auto cases = load_presets(asset_path("presets/cases.toml"), TaskConfig{});
  s.command([&](PendingCommands& c) {
    c.speed = 1;                  // real time: about 20 steps a second
    c.run_from = cases[5].start;  // the centre
  });
  auto snap = wait_for(s, [](const Snapshot& x) { return x.live.frames.size() > 5; });
  const Pose2 before = snap->live.frames.back().robots[0];
  // Pull robot 1 by its centre towards a point 3 m north of it, for about 40 steps.
  Push p;
  p.part = 0;
  p.anchor = {0, 0};
  p.target = {before.x, before.y + 3.0};
  // Held for 40 steps (the UI sends the pull every frame while the mouse is down).
  const size_t pulled_from = snap->live.frames.size();
  snap = wait_for(
      s,
      [&](const Snapshot& x) {
        s.command([&](PendingCommands& c) { c.push = p; });
        return x.live.frames.size() >= pulled_from + 40;
      },
      60);
  ASSERT_GE(snap->live.frames.size(), pulled_from + 40);
  const Pose2 pulled = snap->live.frames.back().robots[0];
  s.command([](PendingCommands& c) {
    c.release = true;
    c.speed = 0;  // the rest as fast as it goes
  });
  EXPECT_GT(pulled.y, before.y + 1.0)
      << "the hand moved robot 1 north, against the policy heading for the door";
  // The episode goes on after the hand lets go, and the pulled steps are marked.
  snap = wait_for(
      s, [](const Snapshot& x) { return !x.recorded.empty(); }, 120);
  ASSERT_FALSE(snap->recorded.empty());
  const EpisodeRecord& r = *snap->recorded.back();
  int marked = 0;
  for (auto m : r.perturbed) marked += m;
  EXPECT_GE(marked, 20);
  EXPECT_LT(marked, r.steps) << "steps after the release are not marked";
  EXPECT_EQ(r.perturbed.size(), size_t(r.steps));
  EXPECT_FALSE(r.tape.pushes.empty());
  EXPECT_NE(r.source.find("from the placed start"), std::string::npos)
      << r.source;  // as the replay list names it
  s.stop();
}

TEST(Session, BranchingAReplayedStepRestoresItsExactState) {
  Session s(small(), SessionOptions{});
  s.load_model(model_dir());
  s.start();
  const auto cases = load_presets(asset_path("presets/cases.toml"), TaskConfig{});
  s.command([&](PendingCommands& c) {
    c.speed = 0;
    c.run_from = cases[2].start;
  });
  auto snap = wait_for(
      s, [](const Snapshot& x) { return x.activity == Activity::Paused && !x.recorded.empty(); });
  const auto original = snap->recorded.back();
  ASSERT_GT(original->steps, 60);
  s.command([&](PendingCommands& c) {
    c.branch = BranchRequest{original->id, 50, std::nullopt, nullptr};
  });
  snap =
      wait_for(s, [&](const Snapshot& x) { return x.recorded.back()->branch_of == original->id; });
  const auto branch = snap->recorded.back();
  EXPECT_EQ(branch->branch_step, 50);
  // The status says what ended: the branch, not a placed start.
  EXPECT_EQ(snap->status.rfind(
                "the branch of #" + std::to_string(original->id) + " at step 50 ended in ", 0),
            0u)
      << snap->status;
  // The same greedy policy from the exact state of step 50: the same continuation.
  ASSERT_EQ(branch->frames.size(), original->frames.size());
  for (size_t k = 0; k < branch->frames.size(); ++k) {
    ASSERT_EQ(branch->frames[k].robots[0].x, original->frames[k].robots[0].x) << "step " << k;
    ASSERT_EQ(branch->frames[k].rod.theta, original->frames[k].rod.theta) << "step " << k;
  }
  EXPECT_EQ(branch->outcome, original->outcome);
  s.stop();
}

TEST(Session, ACentralizedModelDrivenByHandTakesThePersonsHalfAndABranchKeepsTheMarks) {
  // The centralized network chooses a joint action; a person at the wheel of
  // robot 2 replaces its half for robot 2, robot 1 keeps the network's half.
  Session s(small(), SessionOptions{});
  s.load_model(shipped_model(Algo::Centralized));
  s.start();
  s.command([](PendingCommands& c) {
    c.wheel = 1;
    c.run_from = perpendicular_start(0, 1, 0);
  });
  auto snap =
      wait_for(s, [](const Snapshot& x) { return x.wheel == 1 && x.activity == Activity::Paused; });
  ASSERT_EQ(snap->live.frames.size(), 1u);  // a placed run with the wheel taken waits at its start
  WheelInput back_left;
  back_left.backward = back_left.left = true;
  for (int k = 0; k < 6; ++k) {
    s.command([&](PendingCommands& c) {
      c.single_step = true;
      c.wheel_step = back_left;
    });
    snap = wait_for(s, [&](const Snapshot& x) { return int(x.live.frames.size()) == k + 2; });
    ASSERT_EQ(int(snap->live.frames.size()), k + 2);
    EXPECT_EQ(snap->last_actions[1], kBackwardLeft);
    const std::vector<float>& q = snap->live.action_q;  // 16 joint values a step
    ASSERT_EQ(q.size(), size_t(k + 1) * 16);
    const int joint = int(std::max_element(q.end() - 16, q.end()) - (q.end() - 16));
    EXPECT_EQ(snap->last_actions[0], joint / kActions);  // robot 1: the network's half
  }
  // A step with nothing held hands robot 2 back to the network ("no key: policy").
  s.command([](PendingCommands& c) { c.single_step = true; });
  snap = wait_for(s, [](const Snapshot& x) { return x.live.frames.size() == 8; });
  ASSERT_EQ(snap->live.driven.size(), 7u);
  EXPECT_EQ(snap->live.driven, (std::vector<uint8_t>{2, 2, 2, 2, 2, 2, 0}));
  // Run it to its end with the policy, then branch at step 4: the branch
  // carries the first 4 steps' marks and drives on with the policy alone.
  s.command([](PendingCommands& c) {
    c.wheel = -1;
    c.speed = 0;
    c.resume = true;
  });
  snap = wait_for(
      s, [](const Snapshot& x) { return !x.recorded.empty(); }, 60);
  ASSERT_FALSE(snap->recorded.empty());
  const auto rec = snap->recorded.back();
  EXPECT_NE(rec->source.find("robot 2 driven by hand"), std::string::npos) << rec->source;
  EXPECT_EQ(std::count(rec->driven.begin(), rec->driven.end(), uint8_t(2)), 6);
  s.command([&](PendingCommands& c) {
    c.branch = BranchRequest{rec->id, 4, std::nullopt, nullptr};
  });
  snap = wait_for(
      s,
      [&](const Snapshot& x) {
        return x.recorded.size() >= 2 && x.recorded.back()->branch_of == rec->id;
      },
      60);
  ASSERT_GE(snap->recorded.size(), 2u);
  const auto branch = snap->recorded.back();
  ASSERT_EQ(branch->branch_of, rec->id);
  ASSERT_GE(branch->driven.size(), 5u);
  EXPECT_EQ(std::vector<uint8_t>(branch->driven.begin(), branch->driven.begin() + 5),
            (std::vector<uint8_t>{2, 2, 2, 2, 0}));
  EXPECT_NE(branch->source.find("robot 2 driven by hand"), std::string::npos) << branch->source;
  for (size_t t = 0; t < 4; ++t) EXPECT_EQ(branch->tape.actions[t], rec->tape.actions[t]);
}
