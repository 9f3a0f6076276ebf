#pragma once

#include <span>
#include <vector>

namespace sinew::stats {

struct Summary {
  int n = 0;
  double mean = 0.0;
  double sd = 0.0;    // sample standard deviation (n - 1)
  double ci95 = 0.0;  // half-width of the 95% confidence interval of the mean (Student's t)
  double median = 0.0;
};
Summary summarize(std::span<const double> values);

// Two-sided p-value of the Wilcoxon rank-sum (Mann-Whitney U) test of a
// against b, as R's wilcox.test computes it by default: the exact
// distribution when both samples are under 50 and there are no ties, else
// the normal approximation with tie correction and continuity correction.
// 1 if either sample is empty.
double rank_sum_p(std::span<const double> a, std::span<const double> b);

// Holm's step-down correction of a family of p-values (R's p.adjust(p,
// "holm")): the i-th smallest is multiplied by (m - i + 1), made
// non-decreasing in that order and capped at 1. Same order as p.
std::vector<double> holm(std::span<const double> p);

}  // namespace sinew::stats
