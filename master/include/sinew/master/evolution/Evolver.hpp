#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "sinew/common/Random.hpp"
#include "sinew/master/evolution/ga/GeneticAlgorithm.hpp"
#include "sinew/master/evolution/neat/Neat.hpp"
#include "sinew/v1/checkpoint.pb.h"
#include "sinew/v1/config.pb.h"

namespace sinew::master {

// What a generation's champion looks like, for generations.csv.
struct GenomeSize {
  int connections = 0;   // enabled links (0 for real-valued genomes)
  int hidden_nodes = 0;  // hidden neurons
};

// One species of a generation (NEAT), for species.csv.
struct SpeciesSize {
  std::uint32_t id = 0;  // stable over the run
  int size = 0;          // members
};

// The run's population and the algorithm that breeds it: the chapter 6 GA
// over real-valued genomes, or NEAT (with the DMM half of a hybrid genome
// bred beside it). Every decision draws from the Rng passed in, so a
// generation is a pure function of (state, fitness, rng state); the state
// saves into and restores from a RunCheckpoint exactly.
class Evolver {
 public:
  virtual ~Evolver() = default;

  // Generation 0.
  virtual void initialize(Rng& rng) = 0;
  // Replaces the current generation by the next, bred from it and its
  // fitness (same order and size).
  virtual void breed(std::span<const double> fitness, Rng& rng) = 0;

  virtual std::size_t size() const = 0;
  // Individual i of the current generation, as a task carries it.
  virtual void genome(std::size_t i, v1::Genome& out) const = 0;
  virtual GenomeSize genome_size(std::size_t i) const = 0;
  // Species of the current generation (0 for the GA).
  virtual int species() const = 0;
  // The individual of the evaluated current generation (`fitness` in its
  // order) whose solve test a champion-tested task runs: NEAT 1.2.1's rule
  // (neat::champion_to_test, which remembers the species it tested in the
  // state save() keeps), or the GA's fittest (the first on ties).
  virtual std::size_t champion_to_test(std::span<const double> fitness) = 0;
  // The current generation's species by id and size (empty for the GA).
  virtual std::vector<SpeciesSize> species_sizes() const = 0;
  // NEAT: each individual's genome id as NEAT 1.2.1 numbers the generation
  // its experiments evaluate: in generation 0 the position from 1; after an
  // epoch the position from 0 in the population grouped by species, the
  // species in the order they were founded (by id) and each one's members
  // in the order they joined it (Population::epoch renumbers so). Empty for
  // the GA.
  virtual std::vector<std::uint64_t> neat_genome_ids() const { return {}; }

  // The current generation's state into cp (population, and NEAT's
  // species and innovations); restore() reads it back.
  virtual void save(v1::RunCheckpoint& cp) const = 0;
  virtual void restore(const v1::RunCheckpoint& cp) = 0;
};

// The DMM halves of a hybrid's next generation, from NEAT's lineage of it
// (indices into `genes`, the parameters of the generation it was bred
// from): a copied leader keeps its parent's parameters; any other baby gets
// ga.crossover(mom's, dad's) if NEAT mated two genomes, else mom's, then
// ga.mutate. Draws in baby order.
std::vector<ga::Genes> follow_lineage(std::span<const neat::Parents> lineage,
                                      std::span<const ga::Genes> genes,
                                      const ga::GeneticAlgorithm& ga, Rng& rng);

// The evolver of a resolved config; `compiled` is its compiled scenario.
// Throws ConfigError naming the key if the config and scenario do not fit.
std::unique_ptr<Evolver> make_evolver(const v1::ExperimentConfig& config,
                                      const v1::ScenarioConfig& compiled);

}  // namespace sinew::master
