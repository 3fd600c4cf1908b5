#pragma once
// The app's background worker (docs/design.md §8, docs/app.md): the learner
// and its environments, or a trained policy driving one "watch" environment,
// run in their own thread. The UI thread reads the Snapshot the worker
// publishes and sends commands through one PendingCommands struct. Neither
// side ever waits on the other: the worker only try-locks (a busy lock means
// "next iteration"), and the UI holds each lock just long enough to copy a
// pointer or set a field. No LibTorch header is included here.
#include <memory>
#include <mutex>
#include <string>

#include "core/learn/snapshot.h"
#include "core/sim/config.h"

namespace rodcarry {

struct SessionOptions {
  std::string runs_root = "runs";  // training runs go to runs_root/gui__<algo>__<time>
  std::string run_dir;             // when set: the (new) directory of the next run
  uint64_t seed = 1;
  int keep_recorded = 8;
  int keep_failures = 200;           // failed watched episodes kept (Snapshot::failures)
  double publish_period = 1.0 / 60;  // seconds between snapshots
  // Added to the nice value of the session's thread and so of every learner
  // thread it starts (they inherit it): the app's 5 lets a UI frame take a
  // core when it wants one instead of queueing behind the members (0: as
  // the process).
  int learner_nice = 0;
};

class Session {
 public:
  Session(const Config& config, SessionOptions options);
  ~Session();  // stop()
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Loads a model before the worker starts (throws InputError).
  void load_model(const std::string& path);
  void start();
  // Ends the worker; a training run saves a checkpoint and final/ first.
  // Returns once the worker has ended.
  void stop();
  bool running() const;

  // UI side.
  std::shared_ptr<const Snapshot> snapshot() const;
  template <class F>
  void command(F&& edit) {
    std::lock_guard<std::mutex> lock(commands_mutex_);
    edit(pending_);
  }

 private:
  struct Worker;
  std::mutex commands_mutex_;
  PendingCommands pending_;
  std::unique_ptr<Worker> worker_;
};

}  // namespace rodcarry
