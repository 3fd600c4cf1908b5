#pragma once
// What `rodcarry reproduce` measured: per learner, one SeedRun per training
// seed with its evaluated cells; the report (report.cpp) is written from it.
#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "app/reproduce/cells.h"
#include "core/sim/progress.h"
#include "core/sim/stats.h"

namespace rodcarry::reproduce {

// One training run of one learner (one seed) and its cells.
struct SeedRun {
  uint64_t seed = 1;
  std::string root;  // the run directory
  Cell noise[6], random[6], cases, early, best;
  // The same robustness cells on `any` starts; any_noise[0] is success on them.
  Cell any_noise[6], any_random[6];
  int64_t best_at = 0;
  int64_t interactions = 0, episodes = 0;  // every member's
  int trainings = 1;  // members trained side by side (a version's interactions are each one's)
  double seconds = 0, last100 = 0;
  std::vector<EpisodeRow> progress;
};

// A quantity across seeds: its mean, and the Student-t interval when there
// are several seeds.
inline Summary across(const std::vector<SeedRun>& runs,
                      const std::function<double(const SeedRun&)>& f) {
  Eigen::VectorXd v(Eigen::Index(runs.size()));
  for (size_t i = 0; i < runs.size(); ++i) v[Eigen::Index(i)] = f(runs[i]);
  return summarize(v);
}

struct CaseStudy {
  int steps = 0;
  std::string outcome, versions;
};

// The cross-play table (docs/design.md, "Partners"): robot 1 driven by each
// row's controller, robot 2 by each column's, on `any` starts.
struct CrossPlay {
  std::vector<std::string> rows, columns;  // their names in the report
  std::vector<std::string> models;         // each row's model directory ("scripted" for it)
  std::vector<std::vector<Cell>> cells;    // [row][column]
  std::vector<Cell> own;  // each row's controller driving both robots, as eval runs it alone
  int pairs = 0;          // the first `pairs` columns are the rows' controllers, in row order
  double epsilon = 0.3;   // of the ε-noisy partners
};

struct Results {
  bool full = false;
  int seeds = 1, trials = 200;
  size_t trained_here = 0,
         runs_total = 0;  // full: how many of the sweep's runs this command trained, of how many
  int trained_at_once = 1,
      threads_per_training = 1;  // full: trainings at once; the most threads one keeps busy
  std::vector<SeedRun> runs[3];
  CaseStudy case_study[2];
  CrossPlay cross_play;
  std::vector<std::pair<std::string, double>> timings;
};

// DIR/report.md from the results (atomically).
void write_report(const std::string& out, const Results& r);

}  // namespace rodcarry::reproduce
