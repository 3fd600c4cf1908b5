#pragma once
// A thread that runs one job at a time and waits for the next: every second
// network of a training's step (train.learner_threads) and the further
// members of a run that trains several (train.members). Exceptions travel
// back to the caller of wait().
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace rodcarry {

class Worker {
 public:
  // The thread's own LibTorch intra-op threads (an OpenMP setting is per thread).
  explicit Worker(int torch_threads = 1);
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
  std::mutex mutex_;
  std::condition_variable cv_;
  std::function<void()> job_;
  bool busy_ = false, quit_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace rodcarry
