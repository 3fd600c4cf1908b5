// `rodcarry reproduce --out DIR --budget quick|full`: every table and figure of
// the paper beside this project's numbers, in DIR/report.md (SPEC §3–4).
// quick: the shipped models and their recorded training curves, 200 trials per
// cell. full: trains the three learners from scratch (default profile), then
// 1000 trials per cell. Every evaluated cell is cached in DIR/cells/, and
// training resumes from its checkpoints, so a rerun continues what is missing.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "core/sim/files.h"
#include "core/learn/model_file.h"
#include "core/sim/error.h"
#include "core/learn/model_policy.h"
#include "core/learn/run.h"
#include "core/sim/presets.h"
#include "ui/offscreen.h"
#include "ui/plot.h"
#include "ui/scene_view.h"
#include "ui/trajectory_figure.h"

namespace rodcarry {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

const char* kAlgos[] = {"homogeneous", "heterogeneous", "centralized"};
const double kPaperSuccess[] = {0.966, 0.955, 0.941};
const char* kPaperInteractions[] = {"5.1 M", "5.8 M", "8 M"};
const double kPaperNoise[6][3] = {{0.966, 0.955, 0.941}, {0.974, 0.969, 0.933}, {0.926, 0.952, 0.896},
                                  {0.819, 0.867, 0.794}, {0.696, 0.725, 0.670}, {0.546, 0.553, 0.482}};
const double kPaperRandom[6][3] = {{0.966, 0.955, 0.941}, {0.961, 0.969, 0.938}, {0.970, 0.967, 0.924},
                                   {0.952, 0.940, 0.925}, {0.938, 0.919, 0.889}, {0.882, 0.884, 0.832}};
const char* kPaperDq[2][2] = {{"11.72 ± 4.55", "19.39 ± 9.70"}, {"3.77 ± 2.20", "7.83 ± 3.06"}};
// Paper appendix table: time consumed, distance, ΔQ (homo, hetero), per case; -1 = N/A.
const double kPaperCaseTime[9][3] = {{253, 269, 381}, {233, 285, 230}, {265, 252, 252}, {174, 233, 196}, {178, 186, 177},
                                     {161, 155, 151}, {147, 141, 147}, {147, 199, 237}, {180, -1, -1}};
const double kPaperCaseDist[9][3] = {{25.62, 25.71, 32.13}, {24.42, 27.28, 24.97}, {25.38, 25.62, 26.35},
                                     {18.93, 22.61, 20.38}, {18.92, 18.91, 19.12}, {15.24, 15.16, 15.22},
                                     {14.19, 12.94, 14.89}, {15.30, 15.76, 18.35}, {10.88, -1, -1}};
const double kPaperCaseDq[9][2] = {{3.33, 8.85}, {2.54, 6.82}, {3.01, 9.04}, {3.59, 6.41}, {2.32, 9.86},
                                   {3.34, 8.68}, {5.96, 21.90}, {3.08, 9.79}, {10.11, 15.85}};

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::string f3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}
std::string f2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}
std::string f1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

// Wilson score interval for a binomial proportion, 95 %.
std::pair<double, double> wilson(int k, int n) {
  if (n == 0) return {0, 0};
  const double z = 1.959964, p = double(k) / n, d = 1 + z * z / n;
  const double c = (p + z * z / (2 * n)) / d, h = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / d;
  return {std::max(0.0, c - h), std::min(1.0, c + h)};
}

std::string machine() {
  std::string cpu = "unknown CPU";
  std::ifstream in("/proc/cpuinfo");
  for (std::string l; std::getline(in, l);)
    if (l.rfind("model name", 0) == 0) {
      cpu = l.substr(l.find(':') + 2);
      break;
    }
  long mem_kb = 0;
  std::ifstream mi("/proc/meminfo");
  for (std::string l; std::getline(mi, l);)
    if (l.rfind("MemTotal:", 0) == 0) mem_kb = std::atol(l.c_str() + 9);
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, " +
         std::to_string(int(std::lround(mem_kb / 1048576.0))) + " GiB RAM, no GPU used (host " + host + ")";
}

struct Cell {
  int trials = 0, success = 0, wall = 0, timeout = 0;
  double rate = 0, mean_steps = NAN, dq_mean = NAN, dq_std = NAN, seconds = 0;
  std::vector<json> cases;  // presets: per case
};

class Reproduce {
 public:
  Reproduce(std::string out, std::string budget, std::string self, int trials)
      : out_(std::move(out)), budget_(std::move(budget)), self_(std::move(self)) {
    full_ = budget_ == "full";
    trials_ = trials > 0 ? trials : full_ ? 1000 : 200;
  }

  int run() {
    const double t_start = now_s();
    fs::create_directories(fs::path(out_) / "cells");
    if (full_) train_all();
    for (int a = 0; a < 3; ++a) root_[a] = full_ ? (fs::path(out_) / "runs" / kAlgos[a]).string() : asset_path(std::string("models/") + kAlgos[a]);
    for (int a = 0; a < 3; ++a) (void)load_model(root_[a]);  // a missing or bad model: exit 2 before any work

    const double t_eval = now_s();
    evaluate_all();
    timings_.push_back({"evaluation (" + std::to_string(cells_run_) + " cells run, " + std::to_string(cells_cached_) +
                            " from the cache, " + std::to_string(trials_) + " trials each)",
                        now_s() - t_eval});
    const double t_fig = now_s();
    figures();
    timings_.push_back({"figures", now_s() - t_fig});
    timings_.push_back({"total", now_s() - t_start});
    write_report();
    std::printf("wrote %s/report.md (%.0f s)\n", out_.c_str(), now_s() - t_start);
    return 0;
  }

 private:
  // --- training (full) --------------------------------------------------
  void train_all() {
    Config def;
    std::printf("estimate: training the three learners for %lld interactions each with the default profile takes about "
                "%.0f min here (homogeneous ≈ 4,500, heterogeneous ≈ 2,300, centralized ≈ 3,800 env steps/s on one "
                "core), then about %.0f min of evaluation on both cores\n",
                (long long)def.train.steps, def.train.steps * (1 / 4500.0 + 1 / 2300.0 + 1 / 3800.0) / 60, 12.0);
    std::fflush(stdout);
    for (int a = 0; a < 3; ++a) {
      const fs::path run = fs::path(out_) / "runs" / kAlgos[a];
      const double t0 = now_s();
      Config config;
      config.train.algo = Algo(a);
      RunSetup setup;
      setup.dir = run.string();
      setup.stop = &stop_requested();
      setup.say = [](const std::string& text) { std::printf("[train] %s\n", text.c_str()); };
      std::printf("[train] %s in %s\n", kAlgos[a], run.c_str());
      std::fflush(stdout);
      if (!train_run(config, 1, setup)) throw InputError("reproduce: interrupted; rerun the same command to continue");
      timings_.push_back({std::string("training ") + kAlgos[a], now_s() - t0});
    }
  }

  // --- evaluation ---------------------------------------------------------
  std::string version_path(int a, const std::string& version) const {
    // "final", or "step_N": the saved checkpoint nearest to N interactions.
    if (version == "final") return (fs::path(root_[a]) / "final").string();
    if (version == "best") return fs::exists(fs::path(root_[a]) / "best" / "model.json") ? (fs::path(root_[a]) / "best").string() : "";
    const int64_t want = std::stoll(version.substr(5));
    std::string best;
    int64_t dist = INT64_MAX;
    const fs::path cps = fs::path(root_[a]) / "checkpoints";
    if (fs::is_directory(cps))
      for (const auto& e : fs::directory_iterator(cps)) {
        const std::string n = e.path().filename().string();
        if (n.rfind("step_", 0) != 0 || !fs::exists(e.path() / "model.json")) continue;
        const int64_t s = std::stoll(n.substr(5));
        if (std::llabs(s - want) < dist) dist = std::llabs(s - want), best = e.path().string();
      }
    return best;
  }
  int64_t interactions_of(const std::string& model) const { return load_model(model).meta.interactions; }

  Cell cell(int a, const std::string& version, double sigma, double p, bool presets = false) {
    const std::string model = version_path(a, version);
    if (model.empty()) return Cell{};
    char key[256];
    std::snprintf(key, sizeof key, "%s_%s_sigma%.2f_p%.2f_%s_n%d_seed7.json", kAlgos[a], fs::path(model).filename().c_str(),
                  sigma, p, presets ? "cases" : "random", presets ? 9 : trials_);
    const fs::path file = fs::path(out_) / "cells" / key;
    Cell c;
    if (fs::exists(file)) {
      try {
        std::ifstream in(file);
        const auto j = nlohmann::json::parse(in);
        from_json(j, c);
        ++cells_cached_;
        return c;
      } catch (const std::exception&) {
        // a damaged cache entry is simply evaluated again
      }
    }
    const double t0 = now_s();
    std::unique_ptr<Policy> policy = make_policy(model, "", task_);
    EvalOptions opt;
    opt.trials = trials_;
    opt.seed = 7;
    opt.state_noise = sigma;
    opt.action_random = p;
    if (presets) {
      const auto cases = load_presets(asset_path("presets/cases.toml"), task_);
      opt.trials = int(cases.size());
      for (const auto& x : cases) opt.starts.push_back(x.start);
    }
    const EvalResult r = evaluate(task_, *policy, opt);
    c.trials = r.trials;
    c.success = r.success;
    c.wall = r.wall;
    c.timeout = r.timeout;
    c.rate = r.success_rate;
    c.mean_steps = r.mean_steps_success.value_or(NAN);
    if (policy->controllers() == 2) {
      c.dq_mean = r.delta_q_mean.value_or(NAN);
      c.dq_std = r.delta_q_std.value_or(NAN);
    }
    c.seconds = now_s() - t0;
    if (presets)
      for (const auto& t : r.per_trial)
        c.cases.push_back({{"outcome", outcome_name(t.outcome)}, {"steps", t.steps}, {"distance", t.distance},
                           {"delta_q", policy->controllers() == 2 ? t.delta_q : NAN}});
    write_file_atomically(file.string(), to_json(c).dump(1) + "\n");
    ++cells_run_;
    std::printf("[eval] %-13s %-13s sigma %.1f  p %.1f  %s: success %.3f (%.1f s)\n", kAlgos[a],
                fs::path(model).filename().c_str(), sigma, p, presets ? "9 cases" : (std::to_string(trials_) + " starts").c_str(),
                c.rate, c.seconds);
    std::fflush(stdout);
    return c;
  }
  static json to_json(const Cell& c) {
    json j = {{"trials", c.trials}, {"success", c.success}, {"wall", c.wall}, {"timeout", c.timeout},
              {"success_rate", c.rate}, {"seconds", c.seconds}};
    if (std::isfinite(c.mean_steps)) j["mean_steps_success"] = c.mean_steps;
    if (std::isfinite(c.dq_mean)) j["delta_q"] = {{"mean", c.dq_mean}, {"std", c.dq_std}};
    if (!c.cases.empty()) j["cases"] = c.cases;
    return j;
  }
  static void from_json(const nlohmann::json& j, Cell& c) {
    c.trials = j.at("trials");
    c.success = j.at("success");
    c.wall = j.at("wall");
    c.timeout = j.at("timeout");
    c.rate = j.at("success_rate");
    c.seconds = j.at("seconds");
    c.mean_steps = j.contains("mean_steps_success") ? j["mean_steps_success"].get<double>() : NAN;
    if (j.contains("delta_q")) c.dq_mean = j["delta_q"]["mean"], c.dq_std = j["delta_q"]["std"];
    if (j.contains("cases"))
      for (const auto& x : j["cases"]) {
        json y = x;
        if (y["delta_q"].is_null()) y["delta_q"] = NAN;
        c.cases.push_back(y);
      }
  }

  void evaluate_all() {
    for (int a = 0; a < 3; ++a) {
      for (int i = 0; i <= 5; ++i) noise_[a][i] = cell(a, "final", 0.1 * i, 0);
      random_[a][0] = noise_[a][0];
      for (int i = 1; i <= 5; ++i) random_[a][i] = cell(a, "final", 0, 0.1 * i);
      cases_[a] = cell(a, "final", 0, 0, true);
    }
    for (int a = 0; a < 2; ++a) early_[a] = cell(a, "step_1000000", 0, 0);
    for (int a = 0; a < 3; ++a) {
      best_[a] = cell(a, "best", 0, 0);
      const std::string b = version_path(a, "best");
      if (!b.empty()) best_at_[a] = interactions_of(b);
    }
  }

  // --- figures ----------------------------------------------------------
  void png(const std::string& name, int w, int h, const std::function<void()>& draw) {
    ui::OffscreenRenderer r(w, h);
    ui::write_png((fs::path(out_) / name).string(), w, h, r.render(draw));
  }

  static std::vector<float> column(const std::string& csv, const std::string& name) {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    int col = -1, k = 0;
    std::stringstream hs(line);
    for (std::string f; std::getline(hs, f, ','); ++k)
      if (f == name) col = k;
    std::vector<float> out;
    while (std::getline(in, line)) {
      std::stringstream ls(line);
      std::string f;
      for (int i = 0; i <= col && std::getline(ls, f, ','); ++i) {
      }
      out.push_back(f.empty() ? NAN : std::stof(f));
    }
    return out;
  }

  void figures() {
    const ImU32 col[3] = {ui::colors::kRobot1, ui::colors::kRobot2, IM_COL32(40, 150, 70, 255)};
    // Fig. 4: averaged total reward per episode.
    std::vector<ui::Series> s;
    for (int a = 0; a < 3; ++a) {
      const std::string csv = (fs::path(root_[a]) / "progress.csv").string();
      s.push_back({kAlgos[a], column(csv, "avg_return"), col[a]});
      const auto steps = column(csv, "step"), wall = column(csv, "wall_time");
      train_[a].episodes = int64_t(steps.size());
      train_[a].interactions = steps.empty() ? 0 : int64_t(steps.back());
      train_[a].seconds = wall.empty() ? 0 : wall.back();
      const auto succ = column(csv, "success");
      double last = 0;
      const size_t n = std::min<size_t>(100, succ.size());
      for (size_t i = succ.size() - n; i < succ.size(); ++i) last += succ[i];
      train_[a].last100 = n ? last / double(n) : 0;
    }
    png("fig_training_reward.png", 1400, 700, [&] {
      ImDrawList* dl = ImGui::GetBackgroundDrawList();
      ui::PlotOptions o;
      o.title = "averaged total reward R_m per training episode (paper's reward, Fig. 4)";
      o.x_label = "episode";
      ui::draw_plot(dl, ImVec2(8, 8), ImVec2(1392, 692), s, o);
    });
    // Robustness: success against σ and against p.
    png("fig_robustness.png", 1400, 600, [&] {
      ImDrawList* dl = ImGui::GetBackgroundDrawList();
      for (int k = 0; k < 2; ++k) {
        std::vector<ui::Series> r;
        for (int a = 0; a < 3; ++a) {
          ui::Series x{kAlgos[a], {}, col[a]};
          for (int i = 0; i <= 5; ++i) x.y.push_back(float(k == 0 ? noise_[a][i].rate : random_[a][i].rate));
          r.push_back(x);
          ui::Series pp{std::string("paper ") + kAlgos[a], {}, ui::colors::with_alpha(col[a], 110)};
          for (int i = 0; i <= 5; ++i) pp.y.push_back(float(k == 0 ? kPaperNoise[i][a] : kPaperRandom[i][a]));
          r.push_back(pp);
        }
        ui::PlotOptions o;
        o.title = k == 0 ? "success against state noise sigma" : "success against action randomness p";
        o.x_label = k == 0 ? "sigma" : "p";
        o.x_scale = 0.1f;
        o.fixed_y = true;
        o.y_min = 0.3;
        o.y_max = 1.0;
        const float x0 = 8 + 696.f * float(k);
        ui::draw_plot(dl, ImVec2(x0, 8), ImVec2(x0 + 688, 592), r, o);
      }
    });
    // Case-study figure: one trajectory per decentralized learner (final model,
    // case 3) and the Q-curves of both robots under the 1 M, 3 M and final models.
    const auto cases = load_presets(asset_path("presets/cases.toml"), task_);
    for (int a = 0; a < 2; ++a) {
      std::unique_ptr<Policy> policy = make_policy(version_path(a, "final"), "", task_);
      EvalOptions opt;
      opt.trials = 1;
      opt.threads = 1;
      opt.starts = {cases[2].start};
      opt.keep_trajectories = true;
      const EvalResult r = evaluate(task_, *policy, opt);
      const TrialResult& t = r.per_trial[0];
      std::vector<ui::Series> curves;
      std::string versions;
      const ImU32 shade[3][2] = {{IM_COL32(150, 190, 245, 255), IM_COL32(245, 190, 140, 255)},
                                 {IM_COL32(80, 140, 230, 255), IM_COL32(240, 150, 70, 255)},
                                 {ui::colors::kRobot1, ui::colors::kRobot2}};
      const char* vs[3] = {"step_1000000", "step_3000000", "final"};
      std::string seen;
      for (int v = 0; v < 3; ++v) {
        const std::string path = version_path(a, vs[v]);
        if (path.empty() || path == seen) continue;
        seen = path;
        LoadedModel m = load_model(path);
        const std::string label = v == 2 ? "final" : f1(m.meta.interactions / 1e6) + " M";
        ModelPolicy mp(std::move(m), task_);
        const int n = int(t.observations.size() / (2 * kObsSize));
        std::vector<Decision> d(static_cast<size_t>(n));
        mp.act(t.observations.data(), n, nullptr, d.data());
        ui::Series r1{"robot 1, " + label, {}, shade[v][0]}, r2{"robot 2, " + label, {}, shade[v][1]};
        double dq = 0;
        for (const auto& x : d) {
          r1.y.push_back(x.max_q[0]);
          r2.y.push_back(x.max_q[1]);
          dq += std::abs(x.max_q[0] - x.max_q[1]);
        }
        curves.push_back(r1);
        curves.push_back(r2);
        versions += (versions.empty() ? "" : ", ") + label + " dQ " + f2(n ? dq / n : 0);
      }
      case_study_[a] = {int(t.steps), outcome_name(t.outcome), versions};
      const std::string title = std::string(kAlgos[a]) + " final model, case 3: " + ui::trial_summary(t, true) +
                                "; the same trajectory valued by: " + versions;
      png(std::string("fig_case_study_") + kAlgos[a] + ".png", 1200, 1150, [&] {
        ui::draw_trajectory_curves(task_, t, curves, title, "max-Q of both robots along the final model's trajectory");
      });
    }
    // The 9 × 3 trajectory grid.
    std::vector<TrialResult> trials[3];
    for (int a = 0; a < 3; ++a) {
      std::unique_ptr<Policy> policy = make_policy(version_path(a, "final"), "", task_);
      EvalOptions opt;
      opt.trials = int(cases.size());
      for (const auto& c : cases) opt.starts.push_back(c.start);
      opt.keep_trajectories = true;
      trials[a] = evaluate(task_, *policy, opt).per_trial;
    }
    std::vector<ui::GridCell> grid;
    for (size_t i = 0; i < cases.size(); ++i)
      for (int a = 0; a < 3; ++a)
        grid.push_back({&trials[a][i], std::to_string(i + 1) + ". " + ui::trial_summary(trials[a][i], a < 2)});
    png("fig_cases_grid.png", 1200, 3300, [&] {
      ui::draw_grid_figure(task_, grid, 3, "the 9 case-study starts (rows) for each learner (columns), final models",
                           {"homogeneous", "heterogeneous", "centralized"});
    });
  }

  // --- report -----------------------------------------------------------
  void write_report() {
    std::ostringstream r;
    char date[64];
    const std::time_t now = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    r << "# rodcarry against the paper\n\n";
    r << "Written by `rodcarry reproduce --budget " << budget_ << "` on " << date << ".\n\n";
    r << "- Machine: " << machine() << ".\n";
    r << "- Models: " << (full_ ? "trained from scratch by this run (default profile, seed 1), in `runs/`"
                                : "the shipped models in `assets/models/` and their recorded training runs")
      << ".\n";
    r << "- Evaluation: " << trials_ << " seeded random starts per cell (seed 7: the same starts for every learner "
      << "and every setting), greedy policies, on both cores. 95 % intervals are Wilson score intervals.\n\n";

    r << "## Training\n\n![averaged total reward](fig_training_reward.png)\n\n";
    r << "| learner | interactions | episodes | wall-clock | success, last 100 training episodes | paper: interactions for 30,000 episodes |\n|---|---|---|---|---|---|\n";
    for (int a = 0; a < 3; ++a)
      r << "| " << kAlgos[a] << " | " << train_[a].interactions << " | " << train_[a].episodes << " | "
        << f1(train_[a].seconds / 60) << " min | " << f2(train_[a].last100) << " | " << kPaperInteractions[a] << " |\n";
    r << "\nWall-clock is the run's own `progress.csv` time"
      << (full_ ? ": the trainings this command starts run one at a time; a run already complete in `runs/` is "
                  "taken as it is, with the time it recorded (`assets/models/README.md` says how the shipped runs shared "
                  "the machine).\n\n"
                : " (`assets/models/README.md` says how the shipped runs were trained).\n\n");

    r << "## Success rate\n\n| learner | ours | 95 % interval | wall / timeout | paper |\n|---|---|---|---|---|\n";
    for (int a = 0; a < 3; ++a) {
      const Cell& c = noise_[a][0];
      const auto ci = wilson(c.success, c.trials);
      r << "| " << kAlgos[a] << " | " << f3(c.rate) << " | " << f3(ci.first) << " – " << f3(ci.second) << " | "
        << c.wall << " / " << c.timeout << " | " << f3(kPaperSuccess[a]) << " |\n";
    }
    bool any_best = false;
    for (int a = 0; a < 3; ++a) any_best = any_best || best_[a].trials > 0;
    if (any_best) {
      r << "\nEvery table uses the final models, as the paper does. Training also kept the checkpoint with the best greedy "
           "success on separate validation starts (`train.select_seed`, never the evaluation seed) in `best/`; on the "
           "same evaluation starts:\n\n| learner | best/ (interactions) | success | 95 % interval |\n|---|---|---|---|\n";
      for (int a = 0; a < 3; ++a) {
        if (best_[a].trials == 0) continue;
        const auto ci = wilson(best_[a].success, best_[a].trials);
        r << "| " << kAlgos[a] << " | " << best_at_[a] << " | " << f3(best_[a].rate) << " | " << f3(ci.first) << " – "
          << f3(ci.second) << " |\n";
      }
    }
    r << "\n## Robustness\n\n![robustness](fig_robustness.png)\n\n";
    auto table = [&](const char* head, Cell (*cells)[6], const double (*paper)[3], bool sigma) {
      r << "| " << head << " | homogeneous | paper | heterogeneous | paper | centralized | paper |\n|---|---|---|---|---|---|---|\n";
      for (int i = 0; i <= 5; ++i) {
        r << "| " << (i == 0 ? (sigma ? "no noise" : "no randomness") : (sigma ? "σ = " + f1(0.1 * i) : std::to_string(10 * i) + " %"));
        for (int a = 0; a < 3; ++a) r << " | " << f3(cells[a][i].rate) << " | " << f3(paper[i][a]);
        r << " |\n";
      }
      r << "\n";
    };
    r << "State noise N(0, σ) on every controller input:\n\n";
    table("noise", noise_, kPaperNoise, true);
    r << "Action randomness (with probability p a controller acts at random):\n\n";
    table("randomness", random_, kPaperRandom, false);

    r << "## Cooperation: ΔQ\n\n| model version | homogeneous | paper | heterogeneous | paper |\n|---|---|---|---|---|\n";
    for (int v = 0; v < 2; ++v) {
      r << "| " << (v == 0 ? "1 M interactions" : "final");
      for (int a = 0; a < 2; ++a) {
        const Cell& c = v == 0 ? early_[a] : noise_[a][0];
        r << " | " << (std::isfinite(c.dq_mean) ? f2(c.dq_mean) + " ± " + f2(c.dq_std) : "n/a") << " | " << kPaperDq[v][a];
      }
      r << " |\n";
    }
    r << "\nSuccess at 1 M interactions: homogeneous " << f3(early_[0].rate) << ", heterogeneous " << f3(early_[1].rate) << ".\n\n";
    r << "Case study (case 3, final models): the trajectory of each decentralized learner, and the max-Q of both robots "
         "along it as valued by the 1 M, 3 M (or the nearest saved) and final model versions.\n\n";
    for (int a = 0; a < 2; ++a)
      r << "- " << kAlgos[a] << ": " << case_study_[a].outcome << " in " << case_study_[a].steps << " steps; " << case_study_[a].versions
        << ".\n\n  ![case study " << kAlgos[a] << "](fig_case_study_" << kAlgos[a] << ".png)\n\n";

    r << "## Case study: the 9 presets\n\n";
    r << "Time consumed (steps to success), distance travelled (both robots, m) and ΔQ; paper's value in brackets. "
         "A failed case shows its outcome.\n\n";
    r << "| case | time homo. | time hete. | time cent. | distance homo. | distance hete. | distance cent. | ΔQ homo. | ΔQ hete. |\n|---|---|---|---|---|---|---|---|---|\n";
    auto paper = [](double v, bool dist) { return v < 0 ? std::string("N/A") : dist ? f2(v) : std::to_string(int(v)); };
    for (int i = 0; i < 9; ++i) {
      r << "| " << i + 1;
      for (int a = 0; a < 3; ++a) {
        const auto& c = cases_[a].cases.at(size_t(i));
        const bool ok = c["outcome"] == "success";
        r << " | " << (ok ? std::to_string(c["steps"].get<int>()) : c["outcome"].get<std::string>()) << " (" << paper(kPaperCaseTime[i][a], false) << ")";
      }
      for (int a = 0; a < 3; ++a) {
        const auto& c = cases_[a].cases.at(size_t(i));
        r << " | " << f2(c["distance"].get<double>()) << " (" << paper(kPaperCaseDist[i][a], true) << ")";
      }
      for (int a = 0; a < 2; ++a) r << " | " << f2(cases_[a].cases.at(size_t(i))["delta_q"].get<double>()) << " (" << f2(kPaperCaseDq[i][a]) << ")";
      r << " |\n";
    }
    r << "\nSuccesses out of 9: homogeneous " << cases_[0].success << ", heterogeneous " << cases_[1].success
      << ", centralized " << cases_[2].success << " (paper: 9, 8, 8).\n\n![the 9 cases](fig_cases_grid.png)\n\n";

    r << "## Findings\n\n" << findings() << "\n";
    r << "## Time taken\n\n| part | time |\n|---|---|\n";
    for (const auto& t : timings_) r << "| " << t.first << " | " << f1(t.second) << " s |\n";
    write_file_atomically((fs::path(out_) / "report.md").string(), r.str());
  }

  std::string findings() {
    std::ostringstream f;
    auto holds = [](bool b) { return b ? "**holds here**" : "**does not hold here**"; };
    const double h = noise_[0][0].rate, e = noise_[1][0].rate, c = noise_[2][0].rate;
    const auto ch = wilson(noise_[2][0].success, noise_[2][0].trials);
    f << "- *Decentralized beats centralized* (paper: 0.966 and 0.955 against 0.941): " << holds(h > c && e > c)
      << ": homogeneous " << f3(h) << ", heterogeneous " << f3(e) << ", centralized " << f3(c) << " (centralized interval "
      << f3(ch.first) << " – " << f3(ch.second) << ").\n";
    const Cell &hq = noise_[0][0], &eq = noise_[1][0];
    f << "- *Homogeneous ΔQ is below heterogeneous* (paper: 3.77 against 7.83): " << holds(hq.dq_mean < eq.dq_mean) << ": "
      << f2(hq.dq_mean) << " ± " << f2(hq.dq_std) << " against " << f2(eq.dq_mean) << " ± " << f2(eq.dq_std) << ".\n";
    const bool falls = early_[0].dq_mean > hq.dq_mean && early_[1].dq_mean > eq.dq_mean;
    f << "- *ΔQ falls with training* (paper: 11.72 → 3.77 and 19.39 → 7.83): " << holds(falls) << ": homogeneous "
      << f2(early_[0].dq_mean) << " → " << f2(hq.dq_mean) << ", heterogeneous " << f2(early_[1].dq_mean) << " → "
      << f2(eq.dq_mean) << ".\n";
    // "No loss" within the sampling error of the two cells (both 95 % intervals overlap).
    auto no_loss = [&](const Cell& base, const Cell& x) {
      const auto a = wilson(base.success, base.trials), b = wilson(x.success, x.trials);
      return b.second >= a.first;
    };
    bool noise_ok = true, rand_ok = true;
    for (int a = 0; a < 2; ++a) {
      noise_ok = noise_ok && no_loss(noise_[a][0], noise_[a][1]);
      rand_ok = rand_ok && no_loss(random_[a][0], random_[a][1]) && no_loss(random_[a][0], random_[a][2]);
    }
    f << "- *No loss of success up to σ = 0.1* for the decentralized learners: " << holds(noise_ok) << ": homogeneous "
      << f3(noise_[0][0].rate) << " → " << f3(noise_[0][1].rate) << ", heterogeneous " << f3(noise_[1][0].rate) << " → "
      << f3(noise_[1][1].rate) << " (\"no loss\": the 95 % intervals overlap).\n";
    f << "- *No loss of success up to 20 % action randomness*: " << holds(rand_ok) << ": homogeneous " << f3(random_[0][0].rate)
      << " → " << f3(random_[0][1].rate) << " → " << f3(random_[0][2].rate) << ", heterogeneous " << f3(random_[1][0].rate)
      << " → " << f3(random_[1][1].rate) << " → " << f3(random_[1][2].rate) << ".\n";
    f << "- Absolute success against the paper's, learner by learner (its value inside our 95 % interval counts as a "
         "match):";
    for (int a = 0; a < 3; ++a) {
      const Cell& cell = noise_[a][0];
      const auto ci = wilson(cell.success, cell.trials);
      const double paper = kPaperSuccess[a];
      f << (a ? "," : "") << " " << kAlgos[a] << " " << f3(cell.rate) << " against " << f3(paper) << " "
        << (paper < ci.first ? "(above)" : paper > ci.second ? "(below)" : "(match)");
    }
    f << (h >= 0.966 && e >= 0.955 && c >= 0.941 ? "." : "; docs/learning.md has the tuning record.") << "\n";
    return f.str();
  }

  struct TrainInfo {
    int64_t interactions = 0, episodes = 0;
    double seconds = 0, last100 = 0;
  };
  struct CaseStudy {
    int steps = 0;
    std::string outcome, versions;
  };

  std::string out_, budget_, self_;
  bool full_ = false;
  int trials_ = 200;
  TaskConfig task_;
  std::string root_[3];
  Cell noise_[3][6], random_[3][6], cases_[3], early_[2], best_[3];
  int64_t best_at_[3] = {0, 0, 0};
  TrainInfo train_[3];
  CaseStudy case_study_[2];
  int cells_run_ = 0, cells_cached_ = 0;
  std::vector<std::pair<std::string, double>> timings_;
};

class ReproduceCommand : public Command {
 public:
  explicit ReproduceCommand(CLI::App& app)
      : Command(app.add_subcommand("reproduce", "write every table and figure of the paper beside ours (DIR/report.md)")) {
    sub_->add_option("--out", out_, "report directory")->required();
    sub_->add_option("--budget", budget_, "quick (shipped models, 200 trials per cell) | full (train all, 1000 trials)")
        ->check(CLI::IsMember({"quick", "full"}));
    sub_->add_option("--trials", trials_, "trials per cell instead of the budget's 200 / 1000")->check(CLI::Range(1, 100000));
  }
  int run() override {
    if (fs::exists(out_) && !fs::is_directory(out_)) throw InputError("--out " + out_ + " is a file, not a directory");
    std::error_code ec;
    fs::create_directories(out_, ec);
    if (ec || access(out_.c_str(), W_OK) != 0) throw InputError("--out " + out_ + " is not writable");
    char self[4096] = {};
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) throw std::runtime_error("cannot find the rodcarry binary (/proc/self/exe)");
    setenv("LP_NUM_THREADS", "0", 0);
    Reproduce r(out_, budget_, std::string(self, size_t(n)), trials_);
    return r.run();
  }

 private:
  std::string out_, budget_ = "quick";
  int trials_ = 0;
};

}  // namespace

std::unique_ptr<Command> make_reproduce(CLI::App& app) { return std::make_unique<ReproduceCommand>(app); }

}  // namespace rodcarry
