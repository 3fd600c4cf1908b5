#pragma once
// A run directory (docs/design.md §7), the one owner of its format:
//   config.toml      the fully resolved config
//   run.json         the seed and algorithm the run was started with
//   progress.csv     one row per learner episode (core/sim/progress.h)
//   checkpoints/step_<N>/, final/   resumable checkpoints (model + trainer state)
//   best/            the best model on validation starts, with selection.json
//   lock             held (flock) by the process that trains in it
// `rodcarry train`, the app's Session and the sweep all train through Run, so
// their run directories are the same.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/learn/trainer.h"
#include "core/sim/files.h"

namespace rodcarry {

struct RunSetup {
  std::string dir;
  // A new run may take a directory that holds a run without any checkpoint
  // (one killed before its first), starting it over.
  bool force = false;
  // Validation stops between trials when set (signals take effect within a second).
  const std::atomic<bool>* stop = nullptr;
  // Where the run's messages go (validation results, checkpoint fallbacks).
  std::function<void(const std::string&)> say;
};

// "runs/<algo>__<seed>__<yyyymmdd-hhmmss>" (prefix "gui__" for the app: no
// seed), made unique within `root`.
std::string default_run_dir(const std::string& root, const std::string& prefix, Algo algo, uint64_t seed);

class Run {
 public:
  // A new run in setup.dir (created). Throws InputError if it already holds a
  // run (unless setup.force and the run has no checkpoint) or is locked.
  static std::unique_ptr<Run> create(const Config& config, uint64_t seed, RunSetup setup);
  // Continues setup.dir from its newest intact checkpoint, with its
  // config.toml changed by `edit` (a resume's --set, --steps). A checkpoint
  // that does not load is skipped for the next older one; a run with none
  // starts over from its run.json seed. Both say so through setup.say.
  static std::unique_ptr<Run> resume(RunSetup setup, const std::function<void(Config&)>& edit);
  ~Run();

  Trainer& trainer() { return *trainer_; }
  const Trainer& trainer() const { return *trainer_; }
  const Config& config() const { return config_; }
  const std::string& dir() const { return setup_.dir; }
  uint64_t seed() const { return seed_; }
  // Where a resume continued from ("" for a new run or a start-over).
  const std::string& resumed_from() const { return resumed_from_; }
  // A resume of a complete run whose final/ is not its final model: the
  // resume changed train.ensemble_lag (final/ was made with the old lag), or
  // final/ did not load (missing, damaged, or older than the newest
  // checkpoint, as after a kill between the two). rewrite_final() makes it
  // again, from the network resumed and the checkpoints, without training.
  bool final_outdated() const;
  bool lag_changed() const { return lag_changed_; }
  void rewrite_final();

  // One trainer step and its bookkeeping: the finished episodes' rows are
  // appended to progress.csv, a checkpoint is saved every
  // train.checkpoint_every interactions and a validation runs every
  // train.select_every. Throws TrainingDiverged (the last checkpoint stands)
  // and IoError (a write failed; the last good checkpoint stands).
  void step();
  bool done() const { return trainer_->done(); }
  const std::vector<EpisodeRow>& recent() const { return trainer_->recent(); }
  // Success over the last 100 learner episodes, and after each row of recent().
  double success100() const;
  const std::vector<float>& recent_success100() const { return recent_success100_; }

  // Saves a checkpoint at the current count into checkpoints/.
  void checkpoint();
  // Ends the run: a checkpoint when interrupted, final/, and (not when
  // interrupted) a last validation of the final model.
  void finish(bool interrupted);

  // Validation so far: the best greedy success and where (-1 when none).
  double best_rate() const { return best_rate_; }
  int64_t best_at() const { return best_at_; }

 private:
  Run(RunSetup setup, Config config, uint64_t seed);
  void open_progress(const std::vector<EpisodeRow>& keep);
  void checkpoint_named(int64_t n);
  void save_checkpoint_to(const std::string& target, bool final_model = false);
  // train.ensemble_lag: the staged final/ becomes the ensemble of its network
  // and the newest checkpoint's at least that many interactions older.
  void add_ensemble_member(const std::string& staged);
  void validate_now();
  void say(const std::string& text) const;

  RunSetup setup_;
  Config config_;
  uint64_t seed_ = 0;
  DirLock lock_;
  std::unique_ptr<Trainer> trainer_;
  AppendFile progress_;
  std::string resumed_from_;
  bool lag_changed_ = false;  // a resume changed train.ensemble_lag
  std::vector<int> last100_;
  std::vector<float> recent_success100_;
  int64_t next_checkpoint_ = 0, next_select_ = 0, last_checkpoint_ = -1;
  double best_rate_ = -1;
  int64_t best_at_ = -1, last_validated_ = -1;
};

// Trains setup.dir to the end of `config`'s length, in this process: a new
// run, or the resume of one that holds a checkpoint (a rerun continues it; a
// complete one returns at once). `progress` sees a resumed run once before
// its first step, then the run after every step with finished episodes.
// Returns false when setup.stop ended it (the run is then checkpointed,
// resumable). Used by the sweep and by reproduce.
bool train_run(const Config& config, uint64_t seed, RunSetup setup,
               const std::function<void(const Run&)>& progress = nullptr);

}  // namespace rodcarry
