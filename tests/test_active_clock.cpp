// The clock a training's seconds are counted on (core/sim/active_clock.h),
// on hand-set time sources: it stands still while held and while the process
// is stopped, and goes on from a resumed count. The real stop watch is
// tested on a child process here (stopped and continued) and on a `rodcarry
// train` in tests/fault_test.sh.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "core/sim/active_clock.h"
#include "tests/scratch.h"
#include "tests/wait_until.h"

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

TEST(StopBeats, AReadingTakesOffAGapTheWatchHasNotDecidedOnYet) {
  // Between beats (10 ms apart) nothing is taken off.
  EXPECT_DOUBLE_EQ(stopped_at_reading(4.0, 0.0, 0.012), 4.0);
  // The process has continued after 5 s stopped and the watch has not beaten
  // yet: all but 30 ms of the gap is taken off already...
  const double before = stopped_at_reading(4.0, 0.0, 5.0);
  EXPECT_NEAR(before, 4.0 + 5.0, 0.031);
  // ...and the beat that holds the late beat (5 s less its 10 ms), or counts
  // it, changes the reading by under 30 ms.
  EXPECT_NEAR(stopped_at_reading(4.0, 4.99, 0.0), before, 0.03);
  EXPECT_NEAR(stopped_at_reading(8.99, 0.0, 0.0), before, 0.03);
  // A late beat no continue paired is given back.
  EXPECT_DOUBLE_EQ(stopped_at_reading(4.0, 0.0, 0.0), 4.0);
  StopBeats b;
  EXPECT_EQ(b.beat(5.0, 15.0, false), 0);
  EXPECT_DOUBLE_EQ(b.held(15.0), 5.0);
  EXPECT_DOUBLE_EQ(b.held(15.5), 5.0);
  EXPECT_EQ(b.held(16.0), 0);  // a second on: no stop
  EXPECT_EQ(b.beat(0.001, 15.01, true), 5.0);
  EXPECT_EQ(b.held(15.01), 0);  // counted, no longer held
}

namespace {
constexpr int kStops = 3;
constexpr double kStopSeconds = 2.0;
constexpr int kReportFd = 3;  // the child's end of the pipe its reports go to, one byte each

// The child of the test below: its main thread reads the clock over and over,
// as a console line's thread does at each wake, from the watch's first beat
// (then it reports 'r') until the file `done` exists; each time the watch has
// counted one more stop it reports the count ('1', '2', ...). Exit status
// 0; 3 if a step between two readings was over 1.5 s (a stop read as time
// run); 4 if under 5 s of the 6 s of stops were counted; 5 if the watch never
// beat; 6 if the count is not the wall time less the stops, to 0.5 s (a
// clock that stood still, or took off too much).
[[noreturn]] void read_clock_until(const std::string& dir) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // not left stopped if the test is killed
  using clock_type = std::chrono::steady_clock;
  ActiveClock clock;
  if (!test_util::wait_until(stop_watch_running, 30)) std::_Exit(5);
  auto report = [](char c) {
    while (::write(kReportFd, &c, 1) < 0 && errno == EINTR) {
    }
  };
  const double count0 = clock.seconds();
  const auto ready = clock_type::now();
  report('r');
  const std::string done = dir + "/done";
  double largest = 0, last = count0;
  int counted = 0;  // stops the watch has counted
  const auto deadline = ready + std::chrono::seconds(120);
  while (!std::filesystem::exists(done) && clock_type::now() < deadline) {
    std::this_thread::yield();  // running when stopped, so it reads first as the process continues
    const double s = clock.seconds();
    largest = std::max(largest, s - last);
    last = s;
    if (const int n = int(process_stopped_seconds() / (0.75 * kStopSeconds)); n > counted)
      report(char('0' + (counted = n)));
  }
  const double ran = clock.seconds() - count0,
               wall = std::chrono::duration<double>(clock_type::now() - ready).count();
  if (process_stopped_seconds() < 5.0) std::_Exit(4);
  if (largest > 1.5) std::_Exit(3);
  if (std::abs(ran - (wall - kStops * kStopSeconds)) > 0.5) std::_Exit(6);
  std::_Exit(0);
}

enum class Heard { kEnough, kEnded, kTimedOut };

// Reads the child's reports from `fd`, blocked in poll, until `enough` holds
// for one, the child has closed the pipe (it ended) or `seconds` have passed.
template <class F>
Heard read_reports_until(int fd, F&& enough, double seconds) {
  using clock_type = std::chrono::steady_clock;
  const auto deadline = clock_type::now() + std::chrono::duration<double>(seconds);
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock_type::now());
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, int(std::max<int64_t>(0, left.count())));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) return Heard::kTimedOut;
    char c = 0;
    const ssize_t got = ::read(fd, &c, 1);
    if (got < 0 && errno == EINTR) continue;
    if (got != 1) return Heard::kEnded;
    if (enough(c)) return Heard::kEnough;
  }
}

}  // namespace

// The real watch, in a child process (this test binary again) stopped three
// times for 2 s: a thread that reads the clock as the process continues
// (before the watch has beaten and counted the stop) never reads the stop as
// time run. Before stopped_at_reading, such a reading took the stop in, and
// since the clock never runs back it then stood still for as long as the stop
// (`sweep`'s ETA read 4742 min after a 30 min stop, and stayed high).
TEST(ActiveClock, AReadingAsTheProcessContinuesDoesNotCountTheStop) {
  if (const char* dir = std::getenv("RODCARRY_CLOCK_CHILD")) read_clock_until(dir);
  const std::string dir = scratch::path("clock_child");
  std::filesystem::create_directories(dir);
  const std::string done = dir + "/done", env = "RODCARRY_CLOCK_CHILD=" + dir;
  std::string exe = "/proc/self/exe",
              filter =
                  "--gtest_filter=ActiveClock.AReadingAsTheProcessContinuesDoesNotCountTheStop";
  std::vector<char*> argv = {exe.data(), filter.data(), nullptr};
  std::vector<std::string> envs = {env};
  for (char** e = environ; *e; ++e)  // not GTEST_SHARD_*: the child runs this one test
    if (std::string_view(*e).substr(0, 6) != "GTEST_") envs.push_back(*e);
  std::vector<char*> envp;
  for (auto& e : envs) envp.push_back(e.data());
  envp.push_back(nullptr);
  int pipe_fds[2];
  ASSERT_EQ(::pipe2(pipe_fds, O_CLOEXEC), 0);
  const int from_child = pipe_fds[0];
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], kReportFd);
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);  // the child's end closes when it ends
  struct CloseAtEnd {
    int fd;
    ~CloseAtEnd() { ::close(fd); }
  } close_at_end{from_child};
  ASSERT_EQ(spawned, 0);
  int status = -1;
  bool reaped = false;            // waitpid reaps once: keep what it saw
  auto reap = [&](int options) {  // waitpid; whether the child has ended (and is reaped)
    while (!reaped) {
      const pid_t got = ::waitpid(pid, &status, options);
      if (got < 0 && errno == EINTR) continue;
      reaped = got == pid && !WIFSTOPPED(status);
      break;
    }
    return reaped;
  };
  auto stop_child = [&] {
    ::kill(pid, SIGKILL);
    reap(0);
  };
  if (read_reports_until(
          from_child, [](char c) { return c == 'r'; }, 60) != Heard::kEnough) {
    stop_child();
    FAIL() << "the child's watch did not start (status " << status << ")";
  }
  for (int k = 0; k < kStops; ++k) {
    ::kill(pid, SIGSTOP);
    if (reap(WUNTRACED)) break;  // returns once the child is stopped (or has ended)
    // The stop's length is the input here, not a wait for the child.
    std::this_thread::sleep_for(std::chrono::duration<double>(kStopSeconds));
    ::kill(pid, SIGCONT);
    // Running again until the child's watch has counted this stop.
    EXPECT_EQ(read_reports_until(
                  from_child, [&](char c) { return c - '0' >= k + 1; }, 10),
              Heard::kEnough);
  }
  std::ofstream(done).put('\n');
  const bool ended = reaped || read_reports_until(
                                   from_child, [](char) { return false; }, 60) == Heard::kEnded;
  if (!ended) stop_child();
  ASSERT_TRUE(ended) << "the child did not end";
  reap(0);
  ASSERT_TRUE(WIFEXITED(status)) << "status " << status;
  EXPECT_NE(WEXITSTATUS(status), 4) << "the child's watch counted under 5 s of its 6 s of stops";
  EXPECT_NE(WEXITSTATUS(status), 3) << "a reading counted a stop as time run";
  EXPECT_NE(WEXITSTATUS(status), 6) << "the count is not the wall time less the stops";
  EXPECT_EQ(WEXITSTATUS(status), 0);
}
