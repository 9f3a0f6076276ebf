#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sinew/common/Random.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/master/evolution/neat/InnovationHistory.hpp"
#include "sinew/master/evolution/neat/Settings.hpp"
#include "sinew/v1/neat.pb.h"

namespace sinew::neat {

struct Species {
  std::uint32_t id = 0;
  std::uint32_t age = 0;                  // epochs lived through (0 when founded)
  std::uint32_t gens_no_improvement = 0;  // epochs since best_fitness last rose
  double best_fitness = 0.0;              // the best a member ever had
  Genome representative;                  // first member; babies meet the leader instead
  std::vector<std::uint32_t> members;     // indices into Population::genomes
  bool obliterated = false;               // Stanley: fitness x 0.01 for good (obliterate_interval)
  bool checked = false;  // champion solve-tested since best_fitness last rose (Champion.hpp)

  bool operator==(const Species&) const = default;
};

// Everything an epoch reads besides the fitness and the Rng. A value: copy
// it to branch a run, save it with to_proto (and the Rng's state) to resume
// one exactly.
struct Population {
  std::uint32_t generation = 0;  // of `genomes`
  std::vector<Genome> genomes;   // in individual order (the order of the fitness vector)
  std::vector<Species> species;  // every genome is a member of exactly one
  InnovationHistory innovations;
  double compatibility_threshold = 0.0;  // current value (dynamic)
  double best_fitness_ever = 0.0;
  std::uint32_t gens_no_improvement = 0;  // epochs since best_fitness_ever last rose
  std::uint64_t next_genome_id = 0;
  std::uint32_t next_species_id = 1;
  std::uint32_t best_species_id = 0;  // species of the last epoch's champion; 0 before

  // The species index of every genome.
  std::vector<std::uint32_t> species_of() const;
};

// Exact conversions (doubles bit for bit, species and innovation history
// included). from_proto throws sinew::Error if a genome is invalid, a
// member index is out of range, or a genome is in no species or two.
v1::NeatState to_proto(const Population& population);
Population from_proto(const v1::NeatState& state);

// Where a genome of the next generation came from: indices into the
// generation it was bred from. A clone (mutated or not) has mom == dad; a
// species leader carried over unchanged has `copied` set.
struct Parents {
  std::uint32_t mom = 0;
  std::uint32_t dad = 0;
  bool copied = false;

  bool operator==(const Parents&) const = default;
};

// NEAT (Stanley and Miikkulainen 2002) with MultiNEAT's or Stanley's
// parameter semantics (docs/neat.md has the algorithm, stage by stage, and
// what each key does). The engine holds only its settings and the
// genome shape; the run's state is a Population, and an epoch is a pure
// function of (population, fitness, rng state): the same inputs give the
// same bits. Immutable after construction; const member functions are safe
// to call from several threads, each on its own Population and Rng.
class Neat {
 public:
  // Throws ConfigError naming the key if the config is out of range (see
  // resolve()) or the shape is unusable (no outputs).
  Neat(const v1::NeatConfig& config, std::uint32_t inputs, std::uint32_t outputs);

  const Settings& settings() const { return settings_; }
  std::uint32_t inputs() const { return inputs_; }
  std::uint32_t outputs() const { return outputs_; }

  // Generation 0: `population` copies of the seed genome (every input and
  // the bias linked to every output), weights uniform in
  // [-initial_weight_range, initial_weight_range], speciated.
  Population initial_population(Rng& rng) const;

  // Breeds the next generation in place from the evaluated one; fitness[i]
  // belongs to population.genomes[i]. Higher is better; fitness must be
  // positive to count: NaN, infinities and values <= 0 count as 1e-10.
  // Stages, in order: rank, update species, share fitness, allocate
  // offspring, steer the threshold, reproduce and speciate. Throws
  // sinew::Error if fitness.size() differs from the population's. If
  // `lineage` is given it is filled with every new genome's parents, in
  // individual order (it draws nothing, so the epoch is the same without).
  void epoch(Population& population, std::span<const double> fitness, Rng& rng,
             std::vector<Parents>* lineage = nullptr) const;

 private:
  Settings settings_;
  std::uint32_t inputs_;
  std::uint32_t outputs_;
};

}  // namespace sinew::neat
