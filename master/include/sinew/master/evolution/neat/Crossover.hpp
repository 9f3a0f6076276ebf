#pragma once

#include "sinew/common/Random.hpp"
#include "sinew/common/neat/Genome.hpp"

namespace sinew::neat {

struct CrossoverOptions {
  // Matching genes: false, from either parent (one uniform each, mom's if
  // below 1/2); true, mom's gene with the parents' mean weight.
  bool average = false;
  // MultiNEAT's interspecies mating: every unmatched gene of both parents,
  // instead of only the better parent's.
  bool take_all = false;
  // Stanley's rule: a matching gene disabled in either parent is disabled
  // in the baby with this probability (one uniform), else enabled.
  double disable_rate = 0.0;
  // NEAT 1.2.1's mate_multipoint (Stanley): a matching gene taken from one
  // parent keeps that parent's enabled flag, so the disable_rate draw can
  // only turn it off: a gene disabled in both parents stays disabled. An
  // averaged gene (mate_multipoint_avg) starts enabled, as without this.
  bool keep_disabled = false;
  // Innovations matched within a generation only (innovations_forever
  // false): the parents may join one neuron pair by links of different
  // numbers; the baby keeps the first (lowest numbered) of them, as NEAT
  // 1.2.1's crossovers skip a gene that repeats a link already taken.
  bool one_link_per_pair = false;
};

// NEAT crossover of two valid genomes of the same shape (inputs, outputs).
// The better parent is the fitter one; on equal fitness the one with fewer
// links; on equal fitness and size one uniform draw (mom's if below 1/2).
// The baby has every matching gene (see options), every disjoint and excess
// gene of the better parent (both parents' if take_all), the better
// parent's neurons (and, with take_all, the other's hidden neurons it
// lacks). So without take_all the baby has exactly the better parent's
// topology and is valid whenever the parents are; with take_all it is the
// union of two valid topologies, also valid. The baby's id is 0.
// Draws: the tie-break if needed, then per matching gene one uniform unless
// average, and one more if either parent's is disabled.
Genome crossover(const Genome& mom, double mom_fitness, const Genome& dad, double dad_fitness,
                 const CrossoverOptions& options, Rng& rng);

}  // namespace sinew::neat
