#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <sstream>
#include <thread>

#include "app/report_util.h"
#include "app/reproduce/paper.h"
#include "app/reproduce/runs.h"
#include "core/sim/files.h"

namespace rodcarry::reproduce {

namespace fs = std::filesystem;

namespace {
std::string f1(double v) { return fixed(v, 1); }
std::string f2(double v) { return fixed(v, 2); }
std::string f3(double v) { return fixed(v, 3); }

// "0.962 [0.951 – 0.973]": the mean across seeds and its t-interval, or
// one seed's value and its Wilson interval.
std::string rate_with_interval(const Results& res, int a,
                               const std::function<const Cell&(const SeedRun&)>& get) {
  const Summary s = across(res.runs[a], [&](const SeedRun& r) { return get(r).rate; });
  const Interval iv =
      res.seeds > 1 ? Interval{std::max(0.0, s.ci95.lo), std::min(1.0, s.ci95.hi)}
                    : wilson_interval(get(res.runs[a][0]).success, get(res.runs[a][0]).trials);
  return f3(s.mean) + " [" + f3(iv.lo) + " – " + f3(iv.hi) + "]";
}

std::string findings(const Results& res) {
  std::ostringstream f;
  const bool multi = res.seeds > 1;
  auto holds = [](bool b) { return b ? "**holds here**" : "**does not hold here**"; };
  auto mean = [&](int a, const std::function<double(const SeedRun&)>& g) {
    return across(res.runs[a], g).mean;
  };
  const double h = mean(0, [](const SeedRun& x) { return x.noise[0].rate; });
  const double e = mean(1, [](const SeedRun& x) { return x.noise[0].rate; });
  const double c = mean(2, [](const SeedRun& x) { return x.noise[0].rate; });
  f << "- *Decentralized beats centralized* (paper: 0.966 and 0.955 against 0.941): "
    << holds(h > c && e > c) << ": homogeneous " << f3(h) << ", heterogeneous " << f3(e)
    << ", centralized " << f3(c) << (multi ? " (means over seeds)" : "") << ".\n";
  const double hq = mean(0, [](const SeedRun& x) { return x.noise[0].dq_mean; });
  const double eq = mean(1, [](const SeedRun& x) { return x.noise[0].dq_mean; });
  f << "- *Homogeneous ΔQ is below heterogeneous* (paper: 3.77 against 7.83): " << holds(hq < eq)
    << ": " << f2(hq) << " against " << f2(eq) << ".\n";
  const double h1 = mean(0, [](const SeedRun& x) { return x.early.dq_mean; });
  const double e1 = mean(1, [](const SeedRun& x) { return x.early.dq_mean; });
  f << "- *ΔQ falls with training* (paper: 11.72 → 3.77 and 19.39 → 7.83): "
    << holds(h1 > hq && e1 > eq) << ": homogeneous " << f2(h1) << " → " << f2(hq)
    << ", heterogeneous " << f2(e1) << " → " << f2(eq) << ".\n";
  // "No loss": the noisy cell's interval reaches the clean cell's.
  auto interval = [&](int a, const std::function<const Cell&(const SeedRun&)>& g) {
    const Summary s = across(res.runs[a], [&](const SeedRun& x) { return g(x).rate; });
    return multi ? s.ci95 : wilson_interval(g(res.runs[a][0]).success, g(res.runs[a][0]).trials);
  };
  bool noise_ok = true, rand_ok = true;
  for (int a = 0; a < 2; ++a) {
    const Interval base = interval(a, [](const SeedRun& x) -> const Cell& { return x.noise[0]; });
    noise_ok = noise_ok && interval(a, [](const SeedRun& x) -> const Cell& {
                             return x.noise[1];
                           }).hi >= base.lo;
    rand_ok =
        rand_ok &&
        interval(a, [](const SeedRun& x) -> const Cell& { return x.random[1]; }).hi >= base.lo &&
        interval(a, [](const SeedRun& x) -> const Cell& { return x.random[2]; }).hi >= base.lo;
  }
  f << "- *No loss of success up to σ = 0.1* for the decentralized learners: " << holds(noise_ok)
    << " (\"no loss\": the noisy cell's 95 % interval reaches the clean one's).\n";
  f << "- *No loss of success up to 20 % action randomness*: " << holds(rand_ok) << ".\n";
  f << "- Absolute success against the paper's, learner by learner (the paper's value inside our "
       "95 % interval counts "
       "as a match):";
  for (int a = 0; a < 3; ++a) {
    const Interval iv = interval(a, [](const SeedRun& x) -> const Cell& { return x.noise[0]; });
    const double p = paper::kSuccess[a],
                 ours = mean(a, [](const SeedRun&x) { return x.noise[0].rate; });
    f << (a ? "," : "") << " " << paper::kLearners[a] << " " << f3(ours) << " against " << f3(p)
      << " "
      << (p < iv.lo   ? "(above)"
          : p > iv.hi ? "(below)"
                      : "(match)");
  }
  f << ".\n";
  return f.str();
}

// One cell's success and its 95 % Wilson interval: "0.962 [0.951 – 0.973]".
std::string rate_of(const Cell& c) {
  const Interval iv = wilson_interval(c.success, c.trials);
  return f3(c.rate) + " [" + f3(iv.lo) + " – " + f3(iv.hi) + "]";
}

std::string cross_play_section(const Results& res) {
  const CrossPlay& x = res.cross_play;
  std::ostringstream r;
  r << "## Partners: cross-play\n\n";
  r << "Robot 1 driven by the row's controller, robot 2 by the column's (`eval --model ROW "
       "--partner COLUMN`), on "
    << x.cells.front().front().trials
    << " `any` starts (seed 7); success [95 % Wilson interval]. The learners' rows and columns "
       "are their default models (assets/models/index.toml, whatever the budget); a model's "
       "controller of a robot is its network for that robot, and a centralized model's is its "
       "joint action's half for that robot. *itself, ε* is the row's own robot-2 controller "
       "taking a uniformly random action with probability ε at each step; *scripted, ε* the "
       "scripted controller so (a partner who knows the task but slips). *alone* is the row's "
       "controller driving both robots, as `eval --model ROW` runs it.\n\n";
  r << "| robot 1 ↓ · robot 2 → |";
  for (const auto& c : x.columns) r << " " << c << " |";
  r << " alone |\n|---|";
  for (size_t j = 0; j <= x.columns.size(); ++j) r << "---|";
  r << "\n";
  std::string differ;
  for (size_t i = 0; i < x.rows.size(); ++i) {
    r << "| " << x.rows[i] << " |";
    for (size_t j = 0; j < x.cells[i].size(); ++j) {
      const bool diagonal = int(j) < x.pairs && j == i;
      r << " " << (diagonal ? "**" : "") << rate_of(x.cells[i][j]) << (diagonal ? "**" : "")
        << " |";
    }
    r << " " << rate_of(x.own[i]) << " |\n";
    const Cell &d = x.cells[i][i], &own = x.own[i];
    if (d.success != own.success || d.wall != own.wall || d.timeout != own.timeout)
      differ += (differ.empty() ? "" : ", ") + x.rows[i];
  }
  r << "\n"
    << (differ.empty()
            ? "The diagonal (bold: a controller with a copy of itself) equals each controller's "
              "own success (the same successes, walls and timeouts): the pairing adds nothing of "
              "its own.\n\n"
            : "**The diagonal differs from the controllers' own success for " + differ +
                  "**: the pairing is not what the controllers do alone.\n\n");
  return r.str();
}

}  // namespace

void write_report(const std::string& out_, const Results& res) {
  std::ostringstream r;
  char date[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  const bool multi = res.seeds > 1;
  r << "# rodcarry against the paper\n\n";
  r << "Written by `rodcarry reproduce --budget " << (res.full ? "full" : "quick")
    << (multi ? " --seeds " + std::to_string(res.seeds) : "") << "` on " << date << ".\n\n";
  r << "- Machine: " << machine_description() << ".\n";
  r << "- Models: "
    << (res.full
            ? "trained from scratch (default profile" +
                  std::string(multi ? ", seeds 1 to " + std::to_string(res.seeds) : ", seed 1") +
                  "), as a sweep in `sweep/` (its own report: `sweep/report.md`)" +
                  (res.trained_here == res.runs_total
                       ? std::string(", by this command")
                       : ": this command trained " +
                             (res.trained_here == 0 ? std::string("none")
                                                    : std::to_string(res.trained_here)) +
                             " of its " + std::to_string(res.runs_total) + " runs; " +
                             (res.trained_here == 0 ? "they" : "the others") +
                             " were complete in `sweep/` before it started (the same jobs, run "
                             "beforehand) and were only evaluated")
            : "the one-training models in `assets/models/one-training/` and their recorded "
              "training runs (the cross-play table: each learner's default model, "
              "`assets/models/index.toml`)")
    << ".\n";
  r << "- Evaluation: " << res.trials
    << " seeded starts per cell (seed 7: the same starts for every learner, seed and "
    << "setting), greedy policies, final models unless said otherwise.\n";
  r << "- Intervals (95 %): "
    << (multi ? "across the " + std::to_string(res.seeds) + " seeds, from Student's t with " +
                    std::to_string(res.seeds - 1) +
                    " degrees of freedom: what another training of the same learner may give. The "
                    "paper reports one "
                    "training per learner."
              : "Wilson score intervals of the one model's success over its trials.")
    << "\n\n";
  r << "## Training\n\n![averaged total reward](fig_training_reward.png)\n\n";
  r << "| learner | interactions | episodes | wall-clock | success, last 100 training episodes | "
       "paper: interactions for "
       "30,000 episodes |\n|---|---|---|---|---|---|\n";
  for (int a = 0; a < 3; ++a) {
    const auto& runs = res.runs[a];
    r << "| " << paper::kLearners[a] << " | "
      << f2(across(runs, [](const SeedRun& x) { return double(x.interactions); }).mean / 1e6)
      << " M | " << int64_t(across(runs, [](const SeedRun& x) { return double(x.episodes); }).mean)
      << " | " << f1(across(runs, [](const SeedRun& x) { return x.seconds; }).mean / 60)
      << " min | " << f2(across(runs, [](const SeedRun& x) { return x.last100; }).mean) << " | "
      << paper::kInteractions[a] << " |\n";
  }
  r << "\n"
    << (multi ? "Means over the seeds. " : "") << "Wall-clock is each run's own `progress.csv` time"
    << (res.full
            ? " (the trainings this command starts run " + std::to_string(res.trained_at_once) +
                  " at a time, each keeping up to " + std::to_string(res.threads_per_training) +
                  (res.threads_per_training == 1 ? " thread" : " threads") + " busy, on " +
                  std::to_string(std::thread::hardware_concurrency()) +
                  " cores; a run that was already complete keeps the time it recorded, "
                  "however it was run)"
            : std::string())
    << "; the figure shows seed 1.\n\n";

  r << "## Success rate\n\n| learner | ours | 95 % interval | "
    << (multi ? "worst / best seed" : "wall / timeout")
    << " | paper (one training) |\n|---|---|---|---|---|\n";
  for (int a = 0; a < 3; ++a) {
    const Summary s = across(res.runs[a], [](const SeedRun& x) { return x.noise[0].rate; });
    const Cell& c = res.runs[a][0].noise[0];
    const Interval iv = multi ? Interval{std::max(0.0, s.ci95.lo), std::min(1.0, s.ci95.hi)}
                              : wilson_interval(c.success, c.trials);
    r << "| " << paper::kLearners[a] << " | " << f3(s.mean) << " | " << f3(iv.lo) << " – "
      << f3(iv.hi) << " | "
      << (multi ? f3(s.min) + " / " + f3(s.max)
                : std::to_string(c.wall) + " / " + std::to_string(c.timeout))
      << " | " << f3(paper::kSuccess[a]) << " |\n";
  }
  r << "\nFrom starts anywhere a user can place the robots (`--starts any`: each heading uniform "
       "on its own; the "
       "paper's starts have both headings perpendicular to the rod):\n\n| learner | ours, any "
       "starts | 95 % interval |\n|---|---|---|\n";
  for (int a = 0; a < 3; ++a) {
    const std::string v =
        rate_with_interval(res, a, [](const SeedRun& x) -> const Cell& { return x.any_noise[0]; });
    r << "| " << paper::kLearners[a] << " | " << v.substr(0, v.find(' ')) << " | "
      << v.substr(v.find('[') + 1, v.size() - v.find('[') - 2) << " |\n";
  }
  bool any_best = false;
  for (int a = 0; a < 3; ++a) any_best = any_best || res.runs[a][0].best.present();
  if (any_best) {
    r << "\nTraining also kept the model with the best greedy success on its validation starts "
         "(`train.select_seed`, "
         "never the evaluation seed) in `best/`; on the same evaluation starts:\n\n| learner | "
         "best/ | 95 % interval |\n|---|---|---|\n";
    for (int a = 0; a < 3; ++a) {
      if (!res.runs[a][0].best.present()) continue;
      const std::string v =
          rate_with_interval(res, a, [](const SeedRun& x) -> const Cell& { return x.best; });
      r << "| " << paper::kLearners[a] << " | " << v.substr(0, v.find(' ')) << " | "
        << v.substr(v.find('[') + 1, v.size() - v.find('[') - 2) << " |\n";
    }
  }
  r << "\n## Robustness\n\n![robustness](fig_robustness.png)\n\n";
  auto table = [&](const char* head, bool sigma) {
    r << "| " << head
      << " | homogeneous | paper | heterogeneous | paper | centralized | paper "
         "|\n|---|---|---|---|---|---|---|\n";
    for (int i = 0; i <= 5; ++i) {
      r << "| "
        << (i == 0 ? (sigma ? "no noise" : "no randomness")
                   : (sigma ? "σ = " + f1(0.1 * i) : std::to_string(10 * i) + " %"));
      for (int a = 0; a < 3; ++a) {
        const std::string v = rate_with_interval(res, a, [&](const SeedRun& x) -> const Cell& {
          return sigma ? x.noise[i] : x.random[i];
        });
        r << " | " << v << " | " << f3(sigma ? paper::kNoise[i][a] : paper::kRandom[i][a]);
      }
      r << " |\n";
    }
    r << "\n";
  };
  r << "State noise N(0, σ) on every controller input (ours: "
    << (multi ? "mean over seeds" : "the model") << " [95 % interval]):\n\n";
  table("noise", true);
  r << "Action randomness (with probability p a controller acts at random):\n\n";
  table("randomness", false);
  // The paper has no `any` starts: ours only, σ and p side by side.
  r << "The same on starts anywhere a user can place the robots (`--starts any`; the paper reports "
       "none):\n\n"
       "| σ / p | homogeneous, noise | heterogeneous, noise | centralized, noise | homogeneous, "
       "randomness | "
       "heterogeneous, randomness | centralized, randomness |\n|---|---|---|---|---|---|---|\n";
  for (int i = 0; i <= 5; ++i) {
    r << "| "
      << (i == 0 ? std::string("none") : f1(0.1 * i) + " / " + std::to_string(10 * i) + " %");
    for (int sigma = 1; sigma >= 0; --sigma)
      for (int a = 0; a < 3; ++a)
        r << " | " << rate_with_interval(res, a, [&](const SeedRun& x) -> const Cell& {
          return sigma ? x.any_noise[i] : x.any_random[i];
        });
    r << " |\n";
  }
  r << "\n";

  // With several members a version's interactions are each member's (the
  // 1 M version of a two-member run has seen 2 M in all). The learners may
  // train different numbers of members (2 homogeneous, 3 heterogeneous by
  // default): the label names each count.
  int members = 1;
  std::string counts;
  for (int a = 0; a < 2; ++a) {
    const int m = res.runs[a].empty() ? 1 : res.runs[a].front().trainings;
    members = std::max(members, m);
    counts += std::string(a ? ", " : "") + std::to_string(m) + " " + paper::kLearners[a];
  }
  const std::string early = members > 1
                                ? "1 M interactions of each member (members: " + counts + ")"
                                : "1 M interactions";
  r << "## Cooperation: ΔQ\n\n| model version | homogeneous | paper | heterogeneous | paper "
       "|\n|---|---|---|---|---|\n";
  for (int v = 0; v < 2; ++v) {
    r << "| " << (v == 0 ? early : "final");
    for (int a = 0; a < 2; ++a) {
      auto get = [v](const SeedRun& x) -> const Cell& { return v == 0 ? x.early : x.noise[0]; };
      const Cell& c = get(res.runs[a][0]);
      std::string s = "n/a";
      if (std::isfinite(c.dq_mean)) {
        if (multi) {
          const Summary m = across(res.runs[a], [&](const SeedRun& x) { return get(x).dq_mean; });
          s = f2(m.mean) + " [" + f2(m.ci95.lo) + " – " + f2(m.ci95.hi) + "]";
        } else {
          s = f2(c.dq_mean) + " ± " + f2(c.dq_std);
        }
      }
      r << " | " << s << " | " << paper::kDeltaQ[v][a];
    }
    r << " |\n";
  }
  r << "\n"
    << (multi ? "Ours: the mean over seeds of each model's mean ΔQ over its trials [95 % interval "
                "across seeds]; "
                "the paper's: mean ± standard deviation over its trials. "
              : "Mean ± standard deviation over the trials, as in the paper. ")
    << "Success at " << early << ": homogeneous "
    << f3(across(res.runs[0], [](const SeedRun& x) { return x.early.rate; }).mean)
    << ", heterogeneous "
    << f3(across(res.runs[1], [](const SeedRun& x) { return x.early.rate; }).mean) << ".\n\n";
  r << "Case study (case 3, final models of seed 1): the trajectory of each decentralized learner, "
       "and the max-Q of "
       "both robots along it as valued by the 1 M, 3 M (or the nearest saved) and final model "
       "versions"
    << (members > 1 ? " (each member's interactions)" : "") << ".\n\n";
  for (int a = 0; a < 2; ++a)
    r << "- " << paper::kLearners[a] << ": " << res.case_study[a].outcome << " in "
      << res.case_study[a].steps << " steps; " << res.case_study[a].versions
      << ".\n\n  ![case study " << paper::kLearners[a] << "](fig_case_study_" << paper::kLearners[a]
      << ".png)\n\n";

  r << "## Case study: the 9 presets\n\n";
  r << "Time consumed (steps to success), distance travelled (both robots, m) and ΔQ of seed 1's "
       "models; the paper's "
       "value in brackets. A failed case shows its outcome.\n\n";
  r << "| case | time homo. | time hete. | time cent. | distance homo. | distance hete. | distance "
       "cent. | ΔQ homo. | ΔQ hete. |\n"
       "|---|---|---|---|---|---|---|---|---|\n";
  auto paper_value = [](double v, bool dist) {
    return v < 0 ? std::string("N/A") : dist ? f2(v) : std::to_string(int(v));
  };
  for (int i = 0; i < 9; ++i) {
    r << "| " << i + 1;
    for (int a = 0; a < 3; ++a) {
      const auto& c = res.runs[a][0].cases.cases.at(size_t(i));
      r << " | " << (c.outcome == "success" ? std::to_string(c.steps) : c.outcome) << " ("
        << paper_value(paper::kCaseTime[i][a], false) << ")";
    }
    for (int a = 0; a < 3; ++a)
      r << " | " << f2(res.runs[a][0].cases.cases.at(size_t(i)).distance) << " ("
        << paper_value(paper::kCaseDistance[i][a], true) << ")";
    for (int a = 0; a < 2; ++a)
      r << " | " << f2(res.runs[a][0].cases.cases.at(size_t(i)).delta_q) << " ("
        << f2(paper::kCaseDeltaQ[i][a]) << ")";
    r << " |\n";
  }
  r << "\nSuccesses out of 9: ";
  for (int a = 0; a < 3; ++a) {
    r << (a ? ", " : "") << paper::kLearners[a] << " " << res.runs[a][0].cases.success;
    if (multi)
      r << " (mean over seeds "
        << f1(across(res.runs[a], [](const SeedRun& x) { return double(x.cases.success); }).mean)
        << ")";
  }
  r << " (paper: 9, 8, 8).\n\n![the 9 cases](fig_cases_grid.png)\n\n";
  if (!res.cross_play.rows.empty()) r << cross_play_section(res);
  r << "## Findings\n\n" << findings(res) << "\n";
  r << "## Time taken\n\n| part | time |\n|---|---|\n";
  for (const auto& t : res.timings) r << "| " << t.first << " | " << f1(t.second) << " s |\n";
  write_file_atomically((fs::path(out_) / "report.md").string(), r.str());
}

}  // namespace rodcarry::reproduce
