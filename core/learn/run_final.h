#pragma once
// What a run makes of its networks besides checkpoints (core/learn/run.h):
// best/, the model that validated best (train.select_every), and final/'s
// snapshot ensembles (train.ensemble_lag). Kept apart from the training
// loop and the members' scheduling (core/learn/members.h).
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "core/learn/model_file.h"
#include "core/sim/config.h"

namespace rodcarry {

using Say = std::function<void(const std::string&)>;

// Validation on train.select_trials starts (train.starts, seed
// train.select_seed), and best/ with its selection.json.
class Selection {
 public:
  Selection() = default;
  Selection(std::string run_dir, const Config& config, const std::atomic<bool>* stop);
  // Takes up what best/selection.json records (a resume).
  void load_recorded();
  // Validates `model` (the run's at `interactions`); when it beats the best
  // so far, `save_to(dir)` writes it as best/ (staged, then put in place).
  // Says the verdict; a stop (signal) during it gives none and changes nothing.
  void validate(LoadedModel model, int64_t interactions,
                const std::function<void(const std::string&)>& save_to, const Say& say);
  double best_rate() const { return best_rate_; }
  int64_t best_at() const { return best_at_; }
  int64_t last_validated() const { return last_validated_; }
  // The success rate of the last validation that gave a verdict (-1: none).
  double last_rate() const { return last_rate_; }

 private:
  std::string dir_;
  Config config_;
  const std::atomic<bool>* stop_ = nullptr;
  double best_rate_ = -1;
  int64_t best_at_ = -1, last_validated_ = -1;
  double last_rate_ = -1;
};

// train.ensemble_lag: member k's staged final model (`staged`, at
// `interactions`) becomes the ensemble of its network and member k's in the
// newest checkpoint of `run_dir` at least train.ensemble_lag interactions
// older that loads; says which (or why it stays alone).
void add_lagged_snapshot(const std::string& run_dir, const std::string& staged, int64_t lag,
                         int64_t interactions, int k, int members, const Say& say);

}  // namespace rodcarry
