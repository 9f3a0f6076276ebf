// The statistics of experiment summaries, against values R computes.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sinew/master/Stats.hpp"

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

}  // namespace
}  // namespace sinew::stats
