// Chapter 4's GA: the amphibian's constraints between genes hold for every
// genome the GA makes (rejection sampling, docs/ga.md "Constraints"), the
// per-genome mutation of section 4.2.3, and the draws stay deterministic.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "sinew/common/Error.hpp"
#include "sinew/common/robots/Amphibian.hpp"
#include "sinew/master/evolution/ga/GeneticAlgorithm.hpp"

namespace sinew::ga {
namespace {

// Section 4.2.3: population 250, elitism 1, tournament 3, single-point
// crossover 25%, mutation 30% per genome.
v1::GaConfig chapter4() {
  v1::GaConfig c;
  c.set_population(250);
  c.set_elitism(1);
  c.set_tournament_size(3);
  c.set_crossover(v1::GaConfig::SINGLE_POINT);
  c.set_crossover_rate(0.25);
  c.set_mutation_scope(v1::GaConfig::PER_GENOME);
  c.set_mutation_rate(0.3);
  return c;
}

void expect_feasible(const GeneLayout& layout, const std::vector<Genes>& population,
                     const std::string& when) {
  for (std::size_t i = 0; i < population.size(); ++i) {
    const GeneConstraint* c = broken_constraint(layout, population[i]);
    ASSERT_EQ(c, nullptr) << when << ", genome " << i << " breaks " << c->what;
    for (std::size_t g = 0; g < population[i].size(); ++g) {
      ASSERT_GE(population[i][g], layout.genes[g].lo) << when;
      ASSERT_LE(population[i][g], layout.genes[g].hi) << when;
    }
  }
}

// 30 generations of 250 under random fitness (selection does not steer
// towards the feasible region), with a harder total width: every one of the
// 7,750 genomes satisfies all four constraints.
TEST(AmphibianGa, EveryGenomeSatisfiesTheConstraints) {
  v1::AmphibianConfig robot;
  robot.set_max_total_width(0.09);  // with fin <= arm, 1 draw in 37 fits both
  const GeneLayout layout = amphibian_gene_layout(robot);
  v1::GaConfig config = chapter4();
  config.set_crossover_rate(0.8);  // more cuts between fin width and arm width
  config.set_mutation_rate(1.0);
  config.set_mutation_sigma(0.5);
  const GeneticAlgorithm ga(config, layout);
  Rng rng(11);
  std::vector<Genes> population = ga.initial_population(rng);
  expect_feasible(layout, population, "generation 0");
  // The draws are uniform over the feasible region: both sides of each
  // constraint's boundary are well covered (no pile-up on it, as clamping
  // would give).
  int on_boundary = 0;
  for (const Genes& g : population)
    on_boundary += g[kFinWidth] == g[kArmWidth];
  EXPECT_EQ(on_boundary, 0);
  Rng fitness_rng(5);
  for (int gen = 1; gen < 30; ++gen) {
    std::vector<double> fitness;
    for (std::size_t i = 0; i < population.size(); ++i)
      fitness.push_back(fitness_rng.uniform(0, 1));
    population = ga.next_generation(population, fitness, rng);
    expect_feasible(layout, population, "generation " + std::to_string(gen));
  }
}

// The operators alone break constraints often: without resampling a good
// share of these children would be infeasible, so the test above tests
// something.
TEST(AmphibianGa, WithoutResamplingChildrenWouldBreakThem) {
  v1::AmphibianConfig robot;
  robot.set_max_total_width(0.09);
  const GeneLayout layout = amphibian_gene_layout(robot);
  v1::GaConfig config = chapter4();
  config.set_mutation_rate(1.0);
  config.set_mutation_sigma(0.5);
  const GeneticAlgorithm ga(config, layout);
  Rng rng(3);
  const auto population = ga.initial_population(rng);
  int broken = 0;
  for (int i = 0; i < 2000; ++i) {
    Genes child = population[static_cast<std::size_t>(i) % population.size()];
    ga.mutate(child, rng);
    broken += !ga.feasible(child);
  }
  EXPECT_GT(broken, 100);
}

TEST(AmphibianGa, PerGenomeMutationChangesOneGeneOfThirtyPercent) {
  const GeneLayout layout = amphibian_gene_layout(v1::AmphibianConfig());
  const GeneticAlgorithm ga(chapter4(), layout);
  Rng rng(8);
  const auto population = ga.initial_population(rng);
  int mutated = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    Genes child = population[static_cast<std::size_t>(i) % population.size()];
    const Genes before = child;
    const std::size_t steps = ga.mutate(child, rng);
    ASSERT_LE(steps, 1u);
    int changed = 0;
    for (std::size_t g = 0; g < child.size(); ++g)
      changed += child[g] != before[g];
    ASSERT_LE(changed, 1);
    mutated += static_cast<int>(steps);
  }
  // 5 binomial standard deviations.
  const double sd = std::sqrt(n * 0.3 * 0.7);
  EXPECT_NEAR(mutated, 0.3 * n, 5 * sd);
}

TEST(AmphibianGa, ResamplingIsDeterministicAndElitismKeepsTheBest) {
  const GeneLayout layout = amphibian_gene_layout(v1::AmphibianConfig());
  const GeneticAlgorithm ga(chapter4(), layout);
  Rng a(21), b(21);
  const auto pa = ga.initial_population(a);
  const auto pb = ga.initial_population(b);
  ASSERT_EQ(pa, pb);
  std::vector<double> fitness(pa.size());
  for (std::size_t i = 0; i < fitness.size(); ++i)
    fitness[i] = std::sin(static_cast<double>(i));
  const auto na = ga.next_generation(pa, fitness, a);
  const auto nb = ga.next_generation(pb, fitness, b);
  EXPECT_EQ(na, nb);
  EXPECT_EQ(a.state(), b.state());
  std::size_t best = 0;
  for (std::size_t i = 1; i < fitness.size(); ++i)
    best = fitness[i] > fitness[best] ? i : best;
  EXPECT_EQ(na[0], pa[best]);
}

TEST(AmphibianGa, RefusesAnInfeasiblePopulation) {
  const GeneLayout layout = amphibian_gene_layout(v1::AmphibianConfig());
  const GeneticAlgorithm ga(chapter4(), layout);
  Rng rng(1);
  auto population = ga.initial_population(rng);
  population[3][kLandLow] = population[3][kLandHigh];
  const std::vector<double> fitness(population.size(), 1.0);
  try {
    ga.next_generation(population, fitness, rng);
    FAIL() << "an infeasible genome was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("genome 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("land low limit"), std::string::npos) << e.what();
  }
}

TEST(AmphibianGa, AnUnsatisfiableConstraintIsAConfigError) {
  GeneLayout layout;
  layout.genes = {{0.0, 1.0, false, false, 0.0}, {0.0, 1.0, false, false, 0.0}};
  layout.constraints.push_back({{{0, 1.0}, {1, 1.0}}, -1.0, false, "a + b <= -1"});
  v1::GaConfig config;
  config.set_population(2);
  const GeneticAlgorithm ga(config, layout);
  Rng rng(1);
  EXPECT_THROW(ga.initial_population(rng), ConfigError);
}

}  // namespace
}  // namespace sinew::ga
