#include <gtest/gtest.h>

#include <cmath>

#include "sinew/common/Random.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/common/neat/Network.hpp"
#include "sinew/tasks/PoleBalancing.hpp"

namespace sinew::tasks {
namespace {

const neat::Network::Options kFeedForward{v1::NeatNetworkConfig::FEED_FORWARD, 0.5};

TEST(SinglePole, OneStepFromRest) {
  // Force +10 N on a resting cart: x_acc = 9.7561, theta_acc = -14.634 (by
  // hand from NEAT 1.2.1's equations), one Euler step of 0.02 s.
  SinglePole p;
  p.step(true);
  EXPECT_EQ(p.x, 0.0);
  EXPECT_EQ(p.theta, 0.0);
  EXPECT_NEAR(p.x_dot, 0.1951219512195122, 1e-15);
  EXPECT_NEAR(p.theta_dot, -0.2926829268292683, 1e-15);
  SinglePole q;
  q.step(false);
  EXPECT_EQ(q.x_dot, -p.x_dot);  // mirror image
}

TEST(SinglePole, PushingOneWayFails) {
  SinglePole p;
  int steps = 0;
  while (!p.failed() && steps < 1000) {
    p.step(true);
    ++steps;
  }
  EXPECT_TRUE(p.failed());
  EXPECT_LT(p.theta, 0.0);  // the cart runs right, the pole falls left
  EXPECT_LT(steps, 100);
}

TEST(SinglePole, RandomStartsStayOnTheirGrids) {
  Rng rng(1);
  for (int i = 0; i < 1000; ++i) {
    const SinglePole p = random_single_pole(rng);
    EXPECT_GE(p.x, -2.4);
    EXPECT_LT(p.x, 2.4);
    EXPECT_GE(p.theta, -0.2);
    EXPECT_LT(p.theta, 0.2);
    EXPECT_GE(p.x_dot, -1.0);
    EXPECT_LT(p.theta_dot, 1.5);
  }
}

TEST(DoublePole, DerivativesAtTheStandardStart) {
  // No force (output 0.5), long pole at 0.07 rad: values worked out by hand
  // from NEAT 1.2.1's equations.
  const auto d = DoublePole::derivatives(0.5, DoublePole::standard_start());
  EXPECT_EQ(d[0], 0.0);
  EXPECT_EQ(d[2], 0.0);
  EXPECT_EQ(d[4], 0.0);
  EXPECT_NEAR(d[1], -0.04989176577694153, 1e-15);
  EXPECT_NEAR(d[3], 1.1028142271445174, 1e-14);
  EXPECT_NEAR(d[5], 0.7483764866541228, 1e-14);
  // Full force: 10 N to the right.
  const auto right = DoublePole::derivatives(1.0, DoublePole::State{});
  EXPECT_NEAR(right[1], 10.0 / (1.0 + 0.1 * 0.25 + 0.01 * 0.25), 1e-12);
  EXPECT_LT(right[3], 0.0);
}

// One action (two RK4 steps of 0.01 s) against 20,000 tiny Euler steps.
TEST(DoublePole, RungeKuttaMatchesAFineIntegration) {
  const DoublePole::State start = {0.1, -0.2, 0.05, 0.3, -0.02, 0.1};
  DoublePole rk(start);
  rk.act(0.8);
  DoublePole::State s = start;
  constexpr int kSteps = 20000;
  const double h = 0.02 / kSteps;
  for (int i = 0; i < kSteps; ++i) {
    const auto d = DoublePole::derivatives(0.8, s);
    for (int k = 0; k < 6; ++k)
      s[k] += h * d[k];
  }
  for (int k = 0; k < 6; ++k)
    EXPECT_NEAR(rk.state()[k], s[k], 2e-5) << "state " << k;
}

TEST(DoublePole, UnforcedPolesFall) {
  DoublePole pole;
  double last = pole.state()[2];
  int steps = 0;
  while (!pole.failed()) {
    pole.act(0.5);
    ++steps;
    EXPECT_GT(pole.state()[2], last);  // the long pole keeps falling
    last = pole.state()[2];
    ASSERT_LT(steps, 10000);
  }
  // The short pole goes first: pushed back by the cart the falling long
  // pole accelerates, it passes 36 degrees while the long pole is near 13.
  EXPECT_GT(std::fabs(pole.state()[4]), DoublePole::kAngleLimit);
  EXPECT_LT(pole.state()[2], DoublePole::kAngleLimit);
  // A zero-weight network commands exactly that (sigmoid(0) = 0.5).
  neat::Network net(neat::seed_genome(6, 1, v1::NeatNeuronGene::SIGMOID_STEEPENED), kFeedForward);
  EXPECT_EQ(balance_double_pole(net, DoublePole::standard_start(), 100000),
            static_cast<std::uint32_t>(steps - 1));
}

TEST(DoublePole, NoVelocitiesFitnessAndGeneralisation) {
  neat::Network net(neat::seed_genome(3, 1, v1::NeatNeuronGene::SIGMOID_STEEPENED), kFeedForward);
  const auto run = balance_double_pole_no_velocities(net, DoublePole::standard_start(), 1000);
  EXPECT_LT(run.steps, 1000u);
  const double f = gruau_fitness(net);
  const double expected = run.steps < 100 ? 0.1 * run.steps / 1000.0
                                          : 0.1 * run.steps / 1000.0 + 0.9 * 0.75 / run.jiggle;
  EXPECT_DOUBLE_EQ(f, expected);
  // Only the 5 starts at rest with both poles upright (x anywhere) survive:
  // an exact equilibrium that no force disturbs.
  EXPECT_EQ(generalization_score(net), 5u);
}

}  // namespace
}  // namespace sinew::tasks
