// `rodcarry reproduce --out DIR [--budget quick|full] [--seeds N] [--trials N]`:
// every table and figure of the paper beside this project's numbers, in
// DIR/report.md (docs/design.md §5–6). quick: the one-training models
// (assets/models/index.toml, [one_training]) and their recorded training runs,
// 200 trials per cell. full: trains the three learners
// from scratch (default profile) in this process, as a sweep of N seeds in
// DIR/sweep/ (so every headline number gets its interval across seeds), then
// 1000 trials per cell. Evaluated cells are cached in DIR/cells/ and trainings
// resume, so a rerun continues what is missing.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <sstream>

#include "app/commands.h"
#include "app/report_util.h"
#include "app/reproduce/cells.h"
#include "app/reproduce/paper.h"
#include "app/reproduce/runs.h"
#include "app/sweep_runner.h"
#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/sim/assets.h"
#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/presets.h"
#include "core/sim/progress.h"
#include "core/sim/run_dir.h"
#include "core/sim/stats.h"
#include "ui/report_figures.h"
#include "ui/scene_view.h"
#include "ui/trajectory_figure.h"

namespace rodcarry {
namespace {

namespace fs = std::filesystem;
using reproduce::across;
using reproduce::Cell;
using reproduce::CellKey;
using reproduce::SeedRun;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string f1(double v) { return fixed(v, 1); }
std::string f2(double v) { return fixed(v, 2); }

class Reproduce {
 public:
  Reproduce(std::string out, bool full, int seeds, int trials)
      : out_(std::move(out)),
        full_(full),
        seeds_(seeds),
        trials_(trials > 0 ? trials
                : full     ? 1000
                           : 200) {}

  int run() {
    const double t_start = now_s();
    std::error_code ec;
    fs::create_directories(fs::path(out_) / "cells", ec);
    if (full_) {
      if (!train_all()) {
        std::printf("reproduce: interrupted; rerun the same command to continue\n");
        return 130;
      }
    }
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < seeds_; ++k) {
        SeedRun r;
        r.seed = uint64_t(k + 1);
        r.root = full_ ? (fs::path(out_) / "sweep" / "runs" / "base" /
                          (std::string(paper::kLearners[a]) + "__" + std::to_string(k + 1)))
                             .string()
                       : shipped_model(Algo(a), ModelRole::OneTraining);
        (void)load_model(r.root);  // a missing or bad model: exit 2 before any work
        runs_[a].push_back(r);
      }
    }
    const double t_eval = now_s();
    reproduce::CellCache cache((fs::path(out_) / "cells").string(), trials_, 7, task_);
    for (int a = 0; a < 3; ++a)
      for (auto& r : runs_[a]) evaluate_run(cache, a, r);
    cross_play(cache);
    timings_.push_back({"evaluation (" + std::to_string(cache.run()) + " cells run, " +
                            std::to_string(cache.cached()) + " from the cache, " +
                            std::to_string(trials_) + " trials each)",
                        now_s() - t_eval});
    const double t_fig = now_s();
    figures();
    timings_.push_back({"figures", now_s() - t_fig});
    timings_.push_back({"total", now_s() - t_start});
    results_.full = full_, results_.seeds = seeds_, results_.trials = trials_;
    reproduce::write_report(out_, results_);
    std::printf("wrote %s/report.md (%.0f s)\n", out_.c_str(), now_s() - t_start);
    return 0;
  }

 private:
  // --- training (full): a sweep of the default profile, in this process ----
  bool train_all() {
    const fs::path dir = fs::path(out_) / "sweep";
    const std::string file = (fs::path(out_) / "reproduce_sweep.toml").string();
    std::string text =
        "# The trainings of `rodcarry reproduce --budget full`: the default profile, three "
        "learners, seeds 1 to " +
        std::to_string(seeds_) +
        ".\nlearners = [\"homogeneous\", \"heterogeneous\", \"centralized\"]\nseeds = { from = 1, "
        "to = " +
        std::to_string(seeds_) +
        " }\n\n[eval]\ntrials = 1000\nseed = 7\nstarts = [\"paper\", \"any\"]\n";
    write_file_atomically(file, text);
    const SweepSpec spec = load_sweep(file);
    const auto jobs = sweep_jobs(spec);
    DirLock lock = lock_sweep_dir(dir.string());
    const auto todo = prepare_sweep(dir.string(), spec, jobs);
    Config def;
    int per_training = 1;  // threads one training keeps busy (train.members of them, say)
    for (const auto& job : jobs)
      per_training = std::max(per_training, training_threads(job_config(spec, job).train));
    const int at_once = std::max(1, int(std::thread::hardware_concurrency()) / per_training);
    // A job left to do may need its evaluation only (its training complete,
    // its final/ rebuilt or not yet evaluated): say which, so that the time
    // below is not read as trainings.
    size_t to_train = 0;
    for (const auto& job : todo) {
      bool trained = false;
      try {
        trained = load_model(job_dir(dir.string(), job)).meta.interactions >=
                  job_config(spec, job).train.steps;
      } catch (const InputError&) {
      }
      to_train += trained ? 0 : 1;
    }
    results_.trained_here = to_train, results_.runs_total = jobs.size();
    results_.trained_at_once = at_once, results_.threads_per_training = per_training;
    std::printf(
        "[train] %zu trainings of %lld interactions each (%zu to train, %zu more to evaluate), %d "
        "at once; the sweep is in %s\n",
        jobs.size(), (long long)def.train.steps, to_train, todo.size() - to_train, at_once,
        dir.c_str());
    std::fflush(stdout);
    const double t0 = now_s();
    const bool ok = todo.empty() || run_sweep_locally(dir.string(), spec, jobs, todo, at_once);
    write_sweep_summary(dir.string(), spec, jobs);
    timings_.push_back(
        {todo.empty()
             ? std::string("training (none left: every run was complete and evaluated)")
             : "training and the sweep's evaluation (" + std::to_string(to_train) +
                   " runs trained, " + std::to_string(todo.size() - to_train) +
                   " trained before and evaluated, " + std::to_string(at_once) + " at a time)",
         now_s() - t0});
    return ok;
  }

  // --- evaluation -------------------------------------------------------
  // "final", "best", or the saved checkpoint nearest to N interactions ("step_N").
  static std::string version_path(const std::string& root, const std::string& version) {
    if (version == "final") return run_final_dir(root);
    std::error_code ec;
    if (version == "best")
      return fs::exists(fs::path(run_best_dir(root)) / "model.json", ec) ? run_best_dir(root) : "";
    const int64_t want = std::atoll(version.c_str() + 5);
    std::string best;
    int64_t dist = INT64_MAX;
    for (const CheckpointDir& c : model_checkpoints(root)) {
      const int64_t s = std::atoll(fs::path(c.path).filename().string().c_str() + 5);
      if (std::llabs(s - want) < dist) dist = std::llabs(s - want), best = c.path;
    }
    return best;
  }

  void evaluate_run(reproduce::CellCache& cache, int a, SeedRun& r) {
    const std::string tag =
        std::string(paper::kLearners[a]) + (full_ ? "_s" + std::to_string(r.seed) : "_shipped");
    auto cell = [&](const std::string& version, StartDistribution d, double sigma, double p,
                    bool presets = false) {
      const std::string model = version_path(r.root, version);
      if (model.empty()) return Cell{};
      return cache.get(
          {model, tag + "_" + fs::path(model).filename().string(), d, sigma, p, presets, "", 0});
    };
    for (int i = 0; i <= 5; ++i) r.noise[i] = cell("final", StartDistribution::Paper, 0.1 * i, 0);
    r.random[0] = r.noise[0];
    for (int i = 1; i <= 5; ++i) r.random[i] = cell("final", StartDistribution::Paper, 0, 0.1 * i);
    r.cases = cell("final", StartDistribution::Paper, 0, 0, true);
    for (int i = 0; i <= 5; ++i) r.any_noise[i] = cell("final", StartDistribution::Any, 0.1 * i, 0);
    r.any_random[0] = r.any_noise[0];
    for (int i = 1; i <= 5; ++i)
      r.any_random[i] = cell("final", StartDistribution::Any, 0, 0.1 * i);
    if (a < 2) r.early = cell("step_1000000", StartDistribution::Paper, 0, 0);
    r.best = cell("best", StartDistribution::Paper, 0, 0);
    const std::string b = version_path(r.root, "best");
    if (!b.empty()) r.best_at = load_model(b).meta.interactions;
    r.progress = read_progress(run_progress_path(r.root));
    if (!r.progress.empty()) {
      // Every member's: a run of train.members trainings has that many times its steps.
      try {
        r.trainings = std::max(1, load_model(version_path(r.root, "final")).meta.trainings);
      } catch (const InputError&) {
      }
      r.interactions = r.progress.back().step * r.trainings;
      r.episodes = int64_t(r.progress.size());
      r.seconds = r.progress.back().wall_time;
      r.last100 = windowed_success(r.progress).back();
    }
  }

  // --- cross-play: each learner's default model and the scripted controller
  // as robot 1 × robot 2, and each with a random or ε-noisy partner -------
  void cross_play(reproduce::CellCache& cache) {
    reproduce::CrossPlay& x = results_.cross_play;
    std::vector<std::string> controllers;
    for (int a = 0; a < 3; ++a) {
      controllers.push_back(shipped_model(Algo(a), ModelRole::Default));
      x.rows.push_back(paper::kLearners[a]);
    }
    controllers.push_back("scripted");
    x.rows.push_back("scripted");
    x.models = controllers;
    x.pairs = int(controllers.size());
    x.columns = x.rows;
    char eps[48];
    std::snprintf(eps, sizeof eps, "ε = %.1f", x.epsilon);
    x.columns.push_back("random");
    x.columns.push_back(std::string("itself, ") + eps);
    x.columns.push_back(std::string("scripted, ") + eps);
    const StartDistribution any = StartDistribution::Any;
    for (size_t i = 0; i < controllers.size(); ++i) {
      const std::string tag = "xplay_" + x.rows[i];
      x.own.push_back(cache.get({controllers[i], tag, any, 0, 0, false, "", 0}));
      std::vector<Cell> row;
      for (size_t j = 0; j < controllers.size(); ++j)
        row.push_back(cache.get(
            {controllers[i], tag + "_with_" + x.rows[j], any, 0, 0, false, controllers[j], 0}));
      row.push_back(
          cache.get({controllers[i], tag + "_with_random", any, 0, 0, false, "random", 0}));
      row.push_back(
          cache.get({controllers[i], tag + "_with_itself", any, 0, 0, false, "same", x.epsilon}));
      row.push_back(cache.get(
          {controllers[i], tag + "_with_noisy_scripted", any, 0, 0, false, "scripted", x.epsilon}));
      x.cells.push_back(std::move(row));
    }
  }

  // --- figures ----------------------------------------------------------
  void png(const std::string& name, int w, int h, const std::function<void()>& draw) {
    write_figure((fs::path(out_) / name).string(), w, h, draw);
  }

  void figures() {
    // Fig. 4: averaged total reward per episode (seed 1).
    std::vector<ui::RewardCurve> reward;
    for (int a = 0; a < 3; ++a) {
      ui::RewardCurve c;
      c.label = paper::kLearners[a];
      for (const auto& row : runs_[a][0].progress) {
        c.x.push_back(float(row.episode));
        c.y.push_back(float(row.avg_return));
      }
      reward.push_back(c);
    }
    png("fig_training_reward.png", 1400, 700, [&] { ui::draw_reward_figure(reward, "episode"); });
    // Robustness: ours (mean over seeds) with its 95 % band, the paper's dashed.
    std::vector<ui::RobustnessCurve> noise, randomness;
    for (int a = 0; a < 3; ++a) {
      ui::RobustnessCurve n{paper::kLearners[a], {}, {}, {}, {}}, p = n;
      for (int i = 0; i <= 5; ++i) {
        auto fill = [&](ui::RobustnessCurve& c,
                        const std::function<const Cell&(const SeedRun&)>& get, double paper_value) {
          const Summary s = across(runs_[a], [&](const SeedRun& r) { return get(r).rate; });
          c.ours[size_t(i)] = float(s.mean);
          const Interval iv =
              seeds_ > 1 ? s.ci95
                         : wilson_interval(get(runs_[a][0]).success, get(runs_[a][0]).trials);
          c.lo[size_t(i)] = float(std::max(0.0, iv.lo));
          c.hi[size_t(i)] = float(std::min(1.0, iv.hi));
          c.paper[size_t(i)] = float(paper_value);
        };
        fill(
            n, [i](const SeedRun& r) -> const Cell& { return r.noise[i]; }, paper::kNoise[i][a]);
        fill(
            p, [i](const SeedRun& r) -> const Cell& { return r.random[i]; }, paper::kRandom[i][a]);
      }
      noise.push_back(n);
      randomness.push_back(p);
    }
    png("fig_robustness.png", 1400, 620, [&] {
      ui::draw_robustness_figure(noise, randomness,
                                 seeds_ > 1
                                     ? "95 % interval across " + std::to_string(seeds_) + " seeds"
                                     : "95 % Wilson interval");
    });
    // Case-study figure: the final model's trajectory from case 3 (seed 1) and
    // the max-Q of both robots along it under the 1 M, 3 M and final models.
    const auto cases = load_presets(asset_path("presets/cases.toml"), task_);
    for (int a = 0; a < 2; ++a) {
      const std::string root = runs_[a][0].root;
      std::unique_ptr<Policy> policy = make_policy(version_path(root, "final"), "", task_);
      EvalOptions opt;
      opt.trials = 1;
      opt.threads = 1;
      opt.starts = {cases[2].start};
      opt.keep_trajectories = true;
      const TrialResult t = evaluate(task_, *policy, opt).per_trial[0];
      std::vector<ui::Series> curves;
      std::string versions, seen;
      const ImU32 shade[3][2] = {{IM_COL32(150, 190, 245, 255), IM_COL32(245, 190, 140, 255)},
                                 {IM_COL32(80, 140, 230, 255), IM_COL32(240, 150, 70, 255)},
                                 {ui::colors::kRobot1, ui::colors::kRobot2}};
      const char* vs[3] = {"step_1000000", "step_3000000", "final"};
      for (int v = 0; v < 3; ++v) {
        const std::string path = version_path(root, vs[v]);
        if (path.empty() || path == seen) continue;
        seen = path;
        LoadedModel m = load_model(path);
        const std::string label = v == 2 ? "final" : f1(double(m.meta.interactions) / 1e6) + " M";
        ModelPolicy mp(std::move(m), task_);
        const int n = int(t.observations.size() / (2 * kObsSize));
        std::vector<Decision> d(static_cast<size_t>(n));
        mp.act(t.observations.data(), n, nullptr, d.data());
        ui::Series r1, r2;
        r1.label = "robot 1, " + label, r1.color = shade[v][0];
        r2.label = "robot 2, " + label, r2.color = shade[v][1];
        r1.dashed = r2.dashed = v == 0;
        DeltaQ dq;
        for (const auto& x : d) {
          r1.y.push_back(x.max_q[0]);
          r2.y.push_back(x.max_q[1]);
          dq.add(x.max_q[0], x.max_q[1]);
        }
        curves.push_back(r1);
        curves.push_back(r2);
        versions += (versions.empty() ? "" : ", ") + label + " ΔQ " + f2(dq.mean());
      }
      case_study_[a] = {int(t.steps), outcome_name(t.outcome), versions};
      const std::string title = std::string(paper::kLearners[a]) +
                                " final model (seed 1), case 3: " + ui::trial_summary(t, true);
      png(std::string("fig_case_study_") + paper::kLearners[a] + ".png", 1200, 1150, [&] {
        ui::draw_trajectory_curves(
            task_, t, curves, title,
            "max-Q of both robots along that trajectory, by model version: " + versions);
      });
    }
    // The 9 × 3 trajectory grid (seed 1).
    std::vector<TrialResult> trials[3];
    for (int a = 0; a < 3; ++a) {
      std::unique_ptr<Policy> policy =
          make_policy(version_path(runs_[a][0].root, "final"), "", task_);
      EvalOptions opt;
      opt.trials = int(cases.size());
      for (const auto& c : cases) opt.starts.push_back(c.start);
      opt.keep_trajectories = true;
      trials[a] = evaluate(task_, *policy, opt).per_trial;
    }
    std::vector<ui::GridCell> grid;
    for (size_t i = 0; i < cases.size(); ++i)
      for (int a = 0; a < 3; ++a)
        grid.push_back(
            {&trials[a][i], std::to_string(i + 1) + ". " + ui::trial_summary(trials[a][i], a < 2)});
    png("fig_cases_grid.png", 1200, 3300, [&] {
      ui::draw_grid_figure(
          task_, grid, 3, "the 9 case-study starts (rows) for each learner (columns), final models",
          {"homogeneous", "heterogeneous", "centralized"});
    });
  }

  reproduce::Results results_;  // first: the references below name its parts
  std::string out_;
  bool full_ = false;
  int seeds_ = 1, trials_ = 200;
  TaskConfig task_;
  std::vector<SeedRun>* runs_ = results_.runs;
  reproduce::CaseStudy* case_study_ = results_.case_study;
  std::vector<std::pair<std::string, double>>& timings_ = results_.timings;
};

class ReproduceCommand : public Command {
 public:
  explicit ReproduceCommand(CLI::App& app)
      : Command(app.add_subcommand(
            "reproduce", "write every table and figure of the paper beside ours (DIR/report.md)")) {
    sub_->add_option("--out", out_, "report directory")->required()->check(non_empty());
    sub_->add_option(
            "--budget", budget_,
            "quick (the one-training models, 200 trials per cell) | full (train all, 1000 trials)")
        ->check(CLI::IsMember({"quick", "full"}));
    sub_->add_option(
            "--seeds", seeds_,
            "with --budget full: train seeds 1 to N of each learner (intervals across seeds)")
        ->check(integer_in(1, 100));
    sub_->add_option("--trials", trials_, "trials per cell instead of the budget's 200 / 1000")
        ->check(integer_in(1, 100000));
  }
  int run() override {
    if (seeds_ > 1 && budget_ != "full")
      throw InputError(
          "--seeds " + std::to_string(seeds_) +
          " needs --budget full (--budget quick evaluates the one-training models, one seed each)");
    make_out_dir("--out", out_);
    setenv("LP_NUM_THREADS", "0", 0);
    Reproduce r(out_, budget_ == "full", seeds_, trials_);
    return r.run();
  }

 private:
  std::string out_, budget_ = "quick";
  int seeds_ = 1, trials_ = 0;
};

}  // namespace

std::unique_ptr<Command> make_reproduce(CLI::App& app) {
  return std::make_unique<ReproduceCommand>(app);
}

}  // namespace rodcarry
