#pragma once
// Running a sweep's jobs: on local threads (`--jobs N`) or on MPI ranks
// (`mpirun -np K rodcarry sweep ...`), and the files it ends with
// (summary.csv, summary.json, report.md and its figures). docs/sweeps.md.
#include <string>
#include <vector>

#include "core/learn/sweep.h"
#include "core/sim/files.h"

namespace rodcarry {

// Creates the sweep directory (InputError if it is a file or not writable)
// and locks it: one sweep at a time per directory.
DirLock lock_sweep_dir(const std::string& out);

// The sweep directory, checked and recorded: refuses (InputError)
// one that holds a different sweep unless this one is a superset, and records
// the file (sweep.json, sweep.toml). Returns the jobs still to do.
std::vector<SweepJob> prepare_sweep(const std::string& out, const SweepSpec& spec,
                                    const std::vector<SweepJob>& jobs);

// Runs the jobs on `threads` threads of this process; prints progress.
// Returns false when a stop signal ended it (everything done stays done).
bool run_sweep_locally(const std::string& out, const SweepSpec& spec,
                       const std::vector<SweepJob>& jobs, const std::vector<SweepJob>& todo,
                       int threads);

// Collects every finished job and writes summary.csv, summary.json, report.md
// and the figures. Returns the number of jobs not finished (0: complete).
int write_sweep_summary(const std::string& out, const SweepSpec& spec,
                        const std::vector<SweepJob>& jobs);

// Progress as one line: "3/8 done, 2 running (a 45 %, b 10 %), 3 left, ETA 5 min".
struct RunningJob {
  std::string id;
  double fraction = 0;
};
std::string sweep_progress_line(int done, int total, const std::vector<RunningJob>& running,
                                double eta_seconds);

// A job's progress from its run directory (the last progress.csv row).
double job_fraction(const std::string& out, const SweepSpec& spec, const SweepJob& job);

// True when this process was started by mpirun / srun (the launcher's
// environment variables are set).
bool launched_by_mpi();

#ifdef RODCARRY_WITH_MPI
// The whole sweep under MPI: rank 0 checks the directory, hands jobs out as
// ranks become free and writes the summary; the other ranks run jobs. Every
// rank returns the process's exit status.
int run_sweep_mpi(const std::string& out, const std::string& file, int threads_per_rank);
#endif

}  // namespace rodcarry
