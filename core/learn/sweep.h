#pragma once
// Sweeps (docs/sweeps.md): many trainings of one study, each job one
// (config, learner, seed) trained through Run exactly as `rodcarry train` does,
// then evaluated. This file owns the sweep file format, the job list, one job's
// work and the summary statistics; the command (app/cmd_sweep.cpp) runs jobs
// on local threads or on MPI ranks and draws the report.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/sim/config.h"
#include "core/sim/run_dir.h"
#include "core/sim/stats.h"

namespace rodcarry {

// The evaluation every job gets: each combination of starts, σ and p is one cell.
struct SweepEval {
  int trials = 1000;
  uint64_t seed = 7;
  std::vector<StartDistribution> starts = {StartDistribution::Paper};
  std::vector<double> state_noise = {0.0};
  std::vector<double> action_random = {0.0};
};

// One setting of the grid: the overrides that make it, and a name for files.
struct SweepConfig {
  std::string name;               // "base", or "train.n_step=3,train.lr=0.001"
  std::vector<std::string> sets;  // key=value, applied over the base config
};

struct SweepSpec {
  std::string source;             // the file it came from
  std::string base_config;        // an optional config file (resolved path), "" for the defaults
  std::vector<std::string> sets;  // fixed overrides for every job
  std::vector<Algo> learners;
  std::vector<uint64_t> seeds;
  std::vector<SweepConfig> configs;  // the grid's combinations (one "base" without a grid)
  SweepEval eval;
};

// Parses a sweep file; throws InputError (one line, naming the file and key)
// for a malformed file, an unknown key (in the file or in a grid), an empty
// learner or seed list, or a grid value the config refuses.
SweepSpec parse_sweep(const std::string& text, const std::string& source,
                      const std::string& base_dir);
SweepSpec load_sweep(const std::string& path);
// The canonical TOML of a spec (what a sweep directory records).
std::string sweep_toml(const SweepSpec& spec);

struct SweepJob {
  int index = 0;
  const SweepConfig* config = nullptr;
  Algo learner = Algo::Homogeneous;
  uint64_t seed = 1;
  std::string id;  // "<config>/<learner>__<seed>": unique, and the run's path under DIR/runs/
};
std::vector<SweepJob> sweep_jobs(const SweepSpec& spec);
// The resolved config of a job.
Config job_config(const SweepSpec& spec, const SweepJob& job);

// A sweep directory made with `old` may be continued with `now` when its
// evaluation is the same and its jobs are a superset; otherwise the reason.
std::optional<std::string> sweep_mismatch(const SweepSpec& now, const SweepSpec& old);

// When a job's run directory already holds a run whose config.toml differs
// from the job's resolved config (the defaults or the base config changed
// since it was trained): the first difference as config_differences gives it
// ("train.steps = 3000000 (was 2500000)"), and what the user can do. nullopt
// when there is no run yet or they agree.
struct ConfigMismatch {
  std::string difference;
  // "use a new --out for this sweep"; when train.ensemble_lag is all that
  // differs (it shapes only final/), the resume that rebuilds final/.
  std::string remedy;
};
std::optional<ConfigMismatch> job_config_mismatch(const std::string& out, const SweepSpec& spec,
                                                  const SweepJob& job);

// One evaluation cell of a finished job.
struct CellResult {
  StartDistribution starts = StartDistribution::Paper;
  double state_noise = 0, action_random = 0;
  int trials = 0, success = 0;
  double success_rate = 0;
  std::optional<double> delta_q;  // mean over trials (decentralized learners)
};
struct JobResult {
  std::string id;
  int64_t interactions = 0, episodes = 0;
  double train_seconds = 0;  // the run's own wall-clock (progress.csv), not part of summary.csv
  std::string model;         // model_fingerprint of the final/ that was evaluated
  std::vector<CellResult> cells;
  std::vector<PolicyTime> time_to_policy;  // run.json's (core/sim/run_dir.h)
};

// The directory of a job's run.
std::string job_dir(const std::string& out, const SweepJob& job);
// The job's result if it is finished: its result.json matches the spec's
// evaluation and was made from the final/ the run holds now (a final/ rebuilt
// since, by `train --resume DIR --set train.ensemble_lag=N`, is evaluated again).
std::optional<JobResult> finished_job(const std::string& out, const SweepSpec& spec,
                                      const SweepJob& job);

// Trains the job (resuming an interrupted run) and evaluates its final model;
// writes result.json into the run directory. `eval_threads` 0: every core.
// Returns nullopt when `stop` ended it (the run is checkpointed).
struct JobProgress {
  std::atomic<int64_t> interactions{0};
  std::atomic<int64_t> total{0};
};
std::optional<JobResult> run_job(const std::string& out, const SweepSpec& spec, const SweepJob& job,
                                 const std::atomic<bool>* stop, int eval_threads,
                                 JobProgress* progress,
                                 const std::function<void(const std::string&)>& say);

// The statistics of one config × learner × cell across the seeds.
struct SummaryRow {
  std::string config;
  Algo learner = Algo::Homogeneous;
  CellResult cell;  // its setting (starts, σ, p); success_rate is the mean
  std::vector<uint64_t> seeds;
  std::vector<double> rates;  // per seed, in seed order
  Summary success;            // mean, std (n − 1), Student-t 95 % interval, min, max
  uint64_t worst_seed = 0, best_seed = 0;
  std::optional<double> delta_q;  // mean over seeds
  double interactions = 0;        // mean over seeds
  double train_seconds = 0;       // mean over seeds (summary.json and report.md only)
};

// Time to policy of one config × learner across its finished seeds: for each
// of kPolicyLevels, how many seeds' validation reached it, and the
// interactions (all members) and seconds it took those that did.
struct PolicyTimeSummary {
  std::string config;
  Algo learner = Algo::Homogeneous;
  double level = 0;
  int seeds = 0;                     // finished seeds
  std::vector<uint64_t> reached_by;  // the seeds that reached it
  Summary interactions, seconds;     // over reached_by
};
std::vector<PolicyTimeSummary> summarize_time_to_policy(const SweepSpec& spec,
                                                        const std::vector<JobResult>& results);
std::vector<SummaryRow> summarize_sweep(const SweepSpec& spec,
                                        const std::vector<JobResult>& results);

// Learning curves of one config × learner: training success over the last 100
// episodes against interactions, on a common grid, median and quartiles
// across seeds.
struct SweepCurve {
  std::string config;
  Algo learner = Algo::Homogeneous;
  std::vector<float> x, median, q25, q75;
};
std::vector<SweepCurve> sweep_curves(const std::string& out, const SweepSpec& spec,
                                     int points = 60);

// summary.csv: deterministic for a sweep's seeds and configs (no timings), so
// a local and an MPI run of the same sweep give byte-identical files.
std::string summary_csv(const std::vector<SummaryRow>& rows);
std::string summary_json(const SweepSpec& spec, const std::vector<SummaryRow>& rows,
                         const std::vector<JobResult>& results);

}  // namespace rodcarry
