#pragma once
// A training run in its run directory (docs/design.md §7; the directory's
// layout is core/sim/run_dir.h's, its checkpoints core/learn/checkpoint.h's).
// A run of train.members > 1 trains that many independent members side by
// side (core/learn/members.h): a checkpoint directory then holds member<k>/
// (each member's trainer state, as a one-member checkpoint does at its top)
// and, at its top, the model: the members' ensemble. progress.csv holds every
// member's episodes, numbered through the run; "step" counts each member's
// interactions (the members meet, at the same count, at every checkpoint).
// Validation, best/ and final/'s snapshot ensembles: core/learn/run_final.h.
// `rodcarry train`, the app's Session and the sweep all train through Run's
// one loop (advance(), train()), so their run directories are the same.
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/learn/members.h"
#include "core/learn/run_final.h"
#include "core/learn/trainer.h"
#include "core/sim/files.h"
#include "core/sim/run_dir.h"

namespace rodcarry {

struct RunSetup {
  std::string dir;
  // A new run may take a directory that holds a run none of whose
  // checkpoints resumes: one with no checkpoint nor model (killed before its
  // first) is started over in place; any other is moved aside first
  // (core/sim/run_dir.h move_run_aside), never deleted.
  bool force = false;
  // Validation stops between trials when set (signals take effect within a second).
  const std::atomic<bool>* stop = nullptr;
  // Where the run's messages go (validation results, checkpoint fallbacks).
  std::function<void(const std::string&)> say;
};

// "runs/<algo>__<seed>__<yyyymmdd-hhmmss>" (prefix "gui__" for the app: no
// seed), made unique within `root`.
std::string default_run_dir(const std::string& root, const std::string& prefix, Algo algo,
                            uint64_t seed);

// The seed member k (from 0) of a run of seed `seed` trains with: the seed
// itself for member 0, so that a one-member run is member 0 of any larger one.
uint64_t member_seed(uint64_t seed, int k);

class Run {
 public:
  // A new run in setup.dir (created). Throws InputError if it is not empty
  // and holds no run, holds a run (unless setup.force and none of its
  // checkpoints resumes), or is locked.
  static std::unique_ptr<Run> create(const Config& config, uint64_t seed, RunSetup setup);
  // Continues setup.dir from its newest intact checkpoint, with its
  // config.toml changed by `edit` (a resume's --set, --steps). A checkpoint
  // that does not load is skipped for the next older one; a run with none
  // (killed before its first, even before progress.csv) starts over from its
  // run.json seed. Both say so through setup.say. A history that contradicts
  // the checkpoint (progress.csv, run.json) is refused with InputError, and
  // a refused resume leaves no lock file behind.
  static std::unique_ptr<Run> resume(RunSetup setup, const std::function<void(Config&)>& edit);
  ~Run();

  // Member 0's trainer: its envs are the ones shown, its interaction count
  // the run's (every member has the same).
  Trainer& trainer() { return members_[0]; }
  const Trainer& trainer() const { return members_[0]; }
  int members() const { return int(members_.size()); }
  // Member k's trainer: only where no member steps, before the first step()
  // or right after one that met (a checkpoint's or a validation's).
  Trainer& member(int k) { return members_[size_t(k)]; }
  // Interactions of all members together: between steps only before the
  // first or after finish() (the other members may be stepping).
  int64_t total_interactions() const { return members_.total_interactions(); }
  // The episodes written to progress.csv so far (every member's).
  int64_t total_episodes() const { return episodes_; }
  // The run's model now: the members' ensemble (member 0's alone for one),
  // the other members stopped at their next vector step while it is copied
  // (Members::interrupt_chunks; they go on at the next step()).
  LoadedModel model_copy();
  void save_model_to(const std::string& dir);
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

  // One trainer step of member 0 and its bookkeeping (the other members train
  // on their threads meanwhile, at most a few vector steps ahead of it, and
  // all of them meet at every checkpoint and validation): the finished episodes' rows are
  // appended to progress.csv, a checkpoint is saved every
  // train.checkpoint_every interactions and a validation runs every
  // train.select_every. Throws TrainingDiverged (the last checkpoint stands)
  // and IoError (a write failed; the last good checkpoint stands).
  void step();
  bool done() const { return members_.done(); }

  // The training loop's one pass: a step() while the run is not done and
  // setup.stop is not set; else finish() (interrupted when stopped) and
  // false. `rodcarry train`, the sweep (train()) and the app's Session (one
  // pass per frame of its worker) all go through here.
  bool advance();
  // advance() until it returns false, `after_step` seeing the run after
  // every step with finished episodes. Returns false when setup.stop ended it
  // (the run is then checkpointed, resumable).
  bool train(const std::function<void(const Run&)>& after_step = nullptr);
  // Holds (or releases) every member's clock: the app holds it while its
  // training is paused or its policy runs from a placed start, so that
  // wall_time and the time to policy count training only. Holding first
  // ends the chunks of the members running ahead (they go on at the next step()).
  void hold_clock(bool held);
  // The run was ended by setup.stop (an interrupted finish()).
  bool interrupted() const { return interrupted_; }
  // The episodes written to progress.csv in the last step, every member's,
  // numbered through the run: those of the vector steps every member has
  // made, in the order of lockstep (by step, then member).
  const std::vector<EpisodeRow>& recent() const { return recent_; }
  // Success over the last 100 learner episodes, and after each row of recent().
  double success100() const;
  const std::vector<float>& recent_success100() const { return recent_success100_; }

  // Saves a checkpoint at the current count into checkpoints/.
  void checkpoint();
  // Ends the run: a checkpoint when interrupted, final/, and (not when
  // interrupted) a last validation of the final model.
  void finish(bool interrupted);

  // Validation so far: the best greedy success and where (-1 when none).
  double best_rate() const { return selection_.best_rate(); }
  int64_t best_at() const { return selection_.best_at(); }
  // The last validation's verdict (-1: none yet in this process) and where.
  double last_validation() const { return selection_.last_rate(); }
  int64_t last_validated() const { return selection_.last_validated(); }
  // Time to policy (core/sim/run_dir.h PolicyTime): the levels of
  // kPolicyLevels validation has reached so far, as run.json records them.
  const std::vector<PolicyTime>& time_to_policy() const { return record_.time_to_policy; }

 private:
  Run(RunSetup setup, Config config, uint64_t seed);
  // setup.dir holds a run and a new one is to be made there: refused, or
  // (setup.force) started over in place or after moving the old one aside.
  void take_over(const Config& config, uint64_t seed);
  // resume() once setup.dir is locked.
  static std::unique_ptr<Run> resume_locked(RunSetup setup,
                                            const std::function<void(Config&)>& edit);
  // Loads `members` from the newest checkpoint that loads (resumed_from_),
  // saying why each newer one did not; true when the load is exact.
  // InputError when there are checkpoints and none loads.
  bool load_newest_checkpoint(std::vector<std::unique_ptr<Trainer>>& members);
  // A length (--steps, --episodes) shorter than what is trained: InputError.
  void refuse_shorter(const TrainConfig& was) const;
  // Checks `keep` (progress.csv's rows up to the checkpoint) and run.json
  // against the checkpoint resumed; InputError naming the file and values.
  void check_history(const std::vector<EpisodeRow>& rows,
                     const std::vector<EpisodeRow>& keep) const;
  void open_progress(const std::vector<EpisodeRow>& keep);
  void checkpoint_named(int64_t n);
  void save_checkpoint_to(const std::string& target, bool final_model = false);
  // Trainers for every member, fresh (the run's seed and config).
  std::vector<std::unique_ptr<Trainer>> new_members() const;
  // Every member at the count of the one furthest on, and every row written:
  // before a checkpoint, a validation, the end.
  void sync_members();
  // Numbers and writes the rows every member has made so far.
  void emit_rows();
  void validate_now();
  // After a validation: the levels it reached first go into run.json.
  void record_time_to_policy();
  void say(const std::string& text) const;

  RunSetup setup_;
  Config config_;
  uint64_t seed_ = 0;
  DirLock lock_;
  Members members_;
  Selection selection_;
  RunRecord record_;  // run.json as written (none for a run older than run.json: has_record_)
  bool has_record_ = false;
  std::vector<EpisodeRow> recent_;
  bool validate_first_ = false;  // resumed at a validation point
  bool interrupted_ = false;
  bool clock_held_ = false;  // hold_clock()
  int64_t episodes_ = 0;     // rows numbered so far
  AppendFile progress_;
  std::string resumed_from_;
  bool lag_changed_ = false;  // a resume changed train.ensemble_lag
  std::vector<int> last100_;
  std::vector<float> recent_success100_;
  int64_t next_checkpoint_ = 0, next_select_ = 0, last_checkpoint_ = -1;
};

// Trains setup.dir to the end of `config`'s length, in this process (Run::train): a new
// run, or the resume of one that holds a checkpoint (a rerun continues it; a
// complete one returns at once). `progress` sees a resumed run once before
// its first step, then the run after every step with finished episodes.
// Returns false when setup.stop ended it (the run is then checkpointed,
// resumable). Used by the sweep and by reproduce.
bool train_run(const Config& config, uint64_t seed, RunSetup setup,
               const std::function<void(const Run&)>& progress = nullptr);

}  // namespace rodcarry
