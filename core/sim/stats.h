#pragma once
// The paper's cooperation metric and the statistics of reports and sweeps
// (docs/design.md §5).
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <vector>

namespace rodcarry {

// ΔQ of one episode: (1/T) Σ_t |max_a Q_1(s_t, a) − max_a Q_2(s_t, a)|.
struct DeltaQ {
  double sum = 0;
  int steps = 0;
  void add(double q1, double q2) {
    sum += std::abs(q1 - q2);
    ++steps;
  }
  double mean() const { return steps > 0 ? sum / steps : 0.0; }
};
// ΔQ of a recorded episode (max-Q of robots 1 and 2 per step).
double delta_q(const std::vector<std::array<float, 2>>& max_q);

struct Interval {
  double lo = 0, hi = 0;
};
// Wilson score interval of a binomial proportion (95 % for z = 1.96).
Interval wilson_interval(int successes, int trials, double z = 1.959963984540054);

// Quantile of Student's t distribution with `df` degrees of freedom.
double student_t_quantile(double p, int df);

// Mean, sample standard deviation (n − 1), the 95 % Student-t interval of the
// mean (empty for n < 2), and the extremes.
struct Summary {
  int n = 0;
  double mean = 0, std = 0, min = 0, max = 0;
  Interval ci95;
};
Summary summarize(const Eigen::VectorXd& values);

// Mean and population standard deviation (the paper's "mean ± std" over trials).
struct MeanStd {
  double mean = 0, std = 0;
};
MeanStd mean_std(const std::vector<double>& values);

// mean_std over values given one at a time (the same sums, in the same order).
class RunningMeanStd {
 public:
  void add(double x) { sum_ += x, sum2_ += x * x, ++n_; }
  MeanStd get() const;

 private:
  double sum_ = 0, sum2_ = 0;
  size_t n_ = 0;
};

}  // namespace rodcarry
