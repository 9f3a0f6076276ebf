#pragma once

#include <cmath>
#include <span>
#include <vector>

#include "sinew/common/Scenario.hpp"
#include "sinew/v1/config.pb.h"

namespace sinew {

// The Digital Muscle Model (dissertation ch. 6; docs/controllers.md, "The
// DMM controller"): a muscle group per 2-DOF joint, N nodes per group. Node
// i contracts with
//   a_i(x) = alpha_i exp(-(x - mu_i)^2 / (2 sigma2_i))   (never negative)
// (or another of DmmConfig's activations, from the same genes) and pulls
// along its angle theta_i around the joint; the group's command is
//   sum_i a_i(x) (cos theta_i, sin theta_i), one value per joint axis.
struct MuscleNode {
  double mu = 0.0;      // centre of the Gaussian, in input units
  double sigma2 = 1.0;  // spread (variance) of the Gaussian, > 0
  double alpha = 0.0;   // magnitude, >= 0
  double theta = 0.0;   // rad, position on the unit circle around the joint
};

// Genes per node, in genome order: mu, sigma2, alpha, theta.
inline constexpr int kDmmGenesPerNode = 4;

using DmmActivation = v1::DmmConfig::Activation;

inline double muscle_activation(const MuscleNode& node, double x,
                                DmmActivation f = v1::DmmConfig::GAUSSIAN) {
  const double d = x - node.mu;
  switch (f) {
    case v1::DmmConfig::SQUARE:
      return d * d <= node.sigma2 ? node.alpha : 0.0;
    case v1::DmmConfig::SIGMOID:
      return node.alpha / (1.0 + std::exp(-d / std::sqrt(node.sigma2)));
    case v1::DmmConfig::STEP:
      return d >= 0.0 ? node.alpha : 0.0;
    default:
      return node.alpha * std::exp(-(d * d) / (2.0 * node.sigma2));
  }
}

struct AxisCommand {
  double axis1 = 0.0;
  double axis2 = 0.0;
};

// Singly driven group: every node sees the same input x.
inline AxisCommand muscle_group_command(std::span<const MuscleNode> nodes, double x,
                                        DmmActivation f = v1::DmmConfig::GAUSSIAN) {
  AxisCommand c;
  for (const auto& n : nodes) {
    const double a = muscle_activation(n, x, f);
    c.axis1 += a * std::cos(n.theta);
    c.axis2 += a * std::sin(n.theta);
  }
  return c;
}

// Individually driven group: node i sees inputs[i].
inline AxisCommand muscle_group_command(std::span<const MuscleNode> nodes,
                                        std::span<const double> inputs,
                                        DmmActivation f = v1::DmmConfig::GAUSSIAN) {
  AxisCommand c;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const double a = muscle_activation(nodes[i], inputs[i], f);
    c.axis1 += a * std::cos(nodes[i].theta);
    c.axis2 += a * std::sin(nodes[i].theta);
  }
  return c;
}

// The gene layout of `groups` muscle groups of `cfg.nodes_per_group()` nodes:
// mu, sigma2 and alpha within their configured bounds, drawn uniformly at
// first; theta circular over [0, 2 pi), starting evenly spread (45, 135, 225,
// 315 degrees for four nodes). One block per group.
GeneLayout dmm_gene_layout(const v1::DmmConfig& cfg, int groups);

// Decodes genes laid out by dmm_gene_layout. Returns false if the count does
// not match or a value is outside what the model accepts (non-finite, sigma2
// <= 0, alpha < 0).
bool decode_dmm(std::span<const double> genes, int groups, int nodes_per_group,
                std::vector<MuscleNode>& out);

}  // namespace sinew
