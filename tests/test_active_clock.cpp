// The clock a training's seconds are counted on (core/sim/active_clock.h),
// on hand-set time sources: it stands still while held and while the process
// is stopped, and goes on from a resumed count. The real stop watch
// (SIGSTOP / SIGCONT of a `rodcarry train`) is in tests/fault_test.sh.
#include <gtest/gtest.h>

#include "core/sim/active_clock.h"

using namespace rodcarry;

namespace {
struct Sources {
  double now = 100, stopped = 0;  // seconds on a steady clock; the process's stopped seconds
};
}  // namespace

TEST(ActiveClock, CountsFromZeroAndStandsStillWhileHeld) {
  Sources t;
  ActiveClock c([&] { return t.now; }, [&] { return t.stopped; });
  EXPECT_DOUBLE_EQ(c.seconds(), 0);
  t.now += 5;
  EXPECT_DOUBLE_EQ(c.seconds(), 5);
  c.hold(true);
  EXPECT_TRUE(c.held());
  t.now += 60;
  EXPECT_DOUBLE_EQ(c.seconds(), 5);
  c.hold(true);  // idempotent: a second hold does not restart the count
  t.now += 1;
  c.hold(false);
  EXPECT_FALSE(c.held());
  EXPECT_DOUBLE_EQ(c.seconds(), 5);
  t.now += 2;
  EXPECT_DOUBLE_EQ(c.seconds(), 7);
  c.hold(false);  // idempotent
  t.now += 1;
  EXPECT_DOUBLE_EQ(c.seconds(), 8);
}

TEST(ActiveClock, TheProcessesStoppedSecondsAreNotCounted) {
  Sources t;
  ActiveClock c([&] { return t.now; }, [&] { return t.stopped; });
  t.now += 10;
  t.stopped += 4;  // 4 of those 10 s the process was stopped
  EXPECT_DOUBLE_EQ(c.seconds(), 6);
  // A stop while held is neither counted nor taken off twice.
  c.hold(true);
  t.now += 30;
  t.stopped += 20;
  EXPECT_DOUBLE_EQ(c.seconds(), 6);
  c.hold(false);
  t.now += 3;
  EXPECT_DOUBLE_EQ(c.seconds(), 9);
  // A stop measured a little longer than the time since the count last
  // started never runs the count back.
  t.now += 0.01;
  t.stopped += 0.02;
  EXPECT_GE(c.seconds(), 9);
}

TEST(ActiveClock, SetGoesOnFromAResumedCountHeldOrNot) {
  Sources t;
  ActiveClock c([&] { return t.now; }, [&] { return t.stopped; });
  t.now += 3;
  c.set(120.5);  // a checkpoint's wall_time
  EXPECT_DOUBLE_EQ(c.seconds(), 120.5);
  t.now += 2;
  EXPECT_DOUBLE_EQ(c.seconds(), 122.5);
  c.hold(true);
  c.set(50);
  t.now += 9;
  EXPECT_DOUBLE_EQ(c.seconds(), 50);
  c.hold(false);
  t.now += 1;
  EXPECT_DOUBLE_EQ(c.seconds(), 51);
}
