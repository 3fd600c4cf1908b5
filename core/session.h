#pragma once
// The app's background worker (SPEC §6): the learner and its environments, or
// a trained policy driving one "watch" environment, run in their own thread.
// The UI thread reads the Snapshot the worker publishes and sends commands
// through one PendingCommands struct. Neither side ever waits on the other:
// the worker only try-locks (a busy lock means "next iteration"), and the UI
// holds each lock just long enough to copy a pointer or set a field.
#include <array>
#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/config.h"
#include "core/env.h"
#include "core/trainer.h"

namespace rodcarry {

class ModelPolicy;

// One finished episode as the scene and the plots replay it.
struct EpisodeRecord {
  std::vector<Frame> frames;                // frames[0] is the start
  std::vector<std::array<float, 2>> max_q;  // per step, robots 1 and 2 (paper scale)
  std::vector<float> action_q;              // per step: controllers × actions
  int controllers = 2, actions = 4;
  Outcome outcome = Outcome::Running;
  int steps = 0;
  double distance = 0, delta_q = 0;
  bool has_q = false;
  std::string source;  // "greedy", "training episode 123", ...
};

enum class Activity { Idle, Watching, Training, Paused };
const char* activity_name(Activity a);

struct Snapshot {
  uint64_t version = 0;
  Activity activity = Activity::Idle;
  bool has_trainer = false;   // a training run exists (running or paused)
  bool has_policy = false;    // a model is loaded for greedy runs
  std::string algo;           // of the trainer, else of the loaded model
  std::string model_source;   // where the loaded model came from
  std::string run_dir;        // the training run's directory
  std::string status;         // the last message (a command's result or error)
  double speed = 2;           // × real time; 0 = as fast as possible
  // Training counters.
  int64_t interactions = 0, episodes = 0;
  double epsilon = 0, loss = 0, steps_per_s = 0;
  // The episode on screen, in progress.
  EpisodeRecord live;
  std::array<int, 2> last_actions{};  // per robot
  double running_dq = 0;
  // One value per training episode.
  std::vector<float> avg_return, success100, loss_hist, epsilon_hist, delta_q;
  // The last finished episodes on screen, oldest first.
  std::deque<std::shared_ptr<const EpisodeRecord>> recorded;
};

struct PendingCommands {
  std::optional<std::string> start_training;  // algorithm of a new run
  bool pause = false, resume = false, stop = false, single_step = false, reset = false;
  std::optional<double> speed;
  std::optional<std::string> load_model, save_model;
  std::optional<InitialCondition> run_from;
};

struct SessionOptions {
  std::string runs_root = "runs";  // training runs go to runs_root/gui__<algo>__<time>
  std::string run_dir;             // when set: the (new) directory of the next run
  uint64_t seed = 1;
  int keep_recorded = 8;
  double publish_period = 1.0 / 60;  // seconds between snapshots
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
  bool running() const { return thread_.joinable(); }

  // UI side.
  std::shared_ptr<const Snapshot> snapshot() const;
  template <class F>
  void command(F&& edit) {
    std::lock_guard<std::mutex> lock(commands_mutex_);
    edit(pending_);
  }

 private:
  void loop();
  void take_commands();
  void apply(PendingCommands& c);
  void start_training(const std::string& algo);
  void stop_training();
  void clear_history();  // the per-episode plots and the success window
  void save_run_checkpoint(bool final_too);
  void train_step();
  void watch_step();
  void begin_watch(const InitialCondition& start, bool single);
  void finish_live(Outcome outcome, const std::string& source);
  void publish(bool force);
  void pace();

  Config config_;
  SessionOptions options_;
  std::thread thread_;
  std::atomic<bool> quit_{false};

  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const Snapshot> published_;
  std::mutex commands_mutex_;
  PendingCommands pending_;

  // Worker-owned state.
  Snapshot state_;
  std::unique_ptr<Trainer> trainer_;
  std::unique_ptr<ModelPolicy> policy_;
  std::unique_ptr<Env> watch_;
  bool single_episode_ = false;
  uint64_t watch_seed_ = 0;
  int display_env_ = 0;
  std::vector<int> last100_;
  std::string csv_path_;
  std::vector<std::string> csv_pending_;
  int64_t next_checkpoint_ = 0;
  double last_publish_ = -1, next_tick_ = 0, rate_t0_ = 0;
  int64_t rate_i0_ = 0;
  bool dirty_ = true;
};

}  // namespace rodcarry
