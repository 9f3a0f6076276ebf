#include "sinew/common/Dmm.hpp"

#include <numbers>

namespace sinew {

GeneLayout dmm_gene_layout(const v1::DmmConfig& cfg, int groups) {
  GeneLayout layout;
  const int n = cfg.nodes_per_group();
  layout.block_size = n * kDmmGenesPerNode;
  layout.genes.reserve(static_cast<std::size_t>(groups * layout.block_size));
  const double two_pi = 2.0 * std::numbers::pi;
  for (int g = 0; g < groups; ++g) {
    for (int i = 0; i < n; ++i) {
      layout.genes.push_back({cfg.mu_min(), cfg.mu_max()});
      layout.genes.push_back({cfg.sigma2_min(), cfg.sigma2_max()});
      layout.genes.push_back({cfg.alpha_min(), cfg.alpha_max()});
      GeneSpec theta{0.0, two_pi, true, true, two_pi * (i + 0.5) / n};
      layout.genes.push_back(theta);
    }
  }
  return layout;
}

bool decode_dmm(std::span<const double> genes, int groups, int nodes_per_group,
                std::vector<MuscleNode>& out) {
  const auto count = static_cast<std::size_t>(groups * nodes_per_group);
  if (genes.size() != count * kDmmGenesPerNode)
    return false;
  out.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double* g = &genes[i * kDmmGenesPerNode];
    for (int k = 0; k < kDmmGenesPerNode; ++k) {
      if (!std::isfinite(g[k]))
        return false;
    }
    if (g[1] <= 0.0 || g[2] < 0.0)
      return false;
    out[i] = {g[0], g[1], g[2], g[3]};
  }
  return true;
}

}  // namespace sinew
