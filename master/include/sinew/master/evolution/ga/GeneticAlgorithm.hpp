#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "sinew/common/Random.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/v1/config.pb.h"

namespace sinew::ga {

using Genes = std::vector<double>;

// The genetic algorithm of chapters 5 and 6 over real-valued genomes
// (dissertation section 6.3.1, docs/ga.md): tournament selection over the whole population or
// among ring neighbours (geographic selection), optional elitism, crossover that takes
// whole blocks (muscle groups) from either parent, per-parameter Gaussian
// mutation relative to the current value, genes kept within their bounds
// (circular genes wrap). Every decision draws from the Rng passed in, in the
// order documented on each function and in docs/ga.md, so a generation is a
// pure function of (population, fitness, rng state).
//
// Immutable after construction; const member functions are safe to call from
// several threads at once, each with its own Rng.
class GeneticAlgorithm {
 public:
  // Throws ConfigError naming the field if the config is out of range
  // (elitism must be below population) or the layout is unusable: no genes,
  // block_size < 1 or not dividing the gene count, non-finite bounds, lo > hi,
  // a circular gene with lo == hi, or an initial value outside the bounds.
  GeneticAlgorithm(v1::GaConfig config, GeneLayout layout);

  const v1::GaConfig& config() const { return config_; }
  const GeneLayout& layout() const { return layout_; }

  // Draws a genome breaking a constraint between genes gets before it is
  // refused (initial population: ConfigError) or, for a child, replaced by
  // its first parent (docs/ga.md, "Constraints").
  static constexpr int kMaxInitialDraws = 100000;
  static constexpr int kMaxBreedAttempts = 1000;

  // config.population() genomes: genes with an initial value start there,
  // the others uniform in [lo, hi). Draws: genome by genome, gene by gene,
  // one uniform per gene without an initial value; a genome that breaks one
  // of layout.constraints is drawn again (rejection sampling: uniform over
  // the feasible region). Throws ConfigError if kMaxInitialDraws draws in a
  // row break a constraint.
  std::vector<Genes> initial_population(Rng& rng) const;
  // Whether `genes` satisfy every constraint of the layout.
  bool feasible(const Genes& genes) const;

  // config.population() genomes, from this generation and its fitness (same
  // order, same non-zero size; NaN counts as the worst). The min(elitism,
  // population.size()) best come first, unchanged, best first, ties to the
  // lower index; they draw nothing. Each other child, in order, draws:
  //   tournament_at (parent a); one uniform, always (crossover or not);
  //   if crossover: tournament_at (parent b, may equal a), then crossover(a, b);
  //   mutate(child);
  //   if the child breaks a constraint of the layout, all of that again,
  //   up to kMaxBreedAttempts times, then the child is that attempt's parent a.
  // The child's position p is its index in the new generation (elites
  // included) modulo the population's size.
  // Throws sinew::Error if the sizes disagree, a genome does not match the
  // layout or breaks one of its constraints.
  std::vector<Genes> next_generation(std::span<const Genes> population,
                                     std::span<const double> fitness, Rng& rng) const;

  // The operators, public so tests can measure them alone.

  // Index of the winner of tournament_size contestants drawn uniformly with
  // replacement (one below(n) each, in order); the highest fitness wins, ties
  // go to the first drawn, NaN loses to any number. fitness must be non-empty.
  std::size_t tournament(std::span<const double> fitness, Rng& rng) const;
  // The tournament of the child at ring position `position`. Panmictic
  // selection, or a ring whose neighbourhood (2 ring_radius + 1 positions)
  // covers the whole population, is tournament() itself, draw for draw.
  // Otherwise each contestant is one below(2 ring_radius + 1) draw u, the
  // individual at (position - ring_radius + u) mod n; the same winner rule.
  std::size_t tournament_at(std::span<const double> fitness, std::size_t position, Rng& rng) const;
  // Block uniform crossover: each block of layout.block_size genes, in order,
  // draws one uniform u and comes whole from a if u < 1/2, else from b.
  // Single-point crossover: one below(n - 1) draw c; genes 0..c come from a,
  // the rest from b (a copy of a, drawing nothing, if there is one gene).
  // a and b must both match the layout.
  Genes crossover(const Genes& a, const Genes& b, Rng& rng) const;
  // Each gene, in order, draws one uniform; with probability mutation_rate it
  // then draws one normal and moves by N(0, sd), where
  //   sd = max(mutation_sigma * |v|, mutation_sigma_floor * (hi - lo)).
  // With mutation_scope per_genome: one uniform; with probability
  // mutation_rate one below(genes) picks the gene, which moves the same way.
  // Then repairs the genome. Returns how many genes drew a step (a step can
  // leave a gene where it was if repair clamps it back to the bound it sat on).
  std::size_t mutate(Genes& genes, Rng& rng) const;
  // Clamps each gene to [lo, hi], or wraps a circular one into [lo, hi).
  // Identity on genes already within bounds. NaN becomes lo; +-inf clamps on a
  // clamped gene and becomes lo on a circular one. Draws nothing.
  void repair(Genes& genes) const;

 private:
  bool ring_covers(std::size_t n) const;

  v1::GaConfig config_;
  GeneLayout layout_;
};

}  // namespace sinew::ga
