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

}  // namespace sinew::stats
