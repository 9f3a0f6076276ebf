#include "sinew/master/evolution/Evolver.hpp"

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

#include "sinew/common/Error.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/evolution/neat/Champion.hpp"

namespace sinew::master {
namespace {

void check_population(const v1::RunCheckpoint& cp, std::size_t expected) {
  if (static_cast<std::size_t>(cp.population_size()) != expected) {
    throw Error("checkpoint: " + std::to_string(cp.population_size()) + " genomes where " +
                std::to_string(expected) + " were expected");
  }
}

class GaEvolver final : public Evolver {
 public:
  GaEvolver(const v1::GaConfig& config, GeneLayout layout) : ga_(config, std::move(layout)) {}

  void initialize(Rng& rng) override { population_ = ga_.initial_population(rng); }
  void breed(std::span<const double> fitness, Rng& rng) override {
    population_ = ga_.next_generation(population_, fitness, rng);
  }
  std::size_t size() const override { return population_.size(); }
  void genome(std::size_t i, v1::Genome& out) const override {
    out.mutable_genes()->Assign(population_[i].begin(), population_[i].end());
  }
  GenomeSize genome_size(std::size_t) const override { return {}; }
  int species() const override { return 0; }
  std::size_t champion_to_test(std::span<const double> fitness) override {
    return static_cast<std::size_t>(std::max_element(fitness.begin(), fitness.end()) -
                                    fitness.begin());
  }
  std::vector<SpeciesSize> species_sizes() const override { return {}; }

  void save(v1::RunCheckpoint& cp) const override {
    for (const auto& g : population_)
      cp.add_population()->mutable_genes()->Assign(g.begin(), g.end());
  }
  void restore(const v1::RunCheckpoint& cp) override {
    check_population(cp, static_cast<std::size_t>(ga_.config().population()));
    population_.clear();
    for (const auto& g : cp.population())
      population_.emplace_back(g.genes().begin(), g.genes().end());
  }

 private:
  ga::GeneticAlgorithm ga_;
  std::vector<ga::Genes> population_;
};

// The DMM half of a hybrid genome evolves with the GA's operators.
v1::GaConfig dmm_operators(const v1::ExperimentConfig& config) {
  v1::GaConfig ga;
  ga.set_population(config.neat().population());
  ga.set_tournament_size(1);
  ga.set_mutation_rate(config.dmm_evolution().mutation_rate());
  ga.set_mutation_sigma(config.dmm_evolution().mutation_sigma());
  ga.set_mutation_sigma_floor(config.dmm_evolution().mutation_sigma_floor());
  return ga;
}

class NeatEvolver final : public Evolver {
 public:
  NeatEvolver(const v1::ExperimentConfig& config, const NetworkShape& shape, GeneLayout layout)
      : neat_(config.neat(), static_cast<std::uint32_t>(shape.inputs),
              static_cast<std::uint32_t>(shape.outputs)) {
    if (!layout.genes.empty())
      dmm_ = std::make_unique<ga::GeneticAlgorithm>(dmm_operators(config), std::move(layout));
  }

  void initialize(Rng& rng) override {
    population_ = neat_.initial_population(rng);
    if (dmm_)
      genes_ = dmm_->initial_population(rng);
  }

  // NEAT breeds the networks; each baby's DMM parameters follow its NEAT
  // parents: the crossover of the two parents' parameters if NEAT mated
  // two, the parent's if it cloned one, then mutation, except for a leader
  // NEAT carried over unchanged, which keeps its parameters too.
  void breed(std::span<const double> fitness, Rng& rng) override {
    neat_.epoch(population_, fitness, rng, &lineage_);  // the lineage draws nothing
    if (dmm_)
      genes_ = follow_lineage(lineage_, genes_, *dmm_, rng);
  }

  std::size_t size() const override { return population_.genomes.size(); }
  void genome(std::size_t i, v1::Genome& out) const override {
    const neat::Genome& g = population_.genomes[i];
    out.set_id(g.id);
    *out.mutable_neat() = neat::to_proto(g);
    if (dmm_)
      out.mutable_genes()->Assign(genes_[i].begin(), genes_[i].end());
  }
  GenomeSize genome_size(std::size_t i) const override {
    const neat::Genome& g = population_.genomes[i];
    const auto enabled = std::count_if(g.links.begin(), g.links.end(),
                                       [](const neat::LinkGene& l) { return l.enabled; });
    return {static_cast<int>(enabled), static_cast<int>(g.hidden_count())};
  }
  int species() const override { return static_cast<int>(population_.species.size()); }
  std::vector<std::uint64_t> neat_genome_ids() const override {
    std::vector<std::uint64_t> ids(population_.genomes.size());
    if (population_.generation == 0) {
      std::iota(ids.begin(), ids.end(), std::uint64_t{1});
      return ids;
    }
    std::vector<const neat::Species*> founded;
    for (const neat::Species& sp : population_.species)
      founded.push_back(&sp);
    std::sort(founded.begin(), founded.end(),
              [](const neat::Species* a, const neat::Species* b) { return a->id < b->id; });
    std::uint64_t next = 0;
    for (const neat::Species* sp : founded) {
      for (std::uint32_t m : sp->members)
        ids[m] = next++;
    }
    return ids;
  }
  std::size_t champion_to_test(std::span<const double> fitness) override {
    return neat::champion_to_test(population_, fitness);
  }
  std::vector<SpeciesSize> species_sizes() const override {
    std::vector<SpeciesSize> out;
    for (const auto& sp : population_.species)
      out.push_back({sp.id, static_cast<int>(sp.members.size())});
    return out;
  }

  void save(v1::RunCheckpoint& cp) const override {
    *cp.mutable_neat() = neat::to_proto(population_);
    for (std::size_t i = 0; i < population_.genomes.size(); ++i) {
      auto* g = cp.add_population();
      g->set_id(population_.genomes[i].id);
      if (dmm_)
        g->mutable_genes()->Assign(genes_[i].begin(), genes_[i].end());
    }
  }
  void restore(const v1::RunCheckpoint& cp) override {
    if (!cp.has_neat())
      throw Error("checkpoint: no NEAT state in a NEAT run's checkpoint");
    population_ = neat::from_proto(cp.neat());
    check_population(cp, population_.genomes.size());
    genes_.clear();
    if (dmm_) {
      for (const auto& g : cp.population())
        genes_.emplace_back(g.genes().begin(), g.genes().end());
    }
  }

 private:
  neat::Neat neat_;
  std::unique_ptr<ga::GeneticAlgorithm> dmm_;  // hybrids only
  neat::Population population_;
  std::vector<ga::Genes> genes_;  // DMM parameters, per individual (hybrids)
  std::vector<neat::Parents> lineage_;
};

}  // namespace

std::vector<ga::Genes> follow_lineage(std::span<const neat::Parents> lineage,
                                      std::span<const ga::Genes> genes,
                                      const ga::GeneticAlgorithm& ga, Rng& rng) {
  std::vector<ga::Genes> next(lineage.size());
  for (std::size_t i = 0; i < lineage.size(); ++i) {
    const neat::Parents& p = lineage[i];
    if (p.mom >= genes.size() || p.dad >= genes.size())
      throw Error("follow_lineage: a parent index is out of range");
    if (p.copied) {
      next[i] = genes[p.mom];
      continue;
    }
    next[i] = p.mom == p.dad ? genes[p.mom] : ga.crossover(genes[p.mom], genes[p.dad], rng);
    ga.mutate(next[i], rng);
  }
  return next;
}

std::unique_ptr<Evolver> make_evolver(const v1::ExperimentConfig& config,
                                      const v1::ScenarioConfig& compiled) {
  if (config.has_neat()) {
    return std::make_unique<NeatEvolver>(config, network_shape(compiled), gene_layout(compiled));
  }
  return std::make_unique<GaEvolver>(config.ga(), gene_layout(compiled));
}

}  // namespace sinew::master
