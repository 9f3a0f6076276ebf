// The statistics of experiment summaries, against values R computes.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sinew/master/stats/Stats.hpp"

namespace sinew::stats {
namespace {

TEST(Stats, SummaryOfASample) {
  const std::vector<double> v{2, 4, 4, 4, 5, 5, 7, 9};
  const Summary s = summarize(v);
  EXPECT_EQ(s.n, 8);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, 2.13809, 1e-5);
  EXPECT_NEAR(s.ci95, 2.365 * 2.13809 / std::sqrt(8.0), 1e-4);  // t(7) = 2.365
  EXPECT_DOUBLE_EQ(s.median, 4.5);
}

// R: wilcox.test(c(1.1, 2.2, 3.3, 4.4), c(5.5, 6.6, 7.7, 8.8))$p.value = 0.02857143
TEST(Stats, ExactRankSumWithoutTies) {
  const std::vector<double> a{1.1, 2.2, 3.3, 4.4}, b{5.5, 6.6, 7.7, 8.8};
  EXPECT_NEAR(rank_sum_p(a, b), 0.02857143, 1e-7);
  EXPECT_NEAR(rank_sum_p(b, a), 0.02857143, 1e-7);
}

// R: wilcox.test(c(1, 3, 5, 7, 9), c(2, 4, 6, 8, 10))$p.value = 0.6904762
TEST(Stats, ExactRankSumInterleaved) {
  const std::vector<double> a{1, 3, 5, 7, 9}, b{2, 4, 6, 8, 10};
  EXPECT_NEAR(rank_sum_p(a, b), 0.6904762, 1e-7);
}

// R: wilcox.test(c(1, 2, 2, 3, 4), c(2, 3, 5, 6, 6), exact = FALSE)$p.value
//    = 0.1105 (normal approximation with tie and continuity corrections)
TEST(Stats, RankSumWithTiesUsesTheNormalApproximation) {
  const std::vector<double> a{1, 2, 2, 3, 4}, b{2, 3, 5, 6, 6};
  EXPECT_NEAR(rank_sum_p(a, b), 0.1104920, 1e-6);
}

TEST(Stats, IdenticalSamplesGiveOne) {
  const std::vector<double> a{1, 1, 1}, b{1, 1, 1};
  EXPECT_DOUBLE_EQ(rank_sum_p(a, b), 1.0);
  EXPECT_DOUBLE_EQ(rank_sum_p(a, {}), 1.0);
}

// The exact test's most extreme split: 2 / C(n1 + n2, n1).
TEST(Stats, SmallestReachablePValue) {
  EXPECT_DOUBLE_EQ(rank_sum_min_p(1, 1), 1.0);
  EXPECT_DOUBLE_EQ(rank_sum_min_p(1, 5), 1.0 / 3.0);
  EXPECT_NEAR(rank_sum_min_p(3, 3), 0.1, 1e-12);
  EXPECT_NEAR(rank_sum_min_p(5, 5), 2.0 / 252.0, 1e-12);
  EXPECT_DOUBLE_EQ(rank_sum_min_p(0, 4), 1.0);
  // It is what the test gives for fully separated samples.
  const std::vector<double> a{1, 2, 3}, b{4, 5, 6};
  EXPECT_NEAR(rank_sum_p(a, b), rank_sum_min_p(3, 3), 1e-12);
}

// R: p.adjust(c(0.01, 0.04, 0.03, 0.5), "holm") = 0.04 0.09 0.09 0.50
// Against R: cor(x, y, method = "spearman"), which is Pearson's r of the
// midranks, so ties count as R counts them.
TEST(Stats, SpearmanRankCorrelation) {
  const std::vector<double> x{1, 2, 3, 4, 5}, up{2, 4, 9, 16, 100}, down{5, 4, 3, 2, 1};
  EXPECT_DOUBLE_EQ(spearman(x, up), 1.0);
  EXPECT_DOUBLE_EQ(spearman(x, down), -1.0);
  const std::vector<double> tied_x{1, 2, 2, 3}, tied_y{1, 3, 2, 4};
  EXPECT_NEAR(spearman(tied_x, tied_y), 0.9486833, 1e-7);
  const std::vector<double> constant{7, 7, 7, 7};
  EXPECT_EQ(spearman(tied_x, constant), 0.0);
  EXPECT_EQ(spearman(x, tied_y), 0.0) << "sizes differ";
}

TEST(Stats, HolmAdjustment) {
  const std::vector<double> p{0.01, 0.04, 0.03, 0.5};
  const auto adjusted = holm(p);
  ASSERT_EQ(adjusted.size(), 4u);
  EXPECT_NEAR(adjusted[0], 0.04, 1e-12);
  EXPECT_NEAR(adjusted[1], 0.09, 1e-12);
  EXPECT_NEAR(adjusted[2], 0.09, 1e-12);
  EXPECT_NEAR(adjusted[3], 0.5, 1e-12);
  EXPECT_TRUE(holm(std::vector<double>{}).empty());
  EXPECT_DOUBLE_EQ(holm(std::vector<double>{0.7, 0.6})[0], 1.0);  // capped at 1
}

// R: t.test(a, b, paired = TRUE): t = 2.846965, df = 9, p-value = 0.01918
// (scipy.stats.ttest_rel agrees).
TEST(Stats, PairedTTest) {
  const std::vector<double> a{1.1, 2.3, 0.4, 5.6, 3.3, 2.2, 1.9, 4.0, 3.15, 0.75};
  const std::vector<double> b{0.9, 2.0, 0.8, 4.1, 2.0, 2.55, 1.0, 3.3, 2.2, 0.1};
  const PairedT r = paired_t(a, b);
  EXPECT_EQ(r.n, 10);
  EXPECT_EQ(r.df, 9);
  EXPECT_NEAR(r.mean_difference, 0.575, 1e-12);
  EXPECT_NEAR(r.t, 2.8469649, 1e-6);
  EXPECT_NEAR(r.p, 0.0191839, 1e-6);
  const PairedT swapped = paired_t(b, a);
  EXPECT_NEAR(swapped.t, -r.t, 1e-12);
  EXPECT_NEAR(swapped.p, r.p, 1e-12);
}

TEST(Stats, PairedTTestEdgeCases) {
  const std::vector<double> a{1, 2, 3}, same{1, 2, 3}, shifted{0, 1, 2}, two{1, 2};
  EXPECT_EQ(paired_t(a, same).p, 1.0) << "no difference at all";
  EXPECT_EQ(paired_t(a, shifted).p, 0.0) << "every pair differs by the same amount";
  EXPECT_TRUE(std::isinf(paired_t(a, shifted).t));
  EXPECT_EQ(paired_t(a, two).p, 1.0) << "sizes differ";
  EXPECT_EQ(paired_t(std::vector<double>{1}, std::vector<double>{2}).p, 1.0) << "one pair";
}

// R: wilcox.test(a, b, paired = TRUE)$p.value = 0.03710938, exact (V = 48;
// no zero and no tie among the |a - b|); also by enumerating all 2^10 signs.
TEST(Stats, ExactSignedRank) {
  const std::vector<double> a{1.1, 2.3, 0.4, 5.6, 3.3, 2.2, 1.9, 4.0, 3.15, 0.75};
  const std::vector<double> b{0.9, 2.0, 0.8, 4.1, 2.0, 2.55, 1.0, 3.3, 2.2, 0.1};
  EXPECT_NEAR(signed_rank_p(a, b), 0.037109375, 1e-12);
  EXPECT_NEAR(signed_rank_p(b, a), 0.037109375, 1e-12);
  // All five differences positive: the smallest p five pairs can give, 2 / 2^5.
  const std::vector<double> up{2, 3, 4, 5, 6}, down{1, 1, 1, 1, 1};
  EXPECT_NEAR(signed_rank_p(up, down), 0.0625, 1e-12);
}

// R: wilcox.test(1:8, c(0, 1, 3, 2, 3, 4, 9, 6), paired = TRUE, exact = FALSE)
// drops the zero difference, ranks 1, 1, 2, 2, 2, -2, 2 with ties and gives
// p = 0.1352 (scipy.stats.wilcoxon with correction = True agrees).
TEST(Stats, SignedRankWithTiesAndZerosUsesTheNormalApproximation) {
  const std::vector<double> a{1, 2, 3, 4, 5, 6, 7, 8}, b{0, 1, 3, 2, 3, 4, 9, 6};
  EXPECT_NEAR(signed_rank_p(a, b), 0.1352085, 1e-6);
  EXPECT_EQ(signed_rank_p(a, a), 1.0) << "every difference zero";
  EXPECT_EQ(signed_rank_p(a, std::vector<double>{1, 2}), 1.0) << "sizes differ";
}

// R: lm(y ~ x + I(x^2)) on these 10 points: coefficients 1.081, -0.09967,
// -0.01121; R^2 = 0.9842; F = 217.5 on 2 and 7 df, p = 4.997e-07
// (numpy.polyfit and scipy.stats.f.sf agree).
TEST(Stats, QuadraticRegression) {
  const std::vector<double> x{0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0};
  const std::vector<double> y{1.02, 0.95, 0.97, 0.80, 0.77, 0.70, 0.55, 0.52, 0.40, 0.31};
  const QuadraticFit fit = quadratic_fit(x, y);
  EXPECT_EQ(fit.n, 10);
  EXPECT_TRUE(fit.fitted);
  EXPECT_NEAR(fit.c0, 1.081, 1e-9);
  EXPECT_NEAR(fit.c1, -0.09966667, 1e-7);
  EXPECT_NEAR(fit.c2, -0.01121212, 1e-7);
  EXPECT_NEAR(fit.r2, 0.98416408, 1e-7);
  EXPECT_NEAR(fit.f, 217.516483, 1e-4);
  EXPECT_NEAR(fit.p, 4.9974888e-07, 1e-12);
}

TEST(Stats, QuadraticRegressionNeedsThreeDistinctXAndFourPoints) {
  const std::vector<double> x{1, 1, 2, 2, 2}, y{1, 2, 3, 4, 5};
  EXPECT_FALSE(quadratic_fit(x, y).fitted) << "two distinct x: a parabola is not determined";
  EXPECT_EQ(quadratic_fit(x, y).p, 1.0);
  EXPECT_FALSE(quadratic_fit(std::vector<double>{1, 2, 3}, std::vector<double>{1, 4, 9}).fitted)
      << "three points leave no residual degree of freedom";
  const std::vector<double> xs{1, 2, 3, 4, 5}, exact{3, 9, 19, 33, 51};  // 1 + 2x^2
  const QuadraticFit fit = quadratic_fit(xs, exact);
  EXPECT_NEAR(fit.c2, 2.0, 1e-9);
  EXPECT_NEAR(fit.r2, 1.0, 1e-12);
  EXPECT_LT(fit.p, 1e-12) << "an exact fit";
  EXPECT_EQ(quadratic_fit(xs, std::vector<double>{2, 2, 2, 2, 2}).r2, 0.0) << "constant y";
}

}  // namespace
}  // namespace sinew::stats
