#pragma once
// A run directory (docs/design.md §7), the one owner of its layout: every
// path in it, which of its folders are checkpoints, its run.json, what
// --out may take and what a model path names. Train (core/learn/run.h), the
// app, the sweep, reproduce and the UI's run browser go through here;
// progress.csv's rows are core/sim/progress.h's, checkpoints' contents
// core/learn/checkpoint.h's. No LibTorch: the UI and the sim library use it.
//   run.json         written first: the format marker, the seed and algorithm
//   config.toml      the fully resolved config
//   progress.csv     one row per learner episode
//   checkpoints/step_<N>/, final/   models; with trainer.json, resumable
//   best/            the best model on validation starts, with selection.json
//   lock             held (flock) by the process that trains in it
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/sim/progress.h"

namespace rodcarry {

// run.json's "format": what this build writes and reads.
constexpr int kRunFormat = 1;

std::string run_json_path(const std::string& dir);
std::string run_config_path(const std::string& dir);
std::string run_progress_path(const std::string& dir);
std::string run_checkpoints_dir(const std::string& dir);
std::string run_checkpoint_dir(const std::string& dir, int64_t interactions);
std::string run_final_dir(const std::string& dir);
std::string run_best_dir(const std::string& dir);
std::string run_selection_path(const std::string& dir);  // best/selection.json
// Where member k's trainer state is in checkpoint `cp` of a run of `members`
// members: at its top for one member, in member<k+1>/ for more.
std::string member_dir(const std::string& cp, size_t k, size_t members);

// Time to policy: when a run's validation (train.select_every) first reached
// a success rate, in interactions of all members together and seconds of
// training (progress.csv's wall_time). Recorded for each of kPolicyLevels.
struct PolicyTime {
  double level = 0;          // the success rate reached (one of kPolicyLevels)
  int64_t interactions = 0;  // every member's, at that validation
  double seconds = 0;        // of training, when the validation gave its verdict
  double validation = 0;     // the validation's success rate (>= level)
};
inline constexpr double kPolicyLevels[] = {0.90, 0.95};

// run.json.
struct RunRecord {
  int format = kRunFormat;
  uint64_t seed = 0;
  std::string algo;
  int members = 1;
  std::vector<uint64_t> member_seeds;      // written when members > 1
  std::vector<PolicyTime> time_to_policy;  // the levels reached so far, in order
};
void write_run_record(const std::string& dir, const RunRecord& r);
// std::nullopt when there is no run.json; InputError naming the file when it
// does not read (damaged, not rodcarry's: no "seed" and "algo", or of
// another format; one without "format" predates the marker and is format 1).
std::optional<RunRecord> read_run_record(const std::string& dir);

// What a directory given as --out or --resume is.
enum class DirKind {
  Missing,  // does not exist
  Empty,    // an empty directory
  Run,      // a run rodcarry wrote: run.json, or (runs older than run.json) config.toml and
            // progress.csv
  Other     // anything else: a file, or a directory of other things
};
DirKind dir_kind(const std::string& dir);
bool is_run_dir(const std::string& dir);

// --out `dir` (as `flag`) made ready to be written: created if missing.
// InputError (exit 2) when it is a file, the file system's root, not
// writable, or cannot be created.
void make_out_dir(const std::string& flag, const std::string& dir);
// Moves run directory `dir` aside, to `dir`.replaced-<yyyymmdd-hhmmss> (made
// unique), and returns where it went. IoError when the rename fails.
std::string move_run_aside(const std::string& dir);

// A checkpoint folder: checkpoints/step_<N>/ or final/.
struct CheckpointDir {
  std::string path;
  bool final = false;          // final/
  int64_t interactions = -1;   // trainer.json's (member 1's), else step_<N>'s N (final/: -1)
  bool trainer_state = false;  // holds trainer.json (at its top or in member1/): resumable
  bool model = false;          // holds model.json
};
// Every step_<N>/ (temporaries skipped) and final/, newest first; at equal
// counts final/ (written last) before its step_<N>. final/ only when it
// holds trainer state (a model alone there is no checkpoint).
std::vector<CheckpointDir> list_checkpoints(const std::string& dir);
// The interactions a checkpoint's trainer.json records (member 1's), -1 when unreadable.
int64_t checkpoint_interactions(const std::string& cp);
// checkpoints/step_<N>/ that hold a model, oldest first.
std::vector<CheckpointDir> model_checkpoints(const std::string& dir);
// The newest of them, "" when none.
std::string newest_model_checkpoint(const std::string& dir);

// The model directory `path` names: a model directory (model.json), a
// checkpoint, or a run directory's final/. InputError naming the path
// otherwise; for a run whose final/ does not exist yet (it is training, or
// was stopped before its end), one that says so and names its newest
// checkpoint.
std::string resolve_model_path(const std::string& path);

// progress.csv's rows (core/sim/progress.h); none when there is no
// progress.csv yet (a run stopped as it began).
std::vector<EpisodeRow> read_run_progress(const std::string& dir);

// Run directories below `root`, `depth` levels down (a sweep's
// runs/<config>/<job>/ is depth 2), in name order.
std::vector<std::string> runs_below(const std::string& root, int depth);

}  // namespace rodcarry
