#pragma once
// Evaluation of a policy over seeded trials (docs/design.md §5): success rate, outcomes,
// mean steps to success, ΔQ, under optional state noise and action randomness.
// Trials run in lockstep batches so a network policy is called once per step
// for the whole batch, on every core; trial i always starts from the same
// start and uses the same random streams, whatever the thread count.
#include <array>
#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/sim/config.h"
#include "core/sim/env.h"
#include "core/sim/learner_layout.h"
#include "core/sim/presets.h"
#include "core/sim/rng.h"
#include "core/sim/starts.h"

namespace rodcarry {

struct Decision {
  std::array<int, 2> actions{};  // per robot (the centralized joint action split)
  std::array<float, 2> max_q{};  // max_a Q of each robot's network (valid if has_q)
};

class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string name() const = 0;
  // 2 for decentralized controllers (one decision per robot), 1 for centralized.
  virtual int controllers() const = 0;
  virtual bool has_q() const = 0;
  // obs: n × 2 × 18 floats (robot 1 then robot 2 per env). rngs: one per env,
  // for a policy that draws random numbers.
  virtual void act(const float* obs, int n, Rng* rngs, Decision* out) = 0;
  // An independent copy for another thread.
  virtual std::unique_ptr<Policy> clone() const = 0;
  // A controller with memory within an episode (the scripted one) keeps it
  // per slot of its caller's batch: begin(slot) when an episode starts in a
  // slot, and before each act, at(slots, n) names the slot of each of act's
  // n envs. A memoryless policy ignores both.
  virtual void begin(int slot) { (void)slot; }
  virtual void at(const int* slots, int n) {
    (void)slots;
    (void)n;
  }
};

// Uniformly random actions for each robot (the paper's untrained baseline).
class RandomPolicy : public Policy {
 public:
  std::string name() const override { return "random"; }
  int controllers() const override { return 2; }
  bool has_q() const override { return false; }
  void act(const float* obs, int n, Rng* rngs, Decision* out) override;
  std::unique_ptr<Policy> clone() const override { return std::make_unique<RandomPolicy>(); }
};

struct EvalOptions {
  int trials = 1000;
  uint64_t seed = 1;
  double state_noise = 0;    // σ of Gaussian noise on every controller input
  double action_random = 0;  // probability that a controller acts at random
  StartDistribution distribution = StartDistribution::Paper;  // of the random starts
  std::vector<InitialCondition> starts;  // when non-empty, trial i starts from starts[i % size]
  int threads = 0;                       // 0: every core
  int batch = 64;                        // trials stepped together per thread
  bool keep_trajectories = false;
  // false: EvalResult::per_trial stays empty and each finished chunk of
  // trials is folded into the totals in trial order (the same figures, bit
  // for bit), so memory does not grow with the trial count.
  bool keep_per_trial = true;
  // Without per_trial: the first this many trials that did not succeed are
  // kept all the same (EvalResult::failed), in trial order, for failed_trials.
  int keep_failures = 0;
  // Checked before each new trial: when set, no trial starts and evaluate()
  // returns with `stopped` (signals reach a validation within a second).
  const std::atomic<bool>* stop = nullptr;
};

struct TrialResult {
  InitialCondition start;  // where the trial began
  Outcome outcome = Outcome::Running;
  int steps = 0;
  double distance = 0;  // both robots' path lengths
  double delta_q = 0;   // (1/T) Σ |max Q1 − max Q2|, if the policy has Q
  int wall_robot = -1;
  Wall wall = Wall::East;
  std::vector<Frame> trajectory;        // if keep_trajectories
  std::vector<std::array<float, 2>> q;  // max-Q per step, if keep_trajectories
  std::vector<float>
      observations;  // per step both robots' 2 × 18 (noise-free), if keep_trajectories
};

struct EvalResult {
  int trials = 0;
  uint64_t seed = 0;
  int success = 0, wall = 0, timeout = 0;
  double success_rate = 0;
  std::optional<double> mean_steps_success;
  std::optional<double> delta_q_mean, delta_q_std;
  std::vector<TrialResult> per_trial;  // empty unless EvalOptions::keep_per_trial
  std::vector<int> failed_index;       // streamed: the trials EvalOptions::keep_failures kept
  std::vector<TrialResult> failed;     // and their results
  double seconds = 0;
  bool stopped = false;  // EvalOptions::stop ended it early: the figures are not valid
};

// The start of trial i for a seed, drawn from a start distribution: it
// depends only on (seed, i, distribution).
InitialCondition trial_start(const TaskConfig& task, uint64_t seed, int trial,
                             StartDistribution dist = StartDistribution::Paper);

EvalResult evaluate(const TaskConfig& task, const Policy& policy, const EvalOptions& options);

// The trials that did not succeed, as presets that start them again (`eval
// --failures`): each named after its start (`names[i % size]`, less the
// outcome a failures file gave it, else "<label> trial i") and how it ended,
// e.g. "any starts, seed 7, trial 17: wall (robot 1, north wall, step 42)".
// Evaluating these starts again with the same deterministic policy (a greedy
// model, no noise) repeats each outcome, step for step; noise and random
// policies are seeded by the trial's index, so a replay draws new numbers.
std::vector<Preset> failed_trials(const EvalResult& r, const std::vector<std::string>& names,
                                  const std::string& label);

// The JSON object of the figures alone (docs/design.md §6); per-case rows when names are given.
std::string eval_json(const EvalResult& r, const std::vector<std::string>& names = {});

// What an evaluation ran with, as `eval --json` reports it beside the figures.
struct EvalSetup {
  std::vector<std::string> names;   // the given starts' names (per-case rows)
  bool random_starts = true;        // drawn from a distribution, not given
  std::vector<std::string> models;  // the model directories (several: their ensemble)
  std::string policy = "random";    // the "model" field when `models` is empty
  bool random_policy = false;       // the policy draws its actions at random
  int members = 0;                  // a model's ensemble members (0: not a model)
  std::string starts;               // the distribution's name, "pose" or "presets"
  double state_noise = 0, action_random = 0;
  // --partner: who drove each robot, the partner's controller (or "same"),
  // the robot it drove and its ε.
  bool partnered = false;
  std::string robot1, robot2, partner_controller;
  int partner_robot = 2;
  double partner_epsilon = 0;
  bool random_partner = false;  // the partner draws its actions at random
  bool has_failures = false;    // --failures: the file and how many starts it got
  std::string failures_file;
  size_t failures_count = 0;    // the failed starts
  size_t failures_written = 0;  // those the file holds (at most what a presets file may)
  // The trials are random draws (random starts, noise or a random policy), so
  // the rate has a 95 % Wilson interval; given starts replayed by a
  // deterministic policy give each start one outcome, and their rate is exact.
  bool drawn() const {
    return random_starts || random_policy || state_noise > 0 || action_random > 0 ||
           random_partner || partner_epsilon > 0;
  }
};

// The object `rodcarry eval --json` prints (and the Python module's evaluate
// returns): eval_json's fields, then the setup's.
std::string eval_report_json(const EvalResult& r, const EvalSetup& setup);

}  // namespace rodcarry
