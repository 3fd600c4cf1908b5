#include "core/sim/stats.h"

#include <algorithm>
#include <limits>

namespace rodcarry {

double delta_q(const std::vector<std::array<float, 2>>& max_q) {
  DeltaQ d;
  for (const auto& q : max_q) d.add(q[0], q[1]);
  return d.mean();
}

Interval wilson_interval(int k, int n, double z) {
  if (n <= 0) return {0, 0};
  const double p = double(k) / n, d = 1 + z * z / n;
  const double c = (p + z * z / (2.0 * n)) / d;
  const double h = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / d;
  // At no or every success the bound is exactly 0 or 1 (c − h and c + h
  // are, but not in floating point).
  return {k <= 0 ? 0.0 : std::max(0.0, c - h), k >= n ? 1.0 : std::min(1.0, c + h)};
}

namespace {
// Regularized incomplete beta I_x(a, b) by its continued fraction (modified
// Lentz), with the symmetry I_x(a, b) = 1 − I_{1−x}(b, a) for convergence.
double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  if (x > (a + 1) / (a + b + 2)) return 1 - incomplete_beta(b, a, 1 - x);
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x)) /
                       a;
  const double tiny = 1e-300;
  double f = 1, c = 1, d = 0;
  for (int i = 0; i <= 400; ++i) {
    const int m = i / 2;
    double num;
    if (i == 0)
      num = 1;
    else if (i % 2 == 0)
      num = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m));
    else
      num = -((a + m) * (a + b + m) * x) / ((a + 2 * m) * (a + 2 * m + 1));
    d = 1 + num * d;
    d = std::abs(d) < tiny ? tiny : d;
    d = 1 / d;
    c = 1 + num / c;
    c = std::abs(c) < tiny ? tiny : c;
    const double cd = c * d;
    f *= cd;
    if (std::abs(1 - cd) < 1e-15) break;
  }
  return front * (f - 1);
}

double student_t_cdf(double t, int df) {
  const double x = df / (df + t * t);
  const double tail = 0.5 * incomplete_beta(0.5 * df, 0.5, x);
  return t >= 0 ? 1 - tail : tail;
}
}  // namespace

double student_t_quantile(double p, int df) {
  if (df < 1 || !(p > 0 && p < 1)) return std::numeric_limits<double>::quiet_NaN();
  double lo = -1e4, hi = 1e4;  // the CDF is monotone: bisect to double precision
  for (int i = 0; i < 200 && hi - lo > 1e-12 * std::max(1.0, std::abs(lo)); ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, df) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Summary summarize(const Eigen::VectorXd& v) {
  Summary s;
  s.n = int(v.size());
  if (s.n == 0) return s;
  s.mean = v.mean();
  s.min = v.minCoeff();
  s.max = v.maxCoeff();
  if (s.n >= 2) {
    s.std = std::sqrt((v.array() - s.mean).square().sum() / (s.n - 1));
    const double h = student_t_quantile(0.975, s.n - 1) * s.std / std::sqrt(double(s.n));
    s.ci95 = {s.mean - h, s.mean + h};
  } else {
    s.ci95 = {s.mean, s.mean};
  }
  return s;
}

MeanStd mean_std(const std::vector<double>& v) {
  // Sequential sums in trial order, so a report's figures do not depend on
  // how a vector library groups the additions.
  RunningMeanStd r;
  for (double x : v) r.add(x);
  return r.get();
}

MeanStd RunningMeanStd::get() const {
  MeanStd m;
  if (n_ == 0) return m;
  m.mean = sum_ / double(n_);
  m.std = std::sqrt(std::max(0.0, sum2_ / double(n_) - m.mean * m.mean));
  return m;
}

}  // namespace rodcarry
