#pragma once
// A thread that runs one job at a time and waits for the next: every second
// network of a training's step (train.learner_threads) and the further
// members of a run that trains several (train.members). Exceptions travel
// back to the caller of wait().
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace rodcarry {

class Worker {
 public:
  // The thread's own LibTorch intra-op threads (an OpenMP setting is per
  // thread). With `spin` > 0 the thread, between jobs, and wait(), for its
  // job's end, first poll for up to that long before they sleep: a job that
  // comes (or ends) within it starts (or is seen) without a wake-up through
  // the kernel. For jobs that come back to back on a core of their own,
  // such as a training's second network (docs/design.md §4).
  explicit Worker(int torch_threads = 1,
                  std::chrono::microseconds spin = std::chrono::microseconds(0));
  ~Worker();
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;
  // Starts `job`; the previous one must have been waited for.
  void run(std::function<void()> job);
  // Until the job ends; rethrows what it threw.
  void wait();
  // The job has ended (wait() then returns at once).
  bool finished();

 private:
  void loop(int torch_threads);
  // Polls `busy_` until it reads `value` or `spin_` has passed.
  void poll_until(bool value) const;
  const std::chrono::microseconds spin_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::function<void()> job_;
  std::atomic<bool> busy_{false};  // written under mutex_; read by poll_until without it
  bool quit_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace rodcarry
