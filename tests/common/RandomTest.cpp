#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/Seeds.hpp"

namespace sinew {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a(5), b(5), c(6);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    EXPECT_NE(x, c.next_u64());
  }
}

TEST(Rng, StateRestoresExactlyIncludingTheSpareNormal) {
  Rng a(11);
  a.normal();  // leaves a cached spare deviate
  Rng b;
  b.set_state(a.state());
  EXPECT_EQ(a, b);
  for (int i = 0; i < 50; ++i)
    EXPECT_EQ(a.normal(), b.normal());
  EXPECT_THROW(b.set_state("1 2 three"), Error);
}

TEST(Rng, UniformAndBelowStayInRange) {
  Rng r(1);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const auto k = r.below(7);
    ASSERT_LT(k, 7u);
    ++counts[k];
  }
  for (int c : counts)
    EXPECT_NEAR(c, 10000, 500);  // > 5 sigma
}

TEST(Rng, NormalHasUnitMoments) {
  Rng r(2);
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    sum += x;
    sq += x * x;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sq / n - mean * mean, 1.0, 0.02);
}

TEST(Seeds, EvaluationSeedsAreDistinctAndPositional) {
  std::set<std::uint64_t> seen;
  for (std::uint32_t g = 0; g < 20; ++g) {
    for (std::uint32_t i = 0; i < 50; ++i) {
      for (std::uint32_t t = 0; t < 3; ++t)
        seen.insert(evaluation_seed(1, g, i, t));
    }
  }
  EXPECT_EQ(seen.size(), 20u * 50 * 3);
  EXPECT_EQ(evaluation_seed(1, 2, 3, 0), evaluation_seed(1, 2, 3, 0));
  EXPECT_NE(evaluation_seed(1, 2, 3, 0), evaluation_seed(2, 2, 3, 0));
  EXPECT_NE(evaluation_seed(1, 2, 3, 0), evaluation_seed(1, 3, 2, 0));
}

}  // namespace
}  // namespace sinew
