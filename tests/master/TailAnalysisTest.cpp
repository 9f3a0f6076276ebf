// The section 5.3.7 classification of a tail's frequency against the legs'
// and the tail's moment of inertia (the runs themselves: TailsTest in
// tests/integration).

#include <gtest/gtest.h>

#include "sinew/master/analysis/TailAnalysis.hpp"

namespace sinew::master {
namespace {

TEST(TailAnalysis, TailFrequencyNearAHarmonicOrSlowOrNeither) {
  EXPECT_EQ(tail_coupling(1.0, 1.0), "1x");
  EXPECT_EQ(tail_coupling(1.0, 1.09), "1x");
  EXPECT_EQ(tail_coupling(1.0, 0.91), "1x");
  EXPECT_EQ(tail_coupling(1.0, 1.2), "none");
  EXPECT_EQ(tail_coupling(2.0, 1.0), "0.5x");
  EXPECT_EQ(tail_coupling(0.8, 1.6), "2x");
  EXPECT_EQ(tail_coupling(2.0, 0.19), "slow") << "under a tenth of the legs'";
  EXPECT_EQ(tail_coupling(2.0, 0.21), "none");
  EXPECT_EQ(tail_coupling(0.0, 1.0), "none") << "legs that do not oscillate";
}

// A solid cylinder about a perpendicular axis through one end.
TEST(TailAnalysis, MomentOfInertiaAboutTheHinge) {
  EXPECT_DOUBLE_EQ(tail_inertia(0.006, 0.182, 0.004),
                   0.006 * (0.004 * 0.004 / 4 + 0.182 * 0.182 / 3));
  EXPECT_DOUBLE_EQ(tail_inertia(2.0, 3.0, 0.0), 6.0) << "a thin rod: m l^2 / 3";
}

}  // namespace
}  // namespace sinew::master
