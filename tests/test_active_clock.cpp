// The clock a training's seconds are counted on (core/sim/active_clock.h),
// on hand-set time sources: it stands still while held and while the process
// is stopped, and goes on from a resumed count. The real stop watch
// (SIGSTOP / SIGCONT of a `rodcarry train`) is in tests/fault_test.sh.
#include <gtest/gtest.h>

#include <cmath>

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

// The stop watch's beats (every 10 ms; `late`: seconds later than planned).
TEST(StopBeats, ALateBeatAndAContinueMakeOneStopWhicheverComesFirst) {
  {  // the late beat first, the continue's mark at the next beat
    StopBeats b;
    EXPECT_EQ(b.beat(0.001, 10.00, false), 0);
    EXPECT_EQ(b.beat(5.0, 15.01, false), 0);
    EXPECT_DOUBLE_EQ(b.beat(0.002, 15.02, true), 5.0);
    EXPECT_EQ(b.beat(0.001, 15.03, false), 0);  // counted once
    EXPECT_EQ(b.beat(0.001, 15.04, true), 0);   // a second continue adds nothing
  }
  {  // the mark seen at the late beat itself
    StopBeats b;
    EXPECT_DOUBLE_EQ(b.beat(2.5, 12.5, true), 2.5);
  }
  {  // the mark seen a beat before the late one (the stop came between a beat's clock read and
     // its look at the mark)
    StopBeats b;
    EXPECT_EQ(b.beat(0.001, 10.00, true), 0);
    EXPECT_DOUBLE_EQ(b.beat(3.0, 13.01, false), 3.0);
  }
}

TEST(StopBeats, ABusyMachineOrAContinueAloneIsNoStop) {
  StopBeats b;
  // Beats late because the machine was busy, with no continue: nothing.
  EXPECT_EQ(b.beat(0.2, 10.0, false), 0);
  EXPECT_EQ(b.beat(0.1, 10.2, false), 0);
  // A continue more than a second later does not take them for a stop.
  EXPECT_EQ(b.beat(0.001, 11.5, true), 0);
  // Nor is a beat late after that continue's next beat.
  EXPECT_EQ(b.beat(0.001, 11.51, false), 0);
  EXPECT_EQ(b.beat(0.5, 12.02, false), 0);
  EXPECT_EQ(b.beat(0.001, 12.03, false), 0);
  // Beats a little late (under 30 ms) are never a stop.
  EXPECT_EQ(b.beat(0.02, 20.0, true), 0);
  EXPECT_EQ(b.beat(0.02, 20.03, false), 0);
}

TEST(StopBeats, ALaterSmallerLateBeatDoesNotReplaceTheStopBeforeItsMark) {
  StopBeats b;
  EXPECT_EQ(b.beat(5.0, 15.0, false), 0);
  EXPECT_EQ(b.beat(0.04, 15.05, false), 0);  // the machine busy just after the continue
  EXPECT_DOUBLE_EQ(b.beat(0.001, 15.06, true), 5.0);
}

TEST(RunRate, ItsRateAndEtaCountOnlyTheSecondsTheProcessRan) {
  Sources t;
  const RunRate rate([&] { return t.now; }, [&] { return t.stopped; });
  EXPECT_DOUBLE_EQ(rate.per_second(100), 0);  // no second has run yet
  EXPECT_TRUE(std::isnan(rate.eta(0, 1)));
  t.now += 10;
  EXPECT_DOUBLE_EQ(rate.per_second(100), 10);
  EXPECT_DOUBLE_EQ(rate.eta(0.25, 0.75), 30);  // a quarter in 10 s: 30 s for the rest
  // Stopped for 30 s, then 10 s more running at the same pace.
  t.now += 30;
  t.stopped += 30;
  t.now += 10;
  EXPECT_DOUBLE_EQ(rate.seconds(), 20);
  EXPECT_DOUBLE_EQ(rate.per_second(200), 10);
  EXPECT_DOUBLE_EQ(rate.eta(0.5, 0.5), 20);
  // Too little done to judge by.
  EXPECT_TRUE(std::isnan(rate.eta(0.01, 0.99, 0.02)));
  EXPECT_DOUBLE_EQ(rate.eta(0.04, 0.96, 0.02), 480);
}
