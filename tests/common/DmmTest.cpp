#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "sinew/common/Dmm.hpp"
#include "sinew/common/Random.hpp"

namespace sinew {
namespace {

constexpr double kPi = std::numbers::pi;

double deg(double d) {
  return d * kPi / 180.0;
}

TEST(DmmActivation, MatchesTheGaussianByHand) {
  // 0.8 exp(-(-0.3 - 0.2)^2 / (2 * 0.5)) = 0.8 exp(-0.25)
  const MuscleNode n{0.2, 0.5, 0.8, 0.0};
  EXPECT_DOUBLE_EQ(muscle_activation(n, -0.3), 0.8 * 0.77880078307140487);
  EXPECT_DOUBLE_EQ(muscle_activation(n, 0.2), 0.8);  // the peak is alpha, at mu
  // Symmetric about mu.
  EXPECT_DOUBLE_EQ(muscle_activation(n, 0.2 + 0.37), muscle_activation(n, 0.2 - 0.37));
  // One standard deviation away: alpha exp(-1/2).
  EXPECT_DOUBLE_EQ(muscle_activation(n, 0.2 + std::sqrt(0.5)), 0.8 * std::exp(-0.5));
  // alpha = 0 never contracts.
  EXPECT_EQ(muscle_activation({0.0, 0.1, 0.0, 0.0}, 0.0), 0.0);
}

TEST(DmmActivation, IsNeverNegativeAndNeverAboveAlpha) {
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const MuscleNode n{rng.uniform(-1, 1), rng.uniform(1e-3, 2), rng.uniform(0, 5),
                       rng.uniform(0, 2 * kPi)};
    for (double x = -3.0; x <= 3.0; x += 0.05) {
      const double a = muscle_activation(n, x);
      ASSERT_GE(a, 0.0) << "mu " << n.mu << " sigma2 " << n.sigma2 << " x " << x;
      ASSERT_LE(a, n.alpha);
    }
  }
}

TEST(DmmCommand, ProjectsEachNodeOntoTheTwoAxes) {
  const double a = muscle_activation({0.0, 1.0, 0.6, 0.0}, 0.3);
  auto command = [&](double theta) {
    const std::array<MuscleNode, 1> nodes{MuscleNode{0.0, 1.0, 0.6, theta}};
    return muscle_group_command(nodes, 0.3);
  };
  const AxisCommand at0 = command(0.0);
  EXPECT_DOUBLE_EQ(at0.axis1, a);
  EXPECT_EQ(at0.axis2, 0.0);  // a node at 0 degrees drives axis 1 only
  const AxisCommand at90 = command(kPi / 2);
  EXPECT_NEAR(at90.axis1, 0.0, 1e-15);  // at 90 degrees, axis 2 only
  EXPECT_DOUBLE_EQ(at90.axis2, a);
  const AxisCommand at180 = command(kPi);
  EXPECT_DOUBLE_EQ(at180.axis1, -a);
  EXPECT_NEAR(at180.axis2, 0.0, 1e-15);
  const AxisCommand at270 = command(3 * kPi / 2);
  EXPECT_NEAR(at270.axis1, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(at270.axis2, -a);
  const AxisCommand at45 = command(kPi / 4);
  EXPECT_NEAR(at45.axis1, a * std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(at45.axis2, a * std::sqrt(0.5), 1e-15);
}

TEST(DmmCommand, SumsTheNodesAndOpposedNodesCancel) {
  const std::array<MuscleNode, 2> opposed{MuscleNode{0.0, 0.2, 0.5, 0.0},
                                          MuscleNode{0.0, 0.2, 0.5, kPi}};
  const AxisCommand c = muscle_group_command(opposed, 0.1);
  EXPECT_NEAR(c.axis1, 0.0, 1e-15);
  EXPECT_NEAR(c.axis2, 0.0, 1e-15);

  // Individually driven with the same input everywhere = singly driven.
  const std::array<MuscleNode, 3> nodes{MuscleNode{-0.5, 0.1, 0.9, 0.3},
                                        MuscleNode{0.1, 0.3, 0.4, 2.0},
                                        MuscleNode{0.7, 0.05, 1.0, 4.0}};
  const std::array<double, 3> inputs{0.25, 0.25, 0.25};
  const AxisCommand single = muscle_group_command(nodes, 0.25);
  const AxisCommand each = muscle_group_command(nodes, inputs);
  EXPECT_EQ(single.axis1, each.axis1);
  EXPECT_EQ(single.axis2, each.axis2);
  double sum1 = 0.0;
  double sum2 = 0.0;
  for (const auto& n : nodes) {
    sum1 += muscle_activation(n, 0.25) * std::cos(n.theta);
    sum2 += muscle_activation(n, 0.25) * std::sin(n.theta);
  }
  EXPECT_DOUBLE_EQ(single.axis1, sum1);
  EXPECT_DOUBLE_EQ(single.axis2, sum2);
}

// The dissertation's fig. 6.3: nodes at 45, 135, 225 and 315 degrees; an
// input of -0.5 gives activations 0.77, 0.42 and 0.28 for nodes 0-2, and
// node 3 (mu = 0.4) does not contract for inputs below -0.1, so the limb
// moves away from node 3.
TEST(DmmCommand, WorkedExampleOfFigure6_3) {
  const std::array<MuscleNode, 4> nodes{
      MuscleNode{-0.6, 0.1, 0.81, deg(45)},    // 0.81 exp(-0.05)
      MuscleNode{-1.0, 0.2, 0.785, deg(135)},  // 0.785 exp(-0.625)
      MuscleNode{0.0, 0.15, 0.65, deg(225)},   // 0.65 exp(-0.25 / 0.3)
      MuscleNode{0.4, 0.02, 1.0, deg(315)},    // narrow, centred at 0.4
  };
  EXPECT_NEAR(muscle_activation(nodes[0], -0.5), 0.77, 0.005);
  EXPECT_NEAR(muscle_activation(nodes[1], -0.5), 0.42, 0.005);
  EXPECT_NEAR(muscle_activation(nodes[2], -0.5), 0.28, 0.005);
  for (double x = -1.0; x <= -0.1; x += 0.01) {
    EXPECT_LT(muscle_activation(nodes[3], x), 0.01) << "x " << x;
  }
  EXPECT_DOUBLE_EQ(muscle_activation(nodes[3], 0.4), 1.0);  // its hump near 0.4 (fig. 6.4)

  const AxisCommand c = muscle_group_command(nodes, -0.5);
  // Along node 3's direction the command is strongly negative: away from it.
  const double toward3 = c.axis1 * std::cos(deg(315)) + c.axis2 * std::sin(deg(315));
  EXPECT_LT(toward3, -0.4);
  // By hand: sqrt(1/2) (0.7705 - 0.4202 - 0.2825, 0.7705 + 0.4202 - 0.2825).
  EXPECT_NEAR(c.axis1, 0.048, 0.002);
  EXPECT_NEAR(c.axis2, 0.642, 0.002);
}

TEST(DmmLayout, FourNodesStartEvenlySpreadAndFormOneBlockPerGroup) {
  v1::DmmConfig cfg;  // defaults: 4 nodes, mu in [-1, 1], sigma2 in [0.01, 0.5]
  const GeneLayout layout = dmm_gene_layout(cfg, 8);
  ASSERT_EQ(layout.genes.size(), 128u);  // 8 groups x 4 nodes x 4 genes (SPEC ch. 6)
  EXPECT_EQ(layout.block_size, 16);
  const double expected_deg[] = {45, 135, 225, 315};
  for (int node = 0; node < 4; ++node) {
    const GeneSpec& theta = layout.genes[static_cast<std::size_t>(node * 4 + 3)];
    EXPECT_TRUE(theta.circular);
    ASSERT_TRUE(theta.has_initial);
    EXPECT_NEAR(theta.initial, deg(expected_deg[node]), 1e-12);
  }
  EXPECT_EQ(layout.genes[0].lo, cfg.mu_min());
  EXPECT_EQ(layout.genes[1].lo, cfg.sigma2_min());
  EXPECT_EQ(layout.genes[2].hi, cfg.alpha_max());
}

TEST(DmmDecode, ReadsGenesInOrderMuSigma2AlphaTheta) {
  const std::vector<double> genes{0.1, 0.2, 0.3, 0.4, -0.5, 0.6, 0.7, 0.8};
  std::vector<MuscleNode> nodes;
  ASSERT_TRUE(decode_dmm(genes, 1, 2, nodes));
  ASSERT_EQ(nodes.size(), 2u);
  EXPECT_EQ(nodes[1].mu, -0.5);
  EXPECT_EQ(nodes[1].sigma2, 0.6);
  EXPECT_EQ(nodes[1].alpha, 0.7);
  EXPECT_EQ(nodes[1].theta, 0.8);
}

// The other activations (dmm.activation) from the same genes: a node with
// mu 0.2, sigma2 0.25 (sigma 0.5), alpha 0.8.
TEST(MuscleActivation, SquareSigmoidAndStepFromTheGaussiansGenes) {
  const MuscleNode n{0.2, 0.25, 0.8, 0.0};
  using C = v1::DmmConfig;
  // Square: alpha inside the Gaussian's inflection points mu +- sigma.
  EXPECT_EQ(muscle_activation(n, 0.2, C::SQUARE), 0.8);
  EXPECT_EQ(muscle_activation(n, 0.2 + 0.49, C::SQUARE), 0.8);
  EXPECT_EQ(muscle_activation(n, 0.2 - 0.49, C::SQUARE), 0.8);
  EXPECT_EQ(muscle_activation(n, 0.2 + 0.51, C::SQUARE), 0.0);
  EXPECT_EQ(muscle_activation(n, 0.2 - 0.51, C::SQUARE), 0.0);
  // Sigmoid: alpha / 2 at mu, rising with slope set by sigma.
  EXPECT_DOUBLE_EQ(muscle_activation(n, 0.2, C::SIGMOID), 0.4);
  EXPECT_DOUBLE_EQ(muscle_activation(n, 0.7, C::SIGMOID), 0.8 / (1.0 + std::exp(-1.0)));
  EXPECT_DOUBLE_EQ(muscle_activation(n, -0.3, C::SIGMOID), 0.8 / (1.0 + std::exp(1.0)));
  // Step: alpha from mu up.
  EXPECT_EQ(muscle_activation(n, 0.2, C::STEP), 0.8);
  EXPECT_EQ(muscle_activation(n, 0.19, C::STEP), 0.0);
  EXPECT_EQ(muscle_activation(n, 1.0, C::STEP), 0.8);
  // The default is the Gaussian, bit for bit.
  for (double x = -1.0; x <= 1.0; x += 0.05)
    EXPECT_EQ(muscle_activation(n, x), muscle_activation(n, x, C::GAUSSIAN));
}

// Every activation contracts between 0 and alpha, never pushes.
TEST(MuscleActivation, EveryFunctionStaysBetweenZeroAndAlpha) {
  for (int f = v1::DmmConfig::Activation_MIN; f <= v1::DmmConfig::Activation_MAX; ++f) {
    ASSERT_TRUE(v1::DmmConfig::Activation_IsValid(f));
    const auto fn = static_cast<v1::DmmConfig::Activation>(f);
    for (const MuscleNode& n :
         {MuscleNode{-0.4, 0.01, 1.0, 0.0}, MuscleNode{0.3, 0.5, 0.35, 0.0}}) {
      for (double x = -1.0; x <= 1.0; x += 0.01) {
        const double a = muscle_activation(n, x, fn);
        EXPECT_GE(a, 0.0) << v1::DmmConfig::Activation_Name(fn) << " at " << x;
        EXPECT_LE(a, n.alpha) << v1::DmmConfig::Activation_Name(fn) << " at " << x;
      }
    }
  }
}

// The group command uses the activation it is given, for both drives.
TEST(MuscleGroup, CommandUsesTheGivenActivation) {
  const std::vector<MuscleNode> nodes{{0.0, 0.04, 0.5, 0.0}, {0.5, 0.04, 0.7, 1.5707963267948966}};
  const std::vector<double> inputs{0.1, 0.1};
  for (auto f : {v1::DmmConfig::SQUARE, v1::DmmConfig::STEP}) {
    const AxisCommand single = muscle_group_command(nodes, 0.1, f);
    const AxisCommand each = muscle_group_command(nodes, inputs, f);
    EXPECT_EQ(single.axis1, each.axis1);
    EXPECT_EQ(single.axis2, each.axis2);
    // At x = 0.1 the first node is on (within sigma 0.2 of mu 0, and above
    // it), the second off (below its mu 0.5, beyond its sigma).
    EXPECT_DOUBLE_EQ(single.axis1, 0.5);
    EXPECT_NEAR(single.axis2, 0.0, 1e-12);
  }
}

TEST(DmmDecode, RejectsWhatTheModelCannotUse) {
  std::vector<MuscleNode> nodes;
  const std::vector<double> good{0.0, 0.1, 0.5, 1.0};
  EXPECT_TRUE(decode_dmm(good, 1, 1, nodes));
  EXPECT_FALSE(decode_dmm(good, 2, 1, nodes));  // too few genes
  auto with = [&](int i, double v) {
    std::vector<double> g = good;
    g[static_cast<std::size_t>(i)] = v;
    return decode_dmm(g, 1, 1, nodes);
  };
  EXPECT_FALSE(with(0, std::nan("")));
  EXPECT_FALSE(with(3, INFINITY));
  EXPECT_FALSE(with(1, 0.0));  // sigma2 must be positive
  EXPECT_FALSE(with(1, -0.1));
  EXPECT_FALSE(with(2, -1e-9));  // alpha must not be negative
  EXPECT_TRUE(with(2, 0.0));
  EXPECT_TRUE(with(3, -7.0));  // theta is an angle: any finite value
}

}  // namespace
}  // namespace sinew
