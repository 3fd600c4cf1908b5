#pragma once
// One evaluated cell of the reproduction report: a model version of one run
// under one setting (starts, σ, p, or the 9 presets), cached as JSON in
// DIR/cells/ with the model's fingerprint (model_fingerprint), so a rerun
// takes it from there while that model is unchanged.
#include <cmath>
#include <string>
#include <vector>

#include "core/sim/config.h"
#include "core/sim/evaluator.h"

namespace rodcarry::reproduce {

struct CaseRow {
  std::string outcome;
  int steps = 0;
  double distance = 0, delta_q = NAN;
};

struct Cell {
  int trials = 0, success = 0, wall = 0, timeout = 0;
  double rate = 0, mean_steps = NAN, dq_mean = NAN, dq_std = NAN, seconds = 0;
  std::vector<CaseRow> cases;  // the presets' cells: one row per case
  bool present() const { return trials > 0; }
};

struct CellKey {
  std::string model;  // the model directory (a run's final/, best/ or checkpoint), or "scripted"
  std::string tag;    // names the model in the cache file: "homogeneous_s1_final"
  StartDistribution starts = StartDistribution::Paper;
  double sigma = 0, p = 0;
  bool presets = false;
  // Cross-play: robot 2 driven by this controller instead (a model directory,
  // "scripted", "random" or "same"; empty: the model drives both), acting at
  // random with probability partner_epsilon (core/sim/partner.h).
  std::string partner;
  double partner_epsilon = 0;
};

class CellCache {
 public:
  CellCache(std::string dir, int trials, uint64_t seed, TaskConfig task);
  // The cell, from the cache or evaluated now (then cached).
  Cell get(const CellKey& key);
  int run() const { return run_; }
  int cached() const { return cached_; }

 private:
  std::string dir_;
  int trials_;
  uint64_t seed_;
  TaskConfig task_;
  int run_ = 0, cached_ = 0;
};

}  // namespace rodcarry::reproduce
