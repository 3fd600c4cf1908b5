#include "app/sweep_runner.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "app/commands.h"
#include "app/report_util.h"
#include "core/sim/active_clock.h"
#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/progress.h"
#include "core/sim/run_dir.h"
#include "ui/plot.h"
#include "ui/scene_view.h"

namespace rodcarry {

namespace fs = std::filesystem;

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string minutes(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 90) return fixed(s, 0) + " s";
  return fixed(s / 60, s < 600 ? 1 : 0) + " min";
}
}  // namespace

bool launched_by_mpi() {
  for (const char* v :
       {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

DirLock lock_sweep_dir(const std::string& out) {
  make_out_dir("--out", out);
  return DirLock(out);
}

std::vector<SweepJob> prepare_sweep(const std::string& out, const SweepSpec& spec,
                                    const std::vector<SweepJob>& jobs) {
  std::error_code ec;
  const fs::path record = fs::path(out) / "sweep.json";
  if (fs::exists(record, ec)) {
    SweepSpec old;
    try {
      const auto j = nlohmann::json::parse(read_file(record.string(), 1 << 22, "sweep record"));
      old = parse_sweep(j.at("text").get<std::string>(), j.at("source").get<std::string>(),
                        j.at("base_dir").get<std::string>());
    } catch (const InputError&) {
      throw;
    } catch (const std::exception&) {
      throw InputError("--out " + out + ": its sweep.json is damaged; use another --out");
    }
    if (auto why = sweep_mismatch(spec, old))
      throw InputError("--out " + out + " holds another sweep (" + old.source + "): " + *why);
  }
  // A run trained under other defaults (an older rodcarry) or another base
  // config would be mixed into the summary: refuse before anything is written.
  for (const auto& job : jobs)
    if (auto why = job_config_mismatch(out, spec, job))
      throw InputError("--out " + out + ": run " + job.id + " was trained with another config (" +
                       why->difference + "); " + why->remedy);
  nlohmann::ordered_json j;
  j["source"] = spec.source;
  j["base_dir"] = fs::path(spec.source).parent_path().string();
  j["text"] = read_file(spec.source, 1 << 20, "sweep");
  write_file_atomically(record.string(), j.dump(1) + "\n");
  write_file_atomically((fs::path(out) / "sweep.toml").string(), sweep_toml(spec));
  std::vector<SweepJob> todo;
  for (const auto& job : jobs)
    if (!finished_job(out, spec, job)) todo.push_back(job);
  return todo;
}

std::string sweep_progress_line(int done, int total, const std::vector<RunningJob>& running,
                                double eta_seconds) {
  std::string s = "[sweep] " + std::to_string(done) + "/" + std::to_string(total) + " done, " +
                  std::to_string(running.size()) + " running";
  if (!running.empty()) {
    s += " (";
    for (size_t i = 0; i < running.size(); ++i)
      s += (i ? ", " : "") + running[i].id + " " + fixed(100 * running[i].fraction, 0) + " %";
    s += ")";
  }
  const int left = total - done - int(running.size());
  s += ", " + std::to_string(std::max(0, left)) + " left, ETA " + minutes(eta_seconds);
  return s;
}

double job_fraction(const std::string& out, const SweepSpec& spec, const SweepJob& job) {
  const auto last = last_progress_row(run_progress_path(job_dir(out, job)));
  if (!last) return 0;
  const double step = double(last->step);
  const double total = double(job_config(spec, job).train.steps);
  return total > 0 ? std::clamp(step / total, 0.0, 1.0) : 0;
}

bool run_sweep_locally(const std::string& out, const SweepSpec& spec,
                       const std::vector<SweepJob>& jobs, const std::vector<SweepJob>& todo,
                       int threads) {
  std::atomic<bool>& stop = stop_requested();
  const int n = int(todo.size());
  threads = std::max(1, std::min(threads, n));
  const int eval_threads = std::max(1, int(std::thread::hardware_concurrency()) / threads);
  std::vector<JobProgress> progress(size_t(std::max(1, n)));
  std::vector<int> state(size_t(std::max(1, n)), 0);  // 0 waiting, 1 running, 2 done, 3 stopped
  std::mutex mutex;
  std::atomic<int> next{0};
  std::string error;
  int finished = 0;
  const bool tty = isatty(fileno(stdout));
  auto say = [&](const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex);
    std::printf("%s[sweep] %s\n", tty ? "\r\033[K" : "", text.c_str());
    std::fflush(stdout);
  };
  auto worker = [&] {
    for (;;) {
      const int k = next.fetch_add(1);
      if (k >= n || stop) return;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error.empty()) return;
        state[size_t(k)] = 1;
      }
      try {
        const auto r =
            run_job(out, spec, todo[size_t(k)], &stop, eval_threads, &progress[size_t(k)], say);
        std::lock_guard<std::mutex> lock(mutex);
        state[size_t(k)] = r ? 2 : 3;
        if (r) ++finished;
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        state[size_t(k)] = 3;
        if (error.empty()) error = todo[size_t(k)].id + ": " + e.what();
        stop = true;  // the other jobs checkpoint and stop
      }
    }
  };
  // The ETA's rate leaves out the seconds the process spent stopped (Ctrl-Z,
  // SIGSTOP): what the sweep does while it runs.
  const RunRate rate;
  const int done_before = int(jobs.size()) - n;
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
  double last = now_s() - (tty ? 1.0 : 25.0);  // the first line once the jobs have started
  for (;;) {
    bool all = true;
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (int k = 0; k < n; ++k)
        all = all && (state[size_t(k)] >= 2 || (stop && state[size_t(k)] == 0));
    }
    if (all) break;
    const double now = now_s();
    if (now - last >= (tty ? 1.0 : 30.0)) {
      last = now;
      std::vector<RunningJob> running;
      double remaining_work = 0;
      int done = done_before;
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (int k = 0; k < n; ++k) {
          const auto& p = progress[size_t(k)];
          const double f =
              p.total > 0 ? std::min(1.0, double(p.interactions) / double(p.total)) : 0.0;
          if (state[size_t(k)] == 1) running.push_back({todo[size_t(k)].id, f});
          if (state[size_t(k)] == 2)
            ++done;
          else
            remaining_work += 1 - (state[size_t(k)] == 1 ? f : 0.0);
        }
      }
      // ETA from the work done so far in this process: jobs finished plus
      // the running ones' fractions.
      double work_done = finished;
      for (const auto& r : running) work_done += r.fraction;
      // Throughput so far (jobs per second, all threads together) over what is left.
      const double eta = rate.eta(work_done, remaining_work, 0.02);
      const std::string line =
          sweep_progress_line(done, int(jobs.size()), running, running.empty() ? NAN : eta);
      std::lock_guard<std::mutex> lock(mutex);
      std::printf("%s%s%s", tty ? "\r\033[K" : "", line.c_str(), tty ? "" : "\n");
      std::fflush(stdout);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (auto& t : pool) t.join();
  if (tty) std::printf("\n");
  if (!error.empty()) throw IoError("sweep job " + error);
  return !stop;
}

namespace {

std::string cell_name(const CellResult& c) {
  std::string s = std::string(name_of(c.starts)) + " starts";
  if (c.state_noise > 0) s += ", σ " + fixed(c.state_noise, 2);
  if (c.action_random > 0) s += ", p " + fixed(c.action_random, 2);
  return s;
}

const ImU32 kConfigColors[] = {IM_COL32(38, 110, 220, 255), IM_COL32(232, 118, 28, 255),
                               IM_COL32(40, 150, 70, 255),  IM_COL32(150, 60, 170, 255),
                               IM_COL32(200, 40, 60, 255),  IM_COL32(20, 150, 160, 255),
                               IM_COL32(120, 100, 40, 255), IM_COL32(90, 90, 90, 255)};

// The sweep file as seen from the directory `out` (reproduce's names
// ../reproduce_sweep.toml, its OUT's copy, not an absolute path), or as given
// when no relative path leads there.
std::string sweep_file_from(const std::string& out, const SweepSpec& spec) {
  std::error_code ec;
  const fs::path rel = fs::relative(fs::absolute(spec.source), fs::absolute(out), ec);
  return ec || rel.empty() ? spec.source : rel.string();
}

}  // namespace

int write_sweep_summary(const std::string& out, const SweepSpec& spec,
                        const std::vector<SweepJob>& jobs) {
  std::vector<JobResult> results;
  for (const auto& job : jobs)
    if (auto r = finished_job(out, spec, job)) results.push_back(*r);
  const int missing = int(jobs.size() - results.size());
  const auto rows = summarize_sweep(spec, results);
  write_file_atomically((fs::path(out) / "summary.csv").string(), summary_csv(rows));
  SweepSpec seen = spec;  // summary.json names the sweep file as report.md does
  seen.source = sweep_file_from(out, spec);
  write_file_atomically((fs::path(out) / "summary.json").string(),
                        summary_json(seen, rows, results));
  // Learning curves: one figure per learner, one colour per config.
  const auto curves = sweep_curves(out, spec);
  std::vector<std::string> figures;
  for (Algo a : spec.learners) {
    std::vector<ui::Series> series;
    size_t k = 0;
    for (const auto& c : curves) {
      if (c.learner != a) continue;
      ui::Series s;
      s.label = spec.configs.size() > 1 ? c.config : std::string(name_of(a));
      s.x = c.x;
      s.y = c.median;
      s.lo = c.q25;
      s.hi = c.q75;
      s.color = kConfigColors[k++ % 8];
      series.push_back(s);
    }
    if (series.empty()) continue;
    const std::string name = std::string("fig_learning_") + name_of(a) + ".png";
    write_figure((fs::path(out) / name).string(), 1100, 520, [&] {
      ui::PlotOptions o;
      o.title = std::string(name_of(a)) +
                ": training success over the last 100 episodes (median of " +
                std::to_string(spec.seeds.size()) + " seeds, band: interquartile range)";
      o.x_label = "interactions";
      o.fixed_y = true;
      ImDrawList* dl = ImGui::GetBackgroundDrawList();
      dl->AddRectFilled(ImVec2(0, 0), ImVec2(1100, 520), ui::colors::kBackground);
      ui::draw_plot(dl, ImVec2(8, 8), ImVec2(1092, 512), series, o);
    });
    figures.push_back(name);
  }
  // report.md
  std::ostringstream r;
  char date[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  r << "# Sweep " << sweep_file_from(out, spec) << "\n\n";
  r << "Written by `rodcarry sweep` on " << date << " (" << machine_description() << ").\n\n";
  r << "- Learners: ";
  for (size_t i = 0; i < spec.learners.size(); ++i)
    r << (i ? ", " : "") << name_of(spec.learners[i]);
  r << "; seeds: ";
  for (size_t i = 0; i < spec.seeds.size(); ++i) r << (i ? ", " : "") << spec.seeds[i];
  r << "; configs: " << spec.configs.size() << " (" << jobs.size() << " jobs";
  if (missing) r << ", " << missing << " not finished: the figures below cover the finished ones";
  r << ").\n";
  if (!spec.sets.empty()) {
    r << "- Every job: ";
    for (size_t i = 0; i < spec.sets.size(); ++i)
      r << (i ? ", " : "") << "`" << spec.sets[i] << "`";
    r << ".\n";
  }
  r << "- Evaluation of each final model: " << spec.eval.trials << " greedy trials, seed "
    << spec.eval.seed << " (the same starts for every job).\n";
  r << "- Statistics across seeds: mean, sample standard deviation (n − 1), and the 95 % interval "
       "of the mean from "
       "Student's t with n − 1 degrees of freedom. With few seeds the interval is wide by design: "
       "it is about the "
       "learner, not one run.\n\n";
  r << "## Summary\n\n| config | learner | evaluation | seeds | mean success | std | 95 % interval "
       "(t) | worst (seed) | "
       "best (seed) | mean ΔQ | mean interactions (all members) | mean wall-clock "
       "|\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : rows)
    r << "| " << row.config << " | " << name_of(row.learner) << " | " << cell_name(row.cell)
      << " | " << row.seeds.size() << " | " << fixed(row.success.mean, 3) << " | "
      << fixed(row.success.std, 3) << " | " << fixed(row.success.ci95.lo, 3) << " – "
      << fixed(row.success.ci95.hi, 3) << " | " << fixed(row.success.min, 3) << " ("
      << row.worst_seed << ") | " << fixed(row.success.max, 3) << " (" << row.best_seed << ") | "
      << (row.delta_q ? fixed(*row.delta_q, 2) : "—") << " | " << fixed(row.interactions / 1e6, 2)
      << " M | " << minutes(row.train_seconds) << " |\n";
  const auto times = summarize_time_to_policy(spec, results);
  if (!times.empty()) {
    r << "\n## Time to policy\n\nWhen each run's validation (train.select_every, on "
         "train.select_trials starts) first reached a success rate: interactions of all "
         "members together, and minutes of training (validation included). Mean and 95 % "
         "interval (t) over the seeds that reached it.\n\n"
         "| config | learner | level | reached | mean interactions | 95 % interval | worst | "
         "mean wall-clock | 95 % interval | worst |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& s : times) {
      r << "| " << s.config << " | " << name_of(s.learner) << " | " << fixed(s.level, 2) << " | "
        << s.reached_by.size() << " / " << s.seeds << " | ";
      if (s.reached_by.empty()) {
        r << "— | — | — | — | — | — |\n";
        continue;
      }
      r << fixed(s.interactions.mean / 1e6, 2) << " M | " << fixed(s.interactions.ci95.lo / 1e6, 2)
        << " – " << fixed(s.interactions.ci95.hi / 1e6, 2) << " M | "
        << fixed(s.interactions.max / 1e6, 2) << " M | " << minutes(s.seconds.mean) << " | "
        << minutes(s.seconds.ci95.lo) << " – " << minutes(s.seconds.ci95.hi) << " | "
        << minutes(s.seconds.max) << " |\n";
    }
  }
  r << "\n## Per seed\n\n";
  for (const auto& c : spec.configs)
    for (Algo a : spec.learners) {
      r << "### " << c.name << ", " << name_of(a) << "\n\n| seed |";
      std::vector<CellResult> cells;
      for (const auto& res : results)
        if (res.id.rfind(c.name + "/" + name_of(a) + "__", 0) == 0) {
          cells = res.cells;
          break;
        }
      for (const auto& cell : cells) r << " " << cell_name(cell) << " |";
      r << " interactions (all members) | episodes | wall-clock |\n|---|";
      for (size_t i = 0; i < cells.size(); ++i) r << "---|";
      r << "---|---|---|\n";
      for (uint64_t seed : spec.seeds) {
        const std::string id = c.name + "/" + name_of(a) + "__" + std::to_string(seed);
        const JobResult* res = nullptr;
        for (const auto& x : results)
          if (x.id == id) res = &x;
        r << "| " << seed << " |";
        if (!res) {
          for (size_t i = 0; i < cells.size(); ++i) r << " (not finished) |";
          r << " | | |\n";
          continue;
        }
        for (const auto& cell : res->cells) r << " " << fixed(cell.success_rate, 3) << " |";
        r << " " << res->interactions << " | " << res->episodes << " | "
          << minutes(res->train_seconds) << " |\n";
      }
      r << "\n";
    }
  if (!figures.empty()) {
    r << "## Learning curves\n\n";
    for (const auto& f : figures) r << "![" << f << "](" << f << ")\n\n";
  }
  r << "Files: `summary.csv` (one row per config × learner × evaluation; no timings, so a run is "
       "byte for byte "
       "reproducible), `summary.json` (the same with every seed's value and the timings), "
       "`runs/<config>/<learner>__<seed>/` "
       "(each job's run directory and `result.json`).\n";
  write_file_atomically((fs::path(out) / "report.md").string(), r.str());
  return missing;
}

}  // namespace rodcarry
