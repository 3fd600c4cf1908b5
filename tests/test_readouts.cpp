// The Training tab's validation lines and the Observe tab's cells
// (ui/readouts.h) against the values they claim to show.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "core/learn/session.h"
#include "core/sim/env.h"
#include "ui/app.h"
#include "ui/readouts.h"

using namespace rodcarry;

TEST(Readouts, ValidationLineSaysOffFirstOrTheLastVerdict) {
  Snapshot s;
  s.select_every = 0;
  EXPECT_EQ(ui::validation_line(s), "validation off (train.select_every = 0)");
  EXPECT_TRUE(ui::time_to_policy_lines(s).empty());
  s.select_every = 250000;
  s.members = 2;
  EXPECT_EQ(ui::validation_line(s), "validation: first at 0.25 M interactions per member");
  s.validation = 0.915;
  s.validated_at = 1000000;
  EXPECT_EQ(ui::validation_line(s), "validation 0.915 at 1.00 M per member (every 0.25 M)");
  s.members = 1;
  EXPECT_EQ(ui::validation_line(s), "validation 0.915 at 1.00 M (every 0.25 M)");
}

TEST(Readouts, TimeToPolicyLinesShowEachLevelReachedAndTheRestNotYet) {
  Snapshot s;
  s.select_every = 250000;
  s.members = 2;
  auto lines = ui::time_to_policy_lines(s);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "reached 0.90: not yet");
  EXPECT_EQ(lines[1], "reached 0.95: not yet");
  s.time_to_policy = {{0.90, 1500000, 45, 0.92}, {0.95, 3000000, 192, 0.955}};
  lines = ui::time_to_policy_lines(s);
  EXPECT_EQ(lines[0], "reached 0.90: 1.50 M interactions in all, 45 s");
  EXPECT_EQ(lines[1], "reached 0.95: 3.00 M interactions in all, 3.2 min");
  s.members = 1;
  s.time_to_policy.resize(1);
  lines = ui::time_to_policy_lines(s);
  EXPECT_EQ(lines[0], "reached 0.90: 1.50 M interactions, 45 s");
  EXPECT_EQ(lines[1], "reached 0.95: not yet");
}

TEST(Readouts, TheSpeedMenuOffersSlowMotionAndNamesEachSpeed) {
  const auto& speeds = ui::app_speeds();
  ASSERT_GE(speeds.size(), 3u);
  EXPECT_EQ(speeds[0], 0.25);
  EXPECT_EQ(speeds[1], 0.5);
  EXPECT_EQ(ui::speed_label(0.25), "×¼ (slow motion)");
  EXPECT_EQ(ui::speed_label(0.5), "×½ (slow motion)");
  EXPECT_EQ(ui::speed_label(1), "×1 real time");
  EXPECT_EQ(ui::speed_label(20), "×20 real time");
  EXPECT_EQ(ui::speed_label(0), "as fast as possible");
}

// The Observe tab reads what the policy read: at a step of a watched
// episode, each robot's 18 inputs are the simulation's observation of the
// state at that step (the episode's tape replayed to it), and the cells show
// them in metres and degrees.
TEST(Readouts, TheObserveTabShowsEachRobotsObservationOfTheStepOnScreen) {
  Config config;
  Session session(config, SessionOptions{});
  session.load_model(std::string(RODCARRY_SOURCE_DIR) + "/assets/models/homogeneous");
  session.start();
  session.command([](PendingCommands& p) { p.speed = 0; });
  std::shared_ptr<const EpisodeRecord> ep;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!ep && std::chrono::steady_clock::now() < end) {
    const auto s = session.snapshot();
    for (const auto& r : s->recorded)
      if (r->frames.size() > 40) ep = r;
    if (!ep) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  session.stop();
  ASSERT_NE(ep, nullptr);
  for (const int k : {0, 17, 40}) {
    EnvTape head = ep->tape;
    head.actions.resize(size_t(k));
    Env env(config.task);
    env.restore(head);
    for (int r = 0; r < 2; ++r) {
      const auto seen = ui::seen_at(*ep, k, r);
      ASSERT_TRUE(seen.has_value());
      const Obs truth = observation(env.state(), r);
      for (int i = 0; i < kObsSize; ++i)
        EXPECT_NEAR((*seen)[size_t(i)], truth[size_t(i)], 1e-5) << "step " << k << " input " << i;
    }
  }
  // The final frame, which no action follows, shows the last observation.
  const int last = int(ep->frames.size()) - 1;
  EXPECT_EQ(*ui::seen_at(*ep, last, 0), *ui::seen_at(*ep, last - 1, 0));
  const float six[6] = {1.234f, -0.004f, float(kPi / 4), 0.5f, -1.5f, float(-kPi / 3)};
  const std::array<std::string, 6> want = {"1.23", "0.00", "45", "0.50", "-1.50", "-60"};
  EXPECT_EQ(ui::observation_cells(six), want);
}
