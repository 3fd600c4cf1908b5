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

struct Results {
  bool full = false;
  int seeds = 1, trials = 200;
  size_t trained_here = 0,
         runs_total = 0;  // full: how many of the sweep's runs this command trained, of how many
  std::vector<SeedRun> runs[3];
  CaseStudy case_study[2];
  std::vector<std::pair<std::string, double>> timings;
};

// DIR/report.md from the results (atomically).
void write_report(const std::string& out, const Results& r);

}  // namespace rodcarry::reproduce
