// The Training tab's validation lines (ui/readouts.h) against the values
// they claim to show.
#include <gtest/gtest.h>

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
