// `rodcarry sweep FILE.toml --out DIR [--jobs N]`: many trainings with
// statistics across seeds (docs/sweeps.md). Locally it runs N trainings at
// once on threads of this process; under mpirun (or srun) the ranks share the
// jobs. A rerun skips finished jobs and resumes interrupted ones.
#include <thread>

#include "app/commands.h"
#include "app/sweep_runner.h"
#include "core/learn/dqn.h"
#include "core/sim/error.h"

namespace rodcarry {
namespace {

class SweepCommand : public Command {
 public:
  explicit SweepCommand(CLI::App& app)
      : Command(app.add_subcommand(
            "sweep", "train and evaluate many seeds and settings; summary with statistics")) {
    sub_->add_option("file", file_, "the sweep file (TOML; docs/sweeps.md)")
        ->required()
        ->check(non_empty());
    sub_->add_option("--out", out_, "sweep directory (a rerun continues it)")
        ->required()
        ->check(non_empty());
    jobs_opt_ = sub_->add_option(
                        "--jobs", jobs_,
                        "trainings at once on this machine (default: cores / threads per training)")
                    ->check(integer_in(1, 1024));
  }

  int run() override {
    pin_blas_threads();  // before any thread starts: every job's numbers are the
                         // machine's-core-count-free ones
    const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
    if (launched_by_mpi()) {
#ifdef RODCARRY_WITH_MPI
      // Each rank runs one job at a time; its evaluation uses the rank's share of the node's cores.
      const char* local = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
      const int per_node = local ? std::max(1, std::atoi(local)) : 1;
      return run_sweep_mpi(out_, file_, std::max(1, cores / per_node));
#else
      throw InputError(
          "this rodcarry was built without MPI, so it cannot share a sweep over mpirun's ranks; "
          "install "
          "libopenmpi-dev and rebuild (cmake finds it), or run the sweep without mpirun (--jobs "
          "N)");
#endif
    }
    const SweepSpec spec = load_sweep(file_);
    const std::vector<SweepJob> jobs = sweep_jobs(spec);
    DirLock lock = lock_sweep_dir(out_);
    const std::vector<SweepJob> todo = prepare_sweep(out_, spec, jobs);
    // BLAS is pinned to one thread; a training keeps training_threads() busy.
    int per_training = 1;
    for (const auto& j : jobs)
      per_training = std::max(per_training, training_threads(job_config(spec, j).train));
    const int threads = jobs_opt_->count() ? jobs_ : std::max(1, cores / per_training);
    std::printf("[sweep] %zu jobs, %zu to do, %d at once\n", jobs.size(), todo.size(),
                std::min<int>(threads, int(todo.size())));
    std::fflush(stdout);
    const bool complete = todo.empty() || run_sweep_locally(out_, spec, jobs, todo, threads);
    const int missing = write_sweep_summary(out_, spec, jobs);
    if (!complete) {
      std::printf("[sweep] interrupted: %d jobs not finished; rerun the same command to continue\n",
                  missing);
      return 130;
    }
    std::printf("[sweep] complete: %s/summary.csv, summary.json, report.md\n", out_.c_str());
    return 0;
  }

 private:
  std::string file_, out_;
  int jobs_ = 1;
  CLI::Option* jobs_opt_ = nullptr;
};

}  // namespace

std::unique_ptr<Command> make_sweep(CLI::App& app) { return std::make_unique<SweepCommand>(app); }

}  // namespace rodcarry
