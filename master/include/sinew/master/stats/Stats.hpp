#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace sinew::stats {

struct Summary {
  int n = 0;
  double mean = 0.0;
  double sd = 0.0;    // sample standard deviation (n - 1)
  double ci95 = 0.0;  // half-width of the 95% confidence interval of the mean (Student's t)
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;
};
Summary summarize(std::span<const double> values);

// Two-sided p-value of the Wilcoxon rank-sum (Mann-Whitney U) test of a
// against b, as R's wilcox.test computes it by default: the exact
// distribution when both samples are under 50 and there are no ties, else
// the normal approximation with tie correction and continuity correction.
// 1 if either sample is empty.
double rank_sum_p(std::span<const double> a, std::span<const double> b);

// The smallest two-sided p-value the exact rank-sum test can give for
// samples of n1 and n2 (all of one above all of the other): 2 / C(n1 + n2,
// n1), at most 1. With 3 and 3 runs it is 0.1: no difference can reach 0.05.
double rank_sum_min_p(std::size_t n1, std::size_t n2);

// Spearman's rank correlation of x and y (Pearson's r of their midranks);
// 0 if they differ in size, hold fewer than 3 pairs, or either is constant.
double spearman(std::span<const double> x, std::span<const double> y);

// Holm's step-down adjustment of a family of p-values (Holm 1979), in the
// order given: controls the chance of any false positive among them.
std::vector<double> holm(std::span<const double> p);

// Student's paired t-test of a against b (pairs in order; R's t.test with
// paired = TRUE): the mean of a - b, t = mean / (sd / sqrt(n)) on n - 1
// degrees of freedom, and its two-sided p-value. With fewer than 2 pairs, or
// sizes that differ, p is 1; differences that are all equal give t = +-inf
// and p = 0 (or t = 0 and p = 1 if they are all 0).
struct PairedT {
  int n = 0;
  double mean_difference = 0.0;
  double t = 0.0;
  int df = 0;
  double p = 1.0;
};
PairedT paired_t(std::span<const double> a, std::span<const double> b);

// Two-sided p-value of the Wilcoxon signed-rank test of the pairs a - b, as
// R's wilcox.test(a, b, paired = TRUE) computes it: zero differences are
// dropped; the exact distribution when fewer than 50 remain and their
// magnitudes have no ties, else the normal approximation with tie
// correction and continuity correction. 1 if no pair differs or the sizes
// differ.
double signed_rank_p(std::span<const double> a, std::span<const double> b);

// The least-squares fit y = c0 + c1 x + c2 x^2 (R's lm(y ~ x + I(x^2))):
// its coefficients, R^2, and the p-value of the F test of the model against
// a constant (2 and n - 3 degrees of freedom). With fewer than 4 points, or
// x taking fewer than 3 values, nothing is fitted (`fitted` false, p 1).
struct QuadraticFit {
  int n = 0;
  bool fitted = false;
  double c0 = 0.0, c1 = 0.0, c2 = 0.0;
  double r2 = 0.0;
  double f = 0.0;
  double p = 1.0;
};
QuadraticFit quadratic_fit(std::span<const double> x, std::span<const double> y);

}  // namespace sinew::stats
