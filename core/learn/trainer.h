#pragma once
// The training loop (docs/design.md §4; paper Alg. 1 and 2) over the vectorized
// env: one batched network call per step for all envs and both robots,
// ε-greedy, n-step returns with team-potential shaping, Double DQN updates,
// per-episode progress rows. homogeneous: one network and memory, both
// robots' transitions stored every step; heterogeneous: a network and memory
// per robot, each trained on its own; centralized: one network over the 16
// joint actions, one transition per step. With train.ensemble = K each
// memory trains K networks, which act on their mean Q. The run around it is
// core/learn/run.h; its checkpoints are read and written in
// core/learn/checkpoint.cpp.
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/learn/dqn.h"
#include "core/learn/model_file.h"
#include "core/learn/worker.h"
#include "core/sim/active_clock.h"
#include "core/sim/config.h"
#include "core/sim/error.h"
#include "core/sim/progress.h"
#include "core/sim/scripted.h"
#include "core/sim/stats.h"
#include "core/sim/vec_env.h"

namespace rodcarry {

// Where the loop's time goes (seconds), for `rodcarry bench learner`.
struct LoopTimes {
  double act_forward = 0;  // network forward passes that choose actions
  double update = 0;       // gradient updates (target forward, forward, backward, Adam)
  double total = 0;        // the whole step() including the above
  int64_t updates = 0;
};

// The loss became NaN or infinite: training stops, the last checkpoint stands.
class TrainingDiverged : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ε after `episode` episodes: 1 during warm-up, then linear to eps_end.
double linear_schedule(const TrainConfig& c, int64_t episode);

// A run's config.toml disagrees with its checkpoint's recorded config on a key
// a resume may not change: refused (never fallen back from to an older checkpoint).
class ConfigContradiction : public InputError {
 public:
  using InputError::InputError;
};

// Config keys a resumed run may change against its checkpoint (how long to
// train, how often to save and validate, threads); every other key must match.
bool resume_may_change(const std::string& key);
// Those keys, "train.steps, train.episodes, ...".
std::string resumable_keys();

class Trainer {
 public:
  Trainer(const Config& config, uint64_t seed);
  ~Trainer();

  // One vector step (num_envs interactions) and its updates.
  void step();

  int64_t interactions() const { return interactions_; }
  uint64_t seed() const { return seed_; }
  int64_t episodes() const { return episodes_; }
  // Seconds of training so far, as progress.csv's wall_time counts them
  // (a resume goes on from the checkpoint's count).
  // They do not count while the clock is held (hold_clock) or the process is
  // stopped (core/sim/active_clock.h).
  double seconds() const;
  void hold_clock(bool held) { clock_.hold(held); }
  double epsilon() const { return linear_schedule(cfg_.train, episodes_); }
  bool done() const;
  // The episodes that ended in the last step().
  const std::vector<EpisodeRow>& recent() const { return rows_; }

  std::vector<std::unique_ptr<DoubleDqn>>& learners() { return learners_; }
  std::vector<std::unique_ptr<ReplayBuffer>>& memories() { return memories_; }
  // Adam's learning rate now: train.lr to train.lr_end, linear in interactions.
  double learning_rate() const;
  // Prioritized replay's importance-sampling exponent now: train.priority_beta to 1, linear in
  // interactions.
  double priority_beta() const;
  // The saved model's metadata (algorithm, sizes, counters, reward scale).
  ModelMeta meta() const;
  // A copy of the current model, independent of further training.
  LoadedModel model_copy();
  // The model only (weights.pt + model.json) into `dir`.
  void save(const std::string& dir);
  // (save_checkpoint and load_checkpoint: core/learn/checkpoint.cpp.)
  // A resumable checkpoint into `dir`: the model (the averaged networks when
  // averaging) plus trainer.pt (target networks, the online networks when
  // averaging, Adam state), trainer.json (counters, RNG, the resolved config,
  // every env's episode so far and the n-step accumulators) and, with
  // train.save_memory, memory<l>.bin (the replay memories). A resume from
  // such a checkpoint continues exactly as if never interrupted.
  void save_checkpoint(const std::string& dir);
  // Throws InputError if `dir` is not an intact checkpoint of this
  // configuration (naming the file, field or config key). Returns true when
  // the resume is exact; false when the checkpoint has no replay memory (it
  // refills: no updates until train.learning_starts transitions are stored
  // again) and the envs start fresh episodes.
  bool load_checkpoint(const std::string& dir);
  const VecEnv& env() const { return *vec_; }
  VecEnv& env() { return *vec_; }
  // The last step, for display: Q-values of env e on the paper's reward scale
  // (controllers × actions, at the observation the step acted on), and the
  // actions taken (per controller). Valid after one step().
  std::vector<float> paper_q(int e) const;
  std::vector<int> chosen(int e) const;
  // The observation env e acted on in the last step (2 × 18 floats).
  const float* acted_obs(int e) const { return shaped_obs_.data() + size_t(e) * 2 * kObsSize; }
  bool demonstration(int e) const { return demo_flag_[size_t(e)] != 0; }
  // The learner episode number of the episode that ended in env e in the last
  // step (0 when none ended there, or it was a demonstration).
  int64_t ended_episode(int e) const { return ended_episode_[size_t(e)]; }
  int controllers() const { return layout_.controllers(); }
  int actions() const { return layout_.actions(); }
  const LearnerLayout& layout() const { return layout_; }
  const Config& config() const { return cfg_; }
  const LoopTimes& times() const { return times_; }

 private:
  // The n-step accumulator of one controller in one env (a checkpoint holds it).
  struct Pending {
    struct Item {
      Obs obs;
      int action;
      float reward;
    };
    std::vector<Item> items;
    // train.stall_replay: the sequence numbers of the last train.stall_steps
    // transitions this controller stored in this episode (oldest first).
    std::deque<int64_t> recent;
  };
  // The four parts of step(): choose every controller's action (ε-greedy or
  // demonstrated), store the n-step transitions of the step just taken,
  // record the episodes that ended, and run the updates that are due.
  void act(double eps);
  void store();
  void record(double eps);
  void update();
  void push(int memory, Pending& p, const float* next_obs, bool terminal, bool flush_all);
  bool demonstrating(int env) const;
  // The envs' episodes, n-step accumulators and replay memories of an exact
  // checkpoint; false when it has none (an older or memory-less checkpoint).
  bool restore_in_flight(const std::filesystem::path& dir, const nlohmann::json& j);
  VecEnv::StartSampler start_sampler() const;

  Config cfg_;
  uint64_t seed_;
  LearnerLayout layout_;
  std::unique_ptr<VecEnv> vec_;
  std::vector<std::unique_ptr<DoubleDqn>> learners_;
  std::vector<std::unique_ptr<ReplayBuffer>> memories_;
  std::vector<Pending> pending_;
  std::vector<ScriptedController> demo_;  // one per demonstrating env
  std::vector<uint8_t> demo_flag_;        // the episode running in env e is a demonstration
  Rng rng_;
  std::vector<TransitionBatch> batches_;  // one per learner
  std::vector<float> q_, shaped_obs_;
  struct ForwardInput {
    std::vector<float> obs, out;
    std::vector<int> rows;
  };
  std::vector<ForwardInput> forward_inputs_;  // per learner
  std::vector<int> actions_, chosen_;
  std::vector<double> ep_return_, ep_q_;
  std::vector<DeltaQ> ep_dq_;
  std::vector<int> ep_len_;
  std::vector<int64_t> ended_episode_;
  int64_t interactions_ = 0, episodes_ = 0, demo_episodes_ = 0, since_update_ = 0;
  double return_sum_ = 0, last_loss_ = 0;
  std::vector<EpisodeRow> rows_;
  ActiveClock clock_;  // seconds() and wall_time: held while the app pauses, still while stopped
  LoopTimes times_;
  // train.learner_threads: a second thread runs every second learner's
  // forward passes and updates beside the others' (heterogeneous, or train.ensemble > 1).
  std::unique_ptr<Worker> helper_;
};

}  // namespace rodcarry
