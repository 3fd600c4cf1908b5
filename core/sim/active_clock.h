#pragma once
// The seconds a training is counted as having taken (progress.csv's
// wall_time, run.json's time to policy): a steady clock that does not run
// while the training is held (the app's pause, or while its policy runs from a
// placed start) nor while the process is stopped (SIGSTOP, Ctrl-Z), so that
// a run's recorded time is the learner's, however it was interrupted.
#include <functional>
#include <mutex>

namespace rodcarry {

// Seconds this process has spent stopped (SIGSTOP, SIGTSTP) since the first
// ActiveClock was made, to within about 20 ms a stop. A watch thread beats
// every 10 ms; a SIGCONT handler (installed then, unless the process has
// its own) marks a continue, and the gap in the beats that goes with it is
// the stop. A gap without a continue (the machine too busy to run the watch)
// is not a stop and is not counted. A gap the watch has not yet decided on
// (the time since its last beat, or a late beat waiting for its continue) is
// taken off meanwhile (stopped_at_reading), so that a thread that reads the
// clock as the process continues, before the watch has beaten, does not read
// the stop as time run.
double process_stopped_seconds();
// Whether the watch has beaten yet (it starts with the first ActiveClock; a
// stop before its first beat is not counted).
bool stop_watch_running();

// The stopped seconds a reading takes off: those `counted`, the late beat the
// watch `held` for its continue, and the time `since_beat` (the watch's last
// beat) beyond 30 ms. Across the beat that counts a stop it changes by under
// 30 ms; a gap that was no stop is given back at the beat that drops it.
double stopped_at_reading(double counted, double held, double since_beat);

// The watch's decision at each beat (apart for tests): `late` is how many
// seconds later than planned the beat came, at time `t`, and `continued`
// whether a continue was marked since the last beat. Returns the seconds of
// a stop to count now. The mark may come just after the late beat, or (a
// stop between a beat's clock read and its look at the mark) one beat before
// it: a beat more than 30 ms late is held as the candidate (the larger one,
// while unpaired) for up to a second, and a mark waits one beat.
struct StopBeats {
  double candidate = 0, candidate_at = 0;
  int mark_beats = 0;  // beats a mark still waits for its late beat
  double beat(double late, double t, bool continued);
  // The late beat held at time `t` for a continue still to come, 0 if none.
  double held(double t) const;
};

class ActiveClock {
 public:
  using Source = std::function<double()>;
  // Counting from 0. The sources are for tests: seconds on a steady clock,
  // and the process's stopped seconds so far.
  ActiveClock();
  ActiveClock(Source now, Source stopped);

  double seconds() const;
  // Goes on from `seconds` (a resume: the checkpoint's count).
  void set(double seconds);
  // Held: the count stands still until released. Idempotent.
  void hold(bool held);
  bool held() const;

 private:
  double running_count() const;  // with m_ held
  Source now_, stopped_;
  mutable std::mutex m_;
  double base_ = 0;          // the count when the clock last started running
  double started_ = 0;       // now_() then
  double stopped0_ = 0;      // stopped_() then
  mutable double read_ = 0;  // the count last read: it never goes back
  bool held_ = false;
};

// A rate and an ETA over the seconds a command has been running: an
// ActiveClock from the RunRate's making, so a stop of the process is left
// out (a rate over a stop would read low, and its ETA long by the stop). The
// console lines of `train` and `sweep` use it.
class RunRate {
 public:
  RunRate() = default;
  RunRate(ActiveClock::Source now, ActiveClock::Source stopped);  // for tests

  double seconds() const { return clock_.seconds(); }
  // `done` units over the seconds so far; 0 before a second has run.
  double per_second(double done) const;
  // The seconds still to go for `left` more units at the pace `done` took so
  // far; NaN while `done` is not above `min_done` (too little to judge by).
  double eta(double done, double left, double min_done = 0) const;

 private:
  ActiveClock clock_;
};

}  // namespace rodcarry
