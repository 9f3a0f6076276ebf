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

// R: p.adjust(c(0.01, 0.04, 0.03, 0.005), "holm") = 0.03 0.06 0.06 0.02
TEST(Stats, HolmCorrectionAsR) {
  const std::vector<double> p{0.01, 0.04, 0.03, 0.005};
  const auto h = holm(p);
  ASSERT_EQ(h.size(), 4u);
  EXPECT_DOUBLE_EQ(h[0], 0.03);
  EXPECT_DOUBLE_EQ(h[1], 0.06);
  EXPECT_DOUBLE_EQ(h[2], 0.06);
  EXPECT_DOUBLE_EQ(h[3], 0.02);
  const std::vector<double> big{0.5, 0.6};
  EXPECT_DOUBLE_EQ(holm(big)[0], 1.0);  // capped at 1
  EXPECT_DOUBLE_EQ(holm(big)[1], 1.0);
  EXPECT_TRUE(holm({}).empty());
}

}  // namespace
}  // namespace sinew::stats
