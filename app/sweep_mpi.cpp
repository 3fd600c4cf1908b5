// `mpirun -np K rodcarry sweep FILE --out DIR`: rank 0 checks DIR, hands the
// jobs out one at a time as ranks become free and writes the summary; every
// other rank trains and evaluates the jobs it is given, in DIR on a shared
// filesystem. A job's result does not depend on which rank ran it (every
// training is deterministic for its config and seed), so the summary is the
// same as a local run's. Waiting ranks poll and sleep rather than block in
// MPI, whose blocking calls spin on a core.
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "app/commands.h"
#include "app/sweep_runner.h"
#include "core/sim/active_clock.h"
#include "core/sim/error.h"
#include "core/sim/files.h"

namespace rodcarry {

namespace {
constexpr int kTagJob = 1, kTagDone = 2;
constexpr int kStopJob = -1;
enum Status { kOk = 0, kStopped = 1, kFailed = 2 };

void nap() { std::this_thread::sleep_for(std::chrono::milliseconds(25)); }

// Waits (polling) for a message with `tag` from `source`; false when none
// came and `give_up` says so.
template <class GiveUp>
bool wait_for(int source, int tag, MPI_Status* status, GiveUp give_up) {
  for (;;) {
    int flag = 0;
    MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, status);
    if (flag) return true;
    if (give_up()) return false;
    nap();
  }
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

int run_sweep_mpi(const std::string& out, const std::string& file, int threads_per_rank) {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  std::atomic<bool>& stop = stop_requested();

  // Every rank reads the sweep; rank 0 checks and records the directory.
  int status = 0;
  std::string message;
  SweepSpec spec;
  std::vector<SweepJob> jobs, todo;
  DirLock lock;
  try {
    spec = load_sweep(file);
    jobs = sweep_jobs(spec);
    if (rank == 0) {
      lock = lock_sweep_dir(out);
      todo = prepare_sweep(out, spec, jobs);
    }
  } catch (const InputError& e) {
    status = 2, message = e.what();
  } catch (const std::exception& e) {
    status = 1, message = e.what();
  }
  // One line for the user, not one per rank: the lowest rank with a message
  // prints it (rank 0 when every rank read the same bad file).
  int speaker = message.empty() ? size : rank;
  MPI_Allreduce(MPI_IN_PLACE, &status, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &speaker, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (status != 0) {
    if (rank == speaker) std::fprintf(stderr, "rodcarry: %s\n", message.c_str());
    MPI_Finalize();
    return status;
  }
  const int eval_threads = std::max(1, threads_per_rank);
  int code = 0;
  if (rank == 0) {
    std::printf("[sweep] %zu jobs, %zu to do, on %d MPI ranks (%d running jobs)\n", jobs.size(),
                todo.size(), size, std::max(1, size - 1));
    std::fflush(stdout);
    bool ok = true;
    if (size == 1) {
      ok = run_sweep_locally(out, spec, jobs, todo, threads_per_rank);
    } else {
      std::vector<int> running(size_t(size), -2);  // per rank: todo index, -2 idle
      size_t next = 0;
      int active = 0, finished = 0;
      std::string error;
      const RunRate rate;  // the ETA's pace, without the seconds this process was stopped
      double last = -1e9;
      for (;;) {
        for (int r = 1; r < size && next < todo.size() && !stop && error.empty(); ++r)
          if (running[size_t(r)] == -2) {
            int k = todo[next++].index;  // an index into the full job list: every rank has it
            MPI_Send(&k, 1, MPI_INT, r, kTagJob, MPI_COMM_WORLD);
            running[size_t(r)] = k;
            ++active;
          }
        if (active == 0) break;
        MPI_Status st;
        int flag = 0;
        MPI_Iprobe(MPI_ANY_SOURCE, kTagDone, MPI_COMM_WORLD, &flag, &st);
        if (flag) {
          int done[2];
          MPI_Recv(done, 2, MPI_INT, st.MPI_SOURCE, kTagDone, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          running[size_t(st.MPI_SOURCE)] = -2;
          --active;
          if (done[1] == kOk) ++finished;
          if (done[1] == kFailed && error.empty()) error = jobs[size_t(done[0])].id;
          if (done[1] == kStopped) stop = true;
          continue;
        }
        const double now = now_s();
        if (now - last >= 30) {
          last = now;
          std::vector<RunningJob> rj;
          double work = finished;
          for (int r = 1; r < size; ++r)
            if (running[size_t(r)] >= 0) {
              const SweepJob& j = jobs[size_t(running[size_t(r)])];
              rj.push_back({j.id + " on rank " + std::to_string(r), job_fraction(out, spec, j)});
              work += rj.back().fraction;
            }
          const double left = double(todo.size()) - work;
          const double eta = rate.eta(work, left, 0.02);
          std::printf("%s\n", sweep_progress_line(int(jobs.size() - todo.size()) + finished,
                                                  int(jobs.size()), rj, eta)
                                  .c_str());
          std::fflush(stdout);
        }
        nap();
      }
      for (int r = 1; r < size; ++r) {
        int k = kStopJob;
        MPI_Send(&k, 1, MPI_INT, r, kTagJob, MPI_COMM_WORLD);
      }
      if (!error.empty()) {
        std::fprintf(stderr,
                     "rodcarry: sweep job %s failed (its rank printed why); rerun to continue\n",
                     error.c_str());
        code = 1;
      }
      ok = !stop;
    }
    const int missing = write_sweep_summary(out, spec, jobs);
    if (code == 0 && !ok) {
      std::printf("[sweep] interrupted: %d jobs not finished; rerun the same command to continue\n",
                  missing);
      code = 130;
    } else if (code == 0) {
      std::printf("[sweep] complete: %s/summary.csv, summary.json, report.md\n", out.c_str());
    }
  } else {
    // A worker: run what rank 0 sends until it says stop.
    for (;;) {
      MPI_Status st;
      wait_for(0, kTagJob, &st, [] { return false; });
      int k = 0;
      MPI_Recv(&k, 1, MPI_INT, 0, kTagJob, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (k == kStopJob) break;
      int done[2] = {k, kOk};
      try {
        const auto say = [rank](const std::string& text) {
          std::printf("[rank %d] %s\n", rank, text.c_str());
          std::fflush(stdout);
        };
        if (k < 0 || size_t(k) >= jobs.size())
          throw std::runtime_error("rank 0 sent job " + std::to_string(k));
        const auto r = run_job(out, spec, jobs[size_t(k)], &stop, eval_threads, nullptr, say);
        done[1] = r ? kOk : kStopped;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "rodcarry: rank %d: %s\n", rank, e.what());
        done[1] = kFailed;
      }
      MPI_Send(done, 2, MPI_INT, 0, kTagDone, MPI_COMM_WORLD);
    }
  }
  MPI_Finalize();
  return code;
}

}  // namespace rodcarry
