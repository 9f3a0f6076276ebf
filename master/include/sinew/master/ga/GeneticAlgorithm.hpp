#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "sinew/common/Random.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/v1/config.pb.h"

namespace sinew::ga {

using Genes = std::vector<double>;

// The chapter 6 genetic algorithm over real-valued genomes (SPEC.md):
// tournament selection, optional elitism, crossover that takes whole blocks
// (muscle groups) from either parent, per-parameter Gaussian mutation
// relative to the current value, genes kept within their bounds (circular
// genes wrap). Every decision draws from the Rng passed in, so a generation
// is a pure function of (population, fitness, rng state).
class GeneticAlgorithm {
 public:
  GeneticAlgorithm(v1::GaConfig config, GeneLayout layout);

  const v1::GaConfig& config() const { return config_; }
  const GeneLayout& layout() const { return layout_; }

  // config.population() genomes: genes with an initial value start there,
  // the others uniform within their bounds.
  std::vector<Genes> initial_population(Rng& rng) const;

  // The next generation, from this one and its fitness (same order; NaN
  // counts as the worst). The elites come first, unchanged.
  std::vector<Genes> next_generation(std::span<const Genes> population,
                                     std::span<const double> fitness, Rng& rng) const;

  // The operators, public so tests can measure them alone.
  std::size_t tournament(std::span<const double> fitness, Rng& rng) const;
  Genes crossover(const Genes& a, const Genes& b, Rng& rng) const;
  // Returns how many genes changed.
  std::size_t mutate(Genes& genes, Rng& rng) const;
  void repair(Genes& genes) const;

 private:
  v1::GaConfig config_;
  GeneLayout layout_;
};

}  // namespace sinew::ga
