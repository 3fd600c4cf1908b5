#pragma once
// The training loop of SPEC §2 (paper Alg. 1 and 2) over the vectorized env:
// one batched network call per step for all envs and both robots, ε-greedy,
// n-step returns with team-potential shaping, Double DQN updates, per-episode
// progress rows and checkpoints. homogeneous: one network and memory, both
// robots' transitions stored every step; heterogeneous: a network and memory
// per robot, each trained on its own; centralized: one network over the 16
// joint actions, one transition per step.
#include <atomic>
#include <stdexcept>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/checkpoint.h"
#include "core/config.h"
#include "core/dqn.h"
#include "core/scripted.h"
#include "core/vec_env.h"

namespace rodcarry {

// One finished episode (a progress.csv row).
struct EpisodeRow {
  int64_t episode = 0, step = 0;
  double ret = 0, avg_return = 0;  // paper reward; avg is R̄_m over all episodes so far
  int success = 0;
  double epsilon = 0, loss = 0, mean_max_q = 0, delta_q = 0, wall_time = 0;
};
std::string progress_header();
std::string progress_line(const EpisodeRow& r);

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

class Trainer {
 public:
  Trainer(const Config& config, uint64_t seed);
  ~Trainer();

  // Runs until the configured steps / episodes, or until `stop` is set.
  // `on_episode` sees every finished episode; `on_checkpoint` every
  // checkpoint_every interactions (with the interaction count); `after_step`
  // runs after every vector step.
  void run(const std::atomic<bool>* stop = nullptr,
           const std::function<void(const EpisodeRow&)>& on_episode = nullptr,
           const std::function<void(int64_t)>& on_checkpoint = nullptr,
           const std::function<void()>& after_step = nullptr);

  // One vector step (num_envs interactions) and its updates.
  void step();

  int64_t interactions() const { return interactions_; }
  int64_t demo_episodes() const { return demo_episodes_; }
  int64_t episodes() const { return episodes_; }
  double epsilon() const { return linear_schedule(cfg_.train, episodes_); }
  bool done() const;
  // The episodes that ended in the last step().
  const std::vector<EpisodeRow>& recent() const { return rows_; }

  std::vector<std::unique_ptr<DoubleDqn>>& learners() { return learners_; }
  std::vector<std::unique_ptr<ReplayBuffer>>& memories() { return memories_; }
  // Adam's learning rate now: train.lr to train.lr_end, linear in interactions.
  double learning_rate() const;
  // A copy of the current model, independent of further training.
  LoadedModel model_copy();
  // The model only (weights.pt + model.json).
  void save(const std::string& dir);
  // A resumable checkpoint: the model (the averaged networks when averaging)
  // plus trainer.pt (target networks, the online networks when averaging, Adam
  // state) and trainer.json (counters, RNG). The replay memory is not saved:
  // after a resume it refills (no updates until train.learning_starts
  // transitions are stored again) and the envs start fresh episodes.
  void save_checkpoint(const std::string& dir);
  // Throws InputError if `dir` is not a checkpoint of this configuration.
  void load_checkpoint(const std::string& dir);
  const VecEnv& env() const { return *vec_; }
  VecEnv& env() { return *vec_; }
  // The last step, for display: Q-values of env e on the paper's reward scale
  // (controllers × actions, at the observation the step acted on), and the
  // actions taken (per controller). Valid after one step().
  std::vector<float> paper_q(int e) const;
  std::vector<int> chosen(int e) const;
  bool demonstration(int e) const { return demo_flag_[size_t(e)] != 0; }
  int controllers() const { return controllers_; }
  int actions() const { return centralized_ ? kJointActions : kActions; }
  const Config& config() const { return cfg_; }
  const LoopTimes& times() const { return times_; }

 private:
  struct Pending;  // n-step accumulator of one controller in one env
  void push(int memory, Pending& p, const float* next_obs, bool terminal, bool flush_all);

  Config cfg_;
  uint64_t seed_;
  bool centralized_, heterogeneous_;
  int controllers_;  // per env: 2, or 1 for centralized
  std::unique_ptr<VecEnv> vec_;
  std::vector<std::unique_ptr<DoubleDqn>> learners_;
  std::vector<std::unique_ptr<ReplayBuffer>> memories_;
  std::vector<Pending> pending_;
  std::vector<ScriptedController> demo_;  // one per demonstrating env
  std::vector<uint8_t> demo_flag_;        // the episode running in env e is a demonstration
  bool demonstrating(int env) const;
  VecEnv::StartSampler start_sampler() const;
  Rng rng_;
  TransitionBatch batch_;
  std::vector<float> q_, shaped_obs_;
  std::vector<int> actions_, chosen_;
  std::vector<double> ep_return_, ep_dq_, ep_q_;
  std::vector<int> ep_len_;
  int64_t interactions_ = 0, episodes_ = 0, demo_episodes_ = 0, since_update_ = 0;
  double success_sum_ = 0, return_sum_ = 0, last_loss_ = 0;
  std::vector<EpisodeRow> rows_;
  double start_time_ = 0;
  LoopTimes times_;
};

}  // namespace rodcarry
