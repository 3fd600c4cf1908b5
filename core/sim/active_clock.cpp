#include "core/sim/active_clock.h"

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

namespace rodcarry {

namespace {
using Clock = std::chrono::steady_clock;

double steady_seconds() {
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

// Set by the SIGCONT handler (a lock-free store is async-signal-safe).
std::atomic<bool> g_continued{false};
static_assert(std::atomic<bool>::is_always_lock_free);
// The stopped nanoseconds counted so far, the late beat held for its
// continue, and the steady time of the last beat (0 before the first); written
// by the watch thread only, in that order, so that a reading that sees a beat
// sees what that beat counted.
std::atomic<int64_t> g_stopped_ns{0};
std::atomic<int64_t> g_held_ns{0};
std::atomic<int64_t> g_last_beat_ns{0};
constexpr double kLate = 0.03, kPairing = 1.0;  // a late beat; how long it waits for its continue

int64_t nanoseconds(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

void on_continue(int) { g_continued.store(true); }

// The watch: beats every kBeat (StopBeats decides what a late one was).
void watch() {
  constexpr auto kBeat = std::chrono::milliseconds(10);
  StopBeats beats;
  auto prev = Clock::now();
  g_last_beat_ns.store(nanoseconds(prev));
  for (;;) {
    std::this_thread::sleep_for(kBeat);
    const auto t = Clock::now();
    const double late = std::chrono::duration<double>(t - prev - kBeat).count();
    prev = t;
    const double at = std::chrono::duration<double>(t.time_since_epoch()).count();
    const double stop = beats.beat(late, at, g_continued.exchange(false));
    if (stop > 0) g_stopped_ns.fetch_add(int64_t(stop * 1e9));
    g_held_ns.store(int64_t(beats.held(at) * 1e9));
    g_last_beat_ns.store(nanoseconds(t));
  }
}

void start_watch() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction old {};
    if (sigaction(SIGCONT, nullptr, &old) == 0 && old.sa_handler == SIG_DFL &&
        !(old.sa_flags & SA_SIGINFO)) {
      struct sigaction sa {};
      sa.sa_handler = on_continue;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESTART;
      sigaction(SIGCONT, &sa, nullptr);
    }
    std::thread(watch).detach();  // lives as long as the process
  });
}
}  // namespace

double StopBeats::beat(double late, double t, bool continued) {
  const bool have_candidate = candidate > 0 && t - candidate_at < kPairing;
  if (late > kLate && (!have_candidate || late > candidate)) candidate = late, candidate_at = t;
  if (continued) mark_beats = 2;  // this beat and the next
  if (mark_beats == 0) return 0;
  --mark_beats;
  if (candidate <= 0 || t - candidate_at >= kPairing) return 0;
  const double stop = candidate;
  candidate = 0;
  mark_beats = 0;
  return stop;
}

double StopBeats::held(double t) const {
  return candidate > 0 && t - candidate_at < kPairing ? candidate : 0.0;
}

double stopped_at_reading(double counted, double held, double since_beat) {
  return counted + held + std::max(0.0, since_beat - kLate);
}

bool stop_watch_running() { return g_last_beat_ns.load() > 0; }

double process_stopped_seconds() {
  // In the reverse of the order the watch stores them: a beat read here has
  // its count and hold read too, and a hold read as given up (a stop now
  // counted) has that count read. The other mixes take a stop off twice for
  // a moment, which a reading (it never runs back) does not show.
  const int64_t beat = g_last_beat_ns.load();
  const double held = double(g_held_ns.load()) * 1e-9;
  const double counted = double(g_stopped_ns.load()) * 1e-9;
  const double since = beat > 0 ? double(nanoseconds(Clock::now()) - beat) * 1e-9 : 0.0;
  return stopped_at_reading(counted, held, since);
}

ActiveClock::ActiveClock() : ActiveClock(steady_seconds, process_stopped_seconds) { start_watch(); }

ActiveClock::ActiveClock(Source now, Source stopped)
    : now_(std::move(now)), stopped_(std::move(stopped)) {
  started_ = now_();
  stopped0_ = stopped_();
}

double ActiveClock::running_count() const {
  // The time before the stopped seconds: a stop between the two reads is
  // then taken off (the gap since the watch's beat), never counted as run.
  const double now = now_();
  const double stopped = stopped_();
  const double s = base_ + (now - started_) - (stopped - stopped0_);
  // A stop measured a little long (the watch woke late) never runs the count back.
  if (s > read_) read_ = s;
  return read_;
}

double ActiveClock::seconds() const {
  std::lock_guard<std::mutex> lock(m_);
  return held_ ? base_ : running_count();
}

void ActiveClock::set(double seconds) {
  std::lock_guard<std::mutex> lock(m_);
  base_ = read_ = seconds;
  started_ = now_();
  stopped0_ = stopped_();
}

void ActiveClock::hold(bool held) {
  std::lock_guard<std::mutex> lock(m_);
  if (held == held_) return;
  if (held) {
    base_ = running_count();
  } else {
    read_ = base_;
    started_ = now_();
    stopped0_ = stopped_();
  }
  held_ = held;
}

bool ActiveClock::held() const {
  std::lock_guard<std::mutex> lock(m_);
  return held_;
}

RunRate::RunRate(ActiveClock::Source now, ActiveClock::Source stopped)
    : clock_(std::move(now), std::move(stopped)) {}

double RunRate::per_second(double done) const {
  const double s = clock_.seconds();
  return s > 0 ? done / s : 0.0;
}

double RunRate::eta(double done, double left, double min_done) const {
  if (!(done > min_done)) return std::nan("");
  return left * clock_.seconds() / done;
}

}  // namespace rodcarry
