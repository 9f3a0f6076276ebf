// The run's evolvers: NEAT's lineage, the hybrid genome's DMM half following
// it, and exact save and restore of both algorithms' state.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/evolution/Evolver.hpp"

namespace sinew::master {
namespace {

v1::ExperimentConfig hexapod(const std::string& mapping) {
  return parse_experiment(
      "neat: {population: 40}\n"
      "scenario:\n"
      "  robot: {hexapod: {}}\n"
      "  controller: {network: {mapping: " +
          mapping + "}}\n",
      "test.yaml");
}

std::vector<double> some_fitness(std::size_t n, std::uint64_t salt) {
  std::vector<double> f(n);
  for (std::size_t i = 0; i < n; ++i)
    f[i] = 1.0 + static_cast<double>((i * 7919 + salt * 104729) % 97);
  return f;
}

std::string state_of(const Evolver& e, const Rng& rng) {
  v1::RunCheckpoint cp;
  e.save(cp);
  cp.set_rng_state(rng.state());
  return cp.SerializeAsString();
}

TEST(NeatLineage, NamesParentsWithoutChangingTheEpoch) {
  v1::NeatConfig c;
  c.set_population(50);
  c.mutable_multineat();
  const neat::Neat engine(c, 3, 2);
  Rng r1(5), r2(5);
  neat::Population a = engine.initial_population(r1);
  neat::Population b = engine.initial_population(r2);
  std::vector<neat::Parents> lineage;
  for (int gen = 0; gen < 8; ++gen) {
    const neat::Population before = a;
    const auto f = some_fitness(a.genomes.size(), static_cast<std::uint64_t>(gen));
    engine.epoch(a, f, r1, &lineage);
    engine.epoch(b, f, r2);
    ASSERT_EQ(neat::to_proto(a).SerializeAsString(), neat::to_proto(b).SerializeAsString());
    ASSERT_EQ(lineage.size(), a.genomes.size());
    int copied = 0;
    for (std::size_t i = 0; i < lineage.size(); ++i) {
      const neat::Parents& p = lineage[i];
      ASSERT_LT(p.mom, before.genomes.size());
      ASSERT_LT(p.dad, before.genomes.size());
      if (p.copied) {
        ++copied;
        EXPECT_EQ(p.mom, p.dad);
        EXPECT_TRUE(a.genomes[i].same_genes(before.genomes[p.mom]));
      }
    }
    // MultiNEAT carries every species' leader over unchanged.
    EXPECT_GE(copied, 1);
  }
}

TEST(FollowLineage, CopiesClonesAndCrossesAsNeatDid) {
  const auto config = hexapod("sc");
  const auto compiled = compile_scenario(config.scenario());
  v1::GaConfig ops;
  ops.set_population(2);
  ops.set_mutation_rate(0.05);
  const ga::GeneticAlgorithm ga(ops, gene_layout(compiled));
  Rng rng(3);
  const std::vector<ga::Genes> parents = ga.initial_population(rng);
  const std::size_t n = parents[0].size();
  ASSERT_EQ(n, 12u * 4 * 4);  // 12 groups x 4 nodes x 4 parameters

  std::vector<neat::Parents> lineage;
  lineage.push_back({1, 1, true});  // a leader carried over
  for (int k = 0; k < 200; ++k)
    lineage.push_back({0, 0, false});  // clones of 0
  for (int k = 0; k < 50; ++k)
    lineage.push_back({0, 1, false});  // babies of 0 and 1
  const auto next = follow_lineage(lineage, parents, ga, rng);
  ASSERT_EQ(next.size(), lineage.size());
  EXPECT_EQ(next[0], parents[1]);

  std::size_t changed = 0;
  for (int k = 1; k <= 200; ++k) {
    for (std::size_t g = 0; g < n; ++g)
      changed += next[static_cast<std::size_t>(k)][g] != parents[0][g];
  }
  // 5% of 200 x 192 genes: 1920 expected, sd about 43.
  EXPECT_GT(changed, 1700u);
  EXPECT_LT(changed, 2150u);

  // A mated baby's groups come whole from one parent (before mutation): so
  // nearly every gene equals one parent's, and both parents contribute.
  std::size_t from_mom = 0, from_dad = 0;
  for (int k = 201; k < 251; ++k) {
    for (std::size_t g = 0; g < n; ++g) {
      const double v = next[static_cast<std::size_t>(k)][g];
      from_mom += v == parents[0][g];
      from_dad += v == parents[1][g];
    }
  }
  EXPECT_GT(from_mom + from_dad, 50 * n * 9 / 10);
  EXPECT_GT(from_mom, 50 * n / 3);
  EXPECT_GT(from_dad, 50 * n / 3);
}

TEST(FollowLineage, RejectsParentsOutOfRange) {
  const auto compiled = compile_scenario(hexapod("ic").scenario());
  v1::GaConfig ops;
  ops.set_population(2);
  const ga::GeneticAlgorithm ga(ops, gene_layout(compiled));
  Rng rng(1);
  const auto parents = ga.initial_population(rng);
  const std::vector<neat::Parents> lineage{{0, 2, false}};
  EXPECT_THROW(follow_lineage(lineage, parents, ga, rng), Error);
}

TEST(Evolver, HybridGenomesCarryNetworkAndMuscles) {
  const auto config = hexapod("ic");
  const auto compiled = compile_scenario(config.scenario());
  auto e = make_evolver(config, compiled);
  Rng rng(9);
  e->initialize(rng);
  ASSERT_EQ(e->size(), 40u);
  v1::Genome g;
  e->genome(3, g);
  EXPECT_EQ(g.neat().inputs(), 31u);   // sinusoid, 6 feet, 24 angles (+ the bias neuron)
  EXPECT_EQ(g.neat().outputs(), 48u);  // 12 groups x 4 nodes
  EXPECT_EQ(g.genes_size(), 12 * 4 * 4);
  EXPECT_EQ(g.id(), g.neat().id());
  EXPECT_EQ(e->genome_size(3).hidden_nodes, 0);
  EXPECT_EQ(e->genome_size(3).connections, 32 * 48);
}

// NEAT 1.2.1's genome ids (sinew-neat-bench counts evaluations with them):
// the position from 1 in generation 0; after an epoch the position from 0
// with the population grouped by species in founding order (species id),
// members in the order they joined (ascending index, as babies join in
// breeding order).
TEST(Evolver, NeatGenomeIdsGroupThePopulationBySpeciesInFoundingOrder) {
  const auto config = parse_experiment(
      "neat: {population: 40, compatibility_threshold: 0.3, dynamic_compatibility: false}\n"
      "scenario:\n"
      "  robot: {hexapod: {}}\n"
      "  controller: {network: {mapping: ann}}\n",
      "test.yaml");
  auto e = make_evolver(config, compile_scenario(config.scenario()));
  Rng rng(5);
  e->initialize(rng);
  std::vector<std::uint64_t> first(e->size());
  std::iota(first.begin(), first.end(), std::uint64_t{1});
  EXPECT_EQ(e->neat_genome_ids(), first);
  std::size_t reordered = 0;
  for (int gen = 0; gen < 4; ++gen) {
    e->breed(some_fitness(e->size(), static_cast<std::uint64_t>(gen)), rng);
    const std::vector<std::uint64_t> ids = e->neat_genome_ids();
    ASSERT_EQ(ids.size(), e->size());
    v1::RunCheckpoint cp;
    e->save(cp);
    ASSERT_GE(cp.neat().species_size(), 2) << "the test needs several species";
    std::vector<std::pair<std::uint32_t, std::uint32_t>> by_species;  // (species id, index)
    for (const auto& sp : cp.neat().species()) {
      for (std::uint32_t m : sp.members())
        by_species.emplace_back(sp.id(), m);
    }
    std::sort(by_species.begin(), by_species.end());
    for (std::size_t k = 0; k < by_species.size(); ++k)
      EXPECT_EQ(ids[by_species[k].second], k) << "generation " << gen + 1;
    for (std::size_t i = 0; i < ids.size(); ++i)
      reordered += ids[i] != i ? 1 : 0;
  }
  EXPECT_GT(reordered, 0u) << "the ids never differed from the breeding order";
  const auto ga_config = parse_experiment("ga: {population: 20}\n", "test.yaml");
  auto ga = make_evolver(ga_config, compile_scenario(ga_config.scenario()));
  ga->initialize(rng);
  EXPECT_TRUE(ga->neat_genome_ids().empty());
}

TEST(Evolver, AnnOnlyGenomesHaveNoMuscles) {
  const auto config = hexapod("ann");
  auto e = make_evolver(config, compile_scenario(config.scenario()));
  Rng rng(9);
  e->initialize(rng);
  v1::Genome g;
  e->genome(0, g);
  EXPECT_EQ(g.neat().outputs(), 24u);
  EXPECT_EQ(g.genes_size(), 0);
}

// Save after any generation, restore into a fresh evolver, and both breed
// the same bytes from then on: for GA and for the NEAT hybrid.
void expect_exact_resume(const v1::ExperimentConfig& config) {
  const auto compiled = compile_scenario(config.scenario());
  auto a = make_evolver(config, compiled);
  Rng ra(11);
  a->initialize(ra);
  for (int gen = 0; gen < 6; ++gen) {
    if (gen == 3) {
      v1::RunCheckpoint cp;
      a->save(cp);
      auto b = make_evolver(config, compiled);
      b->restore(cp);
      Rng rb = ra;
      for (int k = 0; k < 3; ++k) {
        const auto f = some_fitness(a->size(), static_cast<std::uint64_t>(gen + k));
        a->breed(f, ra);
        b->breed(f, rb);
        ASSERT_EQ(state_of(*a, ra), state_of(*b, rb)) << "generation " << gen + k;
      }
      return;
    }
    a->breed(some_fitness(a->size(), static_cast<std::uint64_t>(gen)), ra);
  }
}

TEST(Evolver, ResumesExactlyUnderNeatHybrid) {
  expect_exact_resume(hexapod("sc"));
}

TEST(Evolver, ResumesExactlyUnderGa) {
  expect_exact_resume(parse_experiment("ga: {population: 20}\n", "test.yaml"));
}

TEST(Evolver, RestoreRejectsACheckpointOfTheOtherAlgorithm) {
  const auto ga_config = parse_experiment("ga: {population: 20}\n", "test.yaml");
  auto ga = make_evolver(ga_config, compile_scenario(ga_config.scenario()));
  Rng rng(1);
  ga->initialize(rng);
  v1::RunCheckpoint cp;
  ga->save(cp);
  const auto config = hexapod("sc");
  auto neat = make_evolver(config, compile_scenario(config.scenario()));
  EXPECT_THROW(neat->restore(cp), Error);
}

}  // namespace
}  // namespace sinew::master
