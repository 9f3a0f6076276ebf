#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "sinew/common/Dmm.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/master/evolution/ga/GeneticAlgorithm.hpp"

namespace sinew::ga {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// |k - n p| within 5 binomial standard deviations (plus half a count for
// discreteness): fails with probability below 1e-6 if the rate is right.
void expect_binomial(std::size_t k, std::size_t n, double p, const std::string& what) {
  const double mean = static_cast<double>(n) * p;
  const double sd = std::sqrt(static_cast<double>(n) * p * (1.0 - p));
  EXPECT_NEAR(static_cast<double>(k), mean, 5.0 * sd + 0.5)
      << what << ": " << k << " of " << n << ", expected rate " << p;
}

struct Moments {
  double mean = 0.0;
  double sd = 0.0;
};

Moments moments(const std::vector<double>& xs) {
  double sum = 0.0;
  for (double x : xs)
    sum += x;
  const double mean = sum / static_cast<double>(xs.size());
  double ss = 0.0;
  for (double x : xs)
    ss += (x - mean) * (x - mean);
  return {mean, std::sqrt(ss / static_cast<double>(xs.size() - 1))};
}

// The chapter 6 genome: 8 muscle groups of 4 nodes, 128 genes, blocks of 16.
GeneLayout dmm_layout() {
  return dmm_gene_layout(v1::DmmConfig{}, 8);
}

// `count` genes within wide bounds, so that mutation steps never clamp.
GeneLayout wide_layout(int count, int block_size) {
  GeneLayout layout;
  layout.genes.assign(static_cast<std::size_t>(count), GeneSpec{-1e6, 1e6});
  layout.block_size = block_size;
  return layout;
}

v1::GaConfig ga_config(double crossover_rate, double mutation_rate) {
  v1::GaConfig c;
  c.set_crossover_rate(crossover_rate);
  c.set_mutation_rate(mutation_rate);
  return c;
}

std::vector<double> random_fitness(std::size_t n, Rng& rng) {
  std::vector<double> f(n);
  for (double& x : f)
    x = rng.uniform();
  return f;
}

std::uint64_t hash_population(const std::vector<Genes>& population) {
  std::uint64_t h = 0;
  for (const Genes& g : population) {
    for (double v : g)
      h = mix64(h ^ std::bit_cast<std::uint64_t>(v));
  }
  return h;
}

TEST(GeneticAlgorithmTest, RejectsBadConfigAndLayout) {
  v1::GaConfig c;
  c.set_population(10);
  c.set_elitism(10);
  EXPECT_THROW(GeneticAlgorithm(c, dmm_layout()), ConfigError);
  c.set_elitism(9);
  EXPECT_NO_THROW(GeneticAlgorithm(c, dmm_layout()));
  c.set_mutation_rate(1.5);
  EXPECT_THROW(GeneticAlgorithm(c, dmm_layout()), ConfigError);

  EXPECT_THROW(GeneticAlgorithm({}, wide_layout(10, 4)), ConfigError);  // blocks don't divide
  EXPECT_THROW(GeneticAlgorithm({}, GeneLayout{}), ConfigError);        // no genes
  GeneLayout bad = wide_layout(2, 1);
  bad.genes[1] = GeneSpec{1.0, 0.0};
  EXPECT_THROW(GeneticAlgorithm({}, bad), ConfigError);
  bad.genes[1] = GeneSpec{0.0, 1.0, true, true, 1.0};  // circular initial at hi
  EXPECT_THROW(GeneticAlgorithm({}, bad), ConfigError);
}

TEST(GeneticAlgorithmTest, InitialPopulationStartsThetaAtInitialAndSpreadsTheRest) {
  const GeneticAlgorithm ga({}, dmm_layout());
  Rng rng(7);
  const auto population = ga.initial_population(rng);
  ASSERT_EQ(population.size(), 100u);
  const auto& specs = ga.layout().genes;
  std::vector<double> unit;  // other genes, scaled to [0, 1)
  for (const Genes& g : population) {
    ASSERT_EQ(g.size(), 128u);
    for (std::size_t i = 0; i < g.size(); ++i) {
      const GeneSpec& s = specs[i];
      if (i % kDmmGenesPerNode == 3) {
        ASSERT_TRUE(s.has_initial);
        EXPECT_EQ(g[i], s.initial) << "theta gene " << i;
      } else {
        ASSERT_FALSE(s.has_initial);
        EXPECT_GE(g[i], s.lo);
        EXPECT_LT(g[i], s.hi);
        unit.push_back((g[i] - s.lo) / (s.hi - s.lo));
      }
    }
  }
  // Theta of four nodes: 45, 135, 225, 315 degrees.
  EXPECT_DOUBLE_EQ(specs[3].initial, kTwoPi / 8);
  EXPECT_DOUBLE_EQ(specs[15].initial, 7 * kTwoPi / 8);
  // Uniform: mean 1/2, sd sqrt(1/12), reaching both ends.
  const Moments m = moments(unit);
  const double n = static_cast<double>(unit.size());
  EXPECT_NEAR(m.mean, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / n));
  EXPECT_NEAR(m.sd, std::sqrt(1.0 / 12.0), 0.01);
  EXPECT_LT(*std::min_element(unit.begin(), unit.end()), 0.001);
  EXPECT_GT(*std::max_element(unit.begin(), unit.end()), 0.999);
  EXPECT_NE(population[0][0], population[1][0]);
}

TEST(GeneticAlgorithmTest, RepairClampsAndWrapsCircularGenes) {
  GeneLayout layout;
  layout.genes = {GeneSpec{-1.0, 1.0}, GeneSpec{0.0, kTwoPi, true}, GeneSpec{-180.0, 180.0, true}};
  const GeneticAlgorithm ga({}, layout);
  auto repaired = [&](Genes g) {
    ga.repair(g);
    return g;
  };
  Genes g = repaired({5.0, 7.0, 190.0});
  EXPECT_EQ(g[0], 1.0);
  EXPECT_DOUBLE_EQ(g[1], 7.0 - kTwoPi);
  EXPECT_DOUBLE_EQ(g[2], -170.0);

  g = repaired({-5.0, -0.5, -190.0});
  EXPECT_EQ(g[0], -1.0);
  EXPECT_DOUBLE_EQ(g[1], kTwoPi - 0.5);
  EXPECT_DOUBLE_EQ(g[2], 170.0);

  g = repaired({1.0, kTwoPi, 180.0});  // exactly hi: kept if clamped, lo if circular
  EXPECT_EQ(g[0], 1.0);
  EXPECT_EQ(g[1], 0.0);
  EXPECT_EQ(g[2], -180.0);

  g = repaired({0.0, 3 * kTwoPi + 1.0, -540.0});  // several turns
  EXPECT_NEAR(g[1], 1.0, 1e-12);
  EXPECT_EQ(g[2], -180.0);

  g = repaired({kNaN, kInf, -kInf});
  EXPECT_EQ(g[0], -1.0);
  EXPECT_EQ(g[1], 0.0);
  EXPECT_EQ(g[2], -180.0);
  g = repaired({kInf, kNaN, 0.0});
  EXPECT_EQ(g[0], 1.0);
  EXPECT_EQ(g[1], 0.0);

  const Genes inside{0.3, 1.234567, 179.99999};  // identity, bit for bit
  EXPECT_EQ(repaired(inside), inside);
}

TEST(GeneticAlgorithmTest, MutationWithLargeSigmaKeepsGenesWithinBounds) {
  v1::GaConfig c = ga_config(0.0, 1.0);
  c.set_mutation_sigma(10.0);
  c.set_mutation_sigma_floor(10.0);
  const GeneticAlgorithm ga(c, dmm_layout());
  const auto& specs = ga.layout().genes;
  Rng rng(11);
  auto population = ga.initial_population(rng);
  std::size_t clamped = 0;
  std::size_t clamped_total = 0;
  std::vector<std::size_t> quarter(4, 0);  // circular genes per quarter turn
  std::size_t circular_total = 0;
  for (int round = 0; round < 100; ++round) {
    for (Genes& g : population) {
      ASSERT_EQ(ga.mutate(g, rng), g.size());
      for (std::size_t i = 0; i < g.size(); ++i) {
        const GeneSpec& s = specs[i];
        ASSERT_GE(g[i], s.lo) << "gene " << i;
        if (s.circular) {
          ASSERT_LT(g[i], s.hi) << "gene " << i;
          ++quarter[static_cast<std::size_t>(4.0 * (g[i] - s.lo) / (s.hi - s.lo))];
          ++circular_total;
        } else {
          ASSERT_LE(g[i], s.hi) << "gene " << i;
          clamped += (g[i] == s.lo || g[i] == s.hi) ? 1 : 0;
          ++clamped_total;
        }
      }
    }
  }
  // Steps this large push most clamped genes onto a bound, while circular
  // genes wrap and stay spread around the whole circle.
  EXPECT_GT(clamped, clamped_total / 2);
  for (std::size_t q = 0; q < 4; ++q) {
    expect_binomial(quarter[q], circular_total, 0.25, "quarter " + std::to_string(q));
  }
}

TEST(GeneticAlgorithmTest, MutateWrapsACircularGenePastHi) {
  GeneLayout layout;
  layout.genes = {GeneSpec{0.0, kTwoPi, true}};
  v1::GaConfig c = ga_config(0.0, 1.0);  // sigma 0.1: sd = 0.62 at 6.2
  const GeneticAlgorithm ga(c, layout);
  // Find a seed whose step carries 6.2 past 2 pi; the draws are one uniform
  // (mutate or not), then one normal.
  for (std::uint64_t seed = 1; seed < 100; ++seed) {
    Rng predict(seed);
    predict.uniform();
    const double raw = 6.2 + 0.1 * 6.2 * predict.normal();
    if (raw < kTwoPi + 0.1)
      continue;
    Rng rng(seed);
    Genes g{6.2};
    EXPECT_EQ(ga.mutate(g, rng), 1u);
    EXPECT_NEAR(g[0], raw - kTwoPi, 1e-12);
    EXPECT_EQ(rng, predict);
    return;
  }
  FAIL() << "no seed wrapped";
}

TEST(GeneticAlgorithmTest, MutationRateMatchesConfigured) {
  const GeneticAlgorithm ga(ga_config(0.0, 0.025), wide_layout(128, 16));
  Rng rng(3);
  std::size_t changed = 0;
  std::size_t reported = 0;
  std::size_t trials = 0;
  for (int k = 0; k < 4000; ++k) {
    Genes g(128);
    for (double& v : g)
      v = rng.uniform(1.0, 10.0);
    const Genes before = g;
    reported += ga.mutate(g, rng);
    for (std::size_t i = 0; i < g.size(); ++i)
      changed += g[i] != before[i] ? 1 : 0;
    trials += g.size();
  }
  EXPECT_EQ(reported, changed);
  expect_binomial(changed, trials, 0.025, "mutated genes");
}

TEST(GeneticAlgorithmTest, MutationSpreadIsSigmaTimesTheValue) {
  v1::GaConfig c = ga_config(0.0, 1.0);
  c.set_mutation_sigma(0.1);
  c.set_mutation_sigma_floor(0.0);
  const GeneticAlgorithm ga(c, wide_layout(100, 1));
  Rng rng(5);
  std::vector<double> relative;
  for (int k = 0; k < 2000; ++k) {
    Genes g(100);
    for (double& v : g)
      v = rng.uniform(1.0, 10.0) * (rng.chance(0.5) ? 1.0 : -1.0);
    const Genes before = g;
    ga.mutate(g, rng);
    for (std::size_t i = 0; i < g.size(); ++i) {
      relative.push_back((g[i] - before[i]) / std::abs(before[i]));
    }
  }
  const Moments m = moments(relative);
  const double n = static_cast<double>(relative.size());
  EXPECT_NEAR(m.mean, 0.0, 5.0 * 0.1 / std::sqrt(n));
  EXPECT_NEAR(m.sd, 0.1, 5.0 * 0.1 / std::sqrt(2.0 * n));
}

TEST(GeneticAlgorithmTest, MutationFloorMovesGenesAtZero) {
  GeneLayout layout;
  layout.genes.assign(100, GeneSpec{-1.0, 1.0});
  v1::GaConfig c = ga_config(0.0, 1.0);
  c.set_mutation_sigma(0.1);
  c.set_mutation_sigma_floor(0.01);  // sd = 0.01 * (1 - -1) = 0.02
  const GeneticAlgorithm ga(c, layout);
  Rng rng(9);
  std::vector<double> steps;
  for (int k = 0; k < 1000; ++k) {
    Genes g(100, 0.0);
    ga.mutate(g, rng);
    steps.insert(steps.end(), g.begin(), g.end());
  }
  const Moments m = moments(steps);
  EXPECT_NEAR(m.sd, 0.02, 5.0 * 0.02 / std::sqrt(2.0 * static_cast<double>(steps.size())));

  c.set_mutation_sigma_floor(0.0);  // without the floor, zero is a fixed point
  const GeneticAlgorithm frozen(c, layout);
  Genes g(100, 0.0);
  frozen.mutate(g, rng);
  EXPECT_EQ(g, Genes(100, 0.0));
}

TEST(GeneticAlgorithmTest, NextGenerationMutatesEachGeneAtTheConfiguredRate) {
  const GeneticAlgorithm ga(ga_config(0.0, 0.025), wide_layout(128, 16));
  const std::vector<Genes> population(100, Genes(128, 5.0));
  Rng rng(13);
  const auto fitness = random_fitness(100, rng);
  std::size_t changed = 0;
  std::size_t trials = 0;
  for (int gen = 0; gen < 50; ++gen) {
    for (const Genes& child : ga.next_generation(population, fitness, rng)) {
      for (double v : child)
        changed += v != 5.0 ? 1 : 0;
      trials += child.size();
    }
  }
  expect_binomial(changed, trials, 0.025, "mutated genes");
}

// Individual i carries the tag i in every gene, so a child with two tags is a
// crossover. Tournaments of one make the parents uniform and independent, so
// a crossover is visible unless b == a (1/n) or all 8 blocks come from one
// parent (2 / 2^8).
TEST(GeneticAlgorithmTest, NextGenerationCrossesOverAtTheConfiguredRate) {
  for (const double rate : {0.0, 0.1, 1.0}) {
    v1::GaConfig c = ga_config(rate, 0.0);
    c.set_tournament_size(1);
    const GeneticAlgorithm ga(c, wide_layout(128, 16));
    std::vector<Genes> population;
    for (int i = 0; i < 100; ++i)
      population.emplace_back(128, static_cast<double>(i));
    Rng rng(17);
    const auto fitness = random_fitness(100, rng);
    std::size_t crossed = 0;
    std::size_t children = 0;
    for (int gen = 0; gen < 300; ++gen) {
      for (const Genes& child : ga.next_generation(population, fitness, rng)) {
        crossed += std::set<double>(child.begin(), child.end()).size() > 1 ? 1 : 0;
        ++children;
      }
    }
    const double visible = (1.0 - 1.0 / 100.0) * (1.0 - 2.0 / 256.0);
    expect_binomial(crossed, children, rate * visible,
                    "crossovers at rate " + std::to_string(rate));
  }
}

TEST(GeneticAlgorithmTest, CrossoverTakesWholeBlocksFromEitherParent) {
  const GeneticAlgorithm ga({}, wide_layout(128, 16));
  Genes a(128);
  Genes b(128);
  for (std::size_t j = 0; j < 128; ++j) {
    a[j] = 1000.0 + static_cast<double>(j);
    b[j] = 2000.0 + static_cast<double>(j);
  }
  Rng rng(19);
  std::size_t from_a = 0;
  std::size_t blocks = 0;
  std::size_t mixed = 0;
  for (int k = 0; k < 10000; ++k) {
    const Genes child = ga.crossover(a, b, rng);
    ASSERT_EQ(child.size(), 128u);
    std::size_t child_from_a = 0;
    for (std::size_t start = 0; start < 128; start += 16) {
      const bool is_a =
          std::equal(child.begin() + start, child.begin() + start + 16, a.begin() + start);
      const bool is_b =
          std::equal(child.begin() + start, child.begin() + start + 16, b.begin() + start);
      ASSERT_TRUE(is_a || is_b) << "block at " << start << " is split";
      child_from_a += is_a ? 1 : 0;
      ++blocks;
    }
    from_a += child_from_a;
    mixed += (child_from_a > 0 && child_from_a < 8) ? 1 : 0;
  }
  expect_binomial(from_a, blocks, 0.5, "blocks from parent a");
  expect_binomial(mixed, 10000, 1.0 - 2.0 / 256.0, "children of both parents");
}

// With fitness ranks r = 1 (best) .. n and replacement, the winner of two
// draws has rank r with probability ((n - r + 1)^2 - (n - r)^2) / n^2; the
// unique best 1 - ((n - 1) / n)^2.
TEST(GeneticAlgorithmTest, TournamentOfTwoPicksByRankAtTheExpectedRates) {
  const GeneticAlgorithm ga({}, wide_layout(1, 1));  // tournament_size 2 by default
  ASSERT_EQ(ga.config().tournament_size(), 2);
  const std::size_t n = 10;
  std::vector<double> fitness(n);
  for (std::size_t i = 0; i < n; ++i)
    fitness[i] = static_cast<double>((i * 7) % n);  // 9 at 7
  Rng rng(23);
  std::vector<std::size_t> wins(n, 0);
  const std::size_t trials = 200000;
  for (std::size_t t = 0; t < trials; ++t)
    ++wins[ga.tournament(fitness, rng)];
  const double dn = static_cast<double>(n);
  expect_binomial(wins[7], trials, 1.0 - std::pow((dn - 1.0) / dn, 2), "best");
  for (std::size_t i = 0; i < n; ++i) {
    const double below = fitness[i];  // individuals worse than i
    const double p = ((below + 1) * (below + 1) - below * below) / (dn * dn);
    expect_binomial(wins[i], trials, p, "index " + std::to_string(i));
  }
}

TEST(GeneticAlgorithmTest, TournamentOfOneIsUniform) {
  v1::GaConfig c;
  c.set_tournament_size(1);
  const GeneticAlgorithm ga(c, wide_layout(1, 1));
  std::vector<double> fitness(10);
  for (std::size_t i = 0; i < fitness.size(); ++i)
    fitness[i] = static_cast<double>(i);
  Rng rng(29);
  std::vector<std::size_t> wins(10, 0);
  const std::size_t trials = 100000;
  for (std::size_t t = 0; t < trials; ++t)
    ++wins[ga.tournament(fitness, rng)];
  for (std::size_t i = 0; i < 10; ++i) {
    expect_binomial(wins[i], trials, 0.1, "index " + std::to_string(i));
  }
}

TEST(GeneticAlgorithmTest, TournamentTiesGoToTheFirstDrawnAndNanLoses) {
  v1::GaConfig c;
  c.set_tournament_size(3);
  const GeneticAlgorithm ga(c, wide_layout(1, 1));
  const std::vector<double> equal(10, 1.0);
  const std::vector<double> nans{kNaN, kNaN, -kInf, kNaN, kNaN};
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    Rng predict(seed);
    const std::size_t first = predict.below(10);
    predict.below(10);
    predict.below(10);
    Rng rng(seed);
    EXPECT_EQ(ga.tournament(equal, rng), first);
    EXPECT_EQ(rng, predict);

    Rng p2(seed);
    std::size_t drawn[3];
    for (auto& d : drawn)
      d = p2.below(5);
    const bool has_number = std::find(std::begin(drawn), std::end(drawn), 2u) != std::end(drawn);
    Rng r2(seed);
    EXPECT_EQ(ga.tournament(nans, r2), has_number ? 2u : drawn[0]);
  }
}

TEST(GeneticAlgorithmTest, ElitismCopiesTheTopKFirstUnchanged) {
  v1::GaConfig c = ga_config(0.5, 1.0);  // every other child changes
  c.set_population(20);
  c.set_elitism(3);
  const GeneticAlgorithm ga(c, wide_layout(16, 4));
  Rng rng(31);
  std::vector<Genes> population;
  for (int i = 0; i < 20; ++i) {
    Genes g(16);
    for (double& v : g)
      v = rng.uniform(1.0, 2.0);
    population.push_back(g);
  }
  std::vector<double> fitness(20, 0.0);
  fitness[0] = kNaN;
  fitness[5] = 10.0;
  fitness[9] = 8.0;  // three tie for second: lower index first
  fitness[2] = 8.0;
  fitness[4] = 8.0;
  const auto next = ga.next_generation(population, fitness, rng);
  ASSERT_EQ(next.size(), 20u);
  EXPECT_EQ(next[0], population[5]);
  EXPECT_EQ(next[1], population[2]);
  EXPECT_EQ(next[2], population[4]);
  for (std::size_t k = 3; k < next.size(); ++k) {
    for (const Genes& parent : population)
      EXPECT_NE(next[k], parent) << "child " << k;
  }

  // NaN ranks below every number, NaNs among themselves by index.
  std::vector<double> mostly_nan(20, kNaN);
  mostly_nan[7] = -kInf;
  const auto next2 = ga.next_generation(population, mostly_nan, rng);
  EXPECT_EQ(next2[0], population[7]);
  EXPECT_EQ(next2[1], population[0]);
  EXPECT_EQ(next2[2], population[1]);
}

TEST(GeneticAlgorithmTest, NoElitismByDefaultGivesNoGuaranteedCopy) {
  v1::GaConfig c = ga_config(0.0, 1.0);
  ASSERT_EQ(c.elitism(), 0);
  const GeneticAlgorithm ga(c, dmm_layout());
  Rng rng(37);
  const auto population = ga.initial_population(rng);
  auto fitness = random_fitness(population.size(), rng);
  fitness[42] = 2.0;  // the unique best
  const auto next = ga.next_generation(population, fitness, rng);
  ASSERT_EQ(next.size(), 100u);
  EXPECT_EQ(std::count(next.begin(), next.end(), population[42]), 0);

  c.set_elitism(1);
  const GeneticAlgorithm elitist(c, dmm_layout());
  const auto kept = elitist.next_generation(population, fitness, rng);
  EXPECT_EQ(kept[0], population[42]);
  EXPECT_EQ(std::count(kept.begin(), kept.end(), population[42]), 1);
}

TEST(GeneticAlgorithmTest, SameSeedSameGenerationOtherSeedDifferent) {
  const GeneticAlgorithm ga({}, dmm_layout());
  Rng init(1);
  const auto population = ga.initial_population(init);
  Rng init_again(1);
  EXPECT_EQ(ga.initial_population(init_again), population);
  const auto fitness = random_fitness(population.size(), init);

  Rng r1(42);
  Rng r2(42);
  Rng r3(43);
  const auto a = ga.next_generation(population, fitness, r1);
  const auto b = ga.next_generation(population, fitness, r2);
  const auto other = ga.next_generation(population, fitness, r3);
  EXPECT_EQ(a, b);
  EXPECT_EQ(r1, r2);
  EXPECT_NE(a, other);
}

// initial_population and next_generation are exactly the documented draws
// and composition of the operators, whatever the rates (the crossover draw is
// made even at rate 0 or 1).
TEST(GeneticAlgorithmTest, NextGenerationFollowsTheDocumentedDrawOrder) {
  const GeneLayout layout = dmm_layout();
  for (const double crossover_rate : {0.0, 0.5, 1.0}) {
    v1::GaConfig c = ga_config(crossover_rate, 0.2);
    c.set_population(30);
    c.set_elitism(2);
    c.set_tournament_size(3);
    const GeneticAlgorithm ga(c, layout);
    Rng rng(47);
    Rng predict(47);
    const auto population = ga.initial_population(rng);
    for (const Genes& g : population) {
      for (std::size_t i = 0; i < g.size(); ++i) {
        const GeneSpec& s = layout.genes[i];
        ASSERT_EQ(g[i], s.has_initial ? s.initial : predict.uniform(s.lo, s.hi));
      }
    }
    ASSERT_EQ(rng, predict);
    const auto fitness = random_fitness(population.size(), rng);
    predict = rng;

    std::vector<std::size_t> order(population.size());
    for (std::size_t i = 0; i < order.size(); ++i)
      order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t i, std::size_t j) { return fitness[i] > fitness[j]; });
    std::vector<Genes> expected{population[order[0]], population[order[1]]};
    while (expected.size() < 30) {
      Genes child = population[ga.tournament(fitness, predict)];
      if (predict.uniform() < crossover_rate) {
        child = ga.crossover(child, population[ga.tournament(fitness, predict)], predict);
      }
      ga.mutate(child, predict);
      expected.push_back(child);
    }
    EXPECT_EQ(ga.next_generation(population, fitness, rng), expected) << crossover_rate;
    EXPECT_EQ(rng, predict) << crossover_rate;
  }
}

// A golden value: any change to the operators, their draw order or Rng
// changes it, and should be deliberate (update the constant in the same
// commit, and say why).
TEST(GeneticAlgorithmTest, GoldenGenerationOfTheChapter6Config) {
  const GeneticAlgorithm ga({}, dmm_layout());
  Rng rng(2024);
  auto population = ga.initial_population(rng);
  for (int gen = 0; gen < 5; ++gen) {
    std::vector<double> fitness(population.size());
    for (std::size_t i = 0; i < population.size(); ++i)
      fitness[i] = population[i][2];
    population = ga.next_generation(population, fitness, rng);
  }
  EXPECT_EQ(hash_population(population), 0x59513c86f743664fULL)
      << std::hex << hash_population(population);
}

// --- Geographic (ring) selection and single-point crossover (chapter 5) ---

v1::GaConfig ring_config(int population, int radius) {
  v1::GaConfig c = ga_config(0.25, 0.2);
  c.set_population(population);
  c.set_selection(v1::GaConfig::RING);
  c.set_ring_radius(radius);
  c.set_crossover(v1::GaConfig::SINGLE_POINT);
  return c;
}

// A ring whose neighbourhood covers the population is the panmictic
// tournament GA, draw for draw; one position short of it is not.
TEST(GeneticAlgorithmTest, RingCoveringThePopulationIsPanmictic) {
  const GeneLayout layout = wide_layout(16, 1);
  for (const int radius : {75, 1000}) {
    v1::GaConfig panmictic = ring_config(150, radius);
    panmictic.set_selection(v1::GaConfig::PANMICTIC);
    const GeneticAlgorithm ring(ring_config(150, radius), layout);
    const GeneticAlgorithm whole(panmictic, layout);
    Rng init(3);
    auto population = ring.initial_population(init);
    Rng r1(9);
    Rng r2(9);
    auto a = population;
    auto b = population;
    for (int gen = 0; gen < 5; ++gen) {
      std::vector<double> fa(a.size()), fb(b.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        fa[i] = a[i][0];
        fb[i] = b[i][0];
      }
      a = ring.next_generation(a, fa, r1);
      b = whole.next_generation(b, fb, r2);
    }
    EXPECT_EQ(a, b) << radius;
    EXPECT_EQ(r1, r2) << radius;
  }
  const GeneticAlgorithm near_ring(ring_config(150, 74), layout);
  const GeneticAlgorithm whole(ga_config(0.25, 0.2), layout);
  Rng init(3);
  const auto population = near_ring.initial_population(init);
  std::vector<double> f(population.size());
  for (std::size_t i = 0; i < f.size(); ++i)
    f[i] = population[i][0];
  Rng r1(9);
  Rng r2(9);
  EXPECT_NE(near_ring.next_generation(population, f, r1), whole.next_generation(population, f, r2));
}

// Ring distance between positions a and b of n.
std::size_t ring_distance(std::size_t a, std::size_t b, std::size_t n) {
  const std::size_t d = a > b ? a - b : b - a;
  return std::min(d, n - d);
}

// Every contestant of child p's tournament lies within the radius of p, and
// every position of the neighbourhood is drawn.
TEST(GeneticAlgorithmTest, RingTournamentDrawsOnlyNeighbours) {
  const GeneticAlgorithm ga(ring_config(40, 3), wide_layout(4, 1));
  v1::GaConfig one = ring_config(40, 3);
  one.set_tournament_size(1);
  const GeneticAlgorithm uniform(one, wide_layout(4, 1));
  const std::vector<double> fitness(40, 0.0);
  Rng rng(5);
  for (const std::size_t p : {std::size_t{0}, std::size_t{1}, std::size_t{20}, std::size_t{39}}) {
    std::set<std::size_t> seen;
    for (int k = 0; k < 2000; ++k) {
      const std::size_t w = uniform.tournament_at(fitness, p, rng);
      ASSERT_LE(ring_distance(w, p, 40), 3u) << p;
      seen.insert(w);
      ASSERT_LE(ring_distance(ga.tournament_at(fitness, p, rng), p, 40), 3u) << p;
    }
    EXPECT_EQ(seen.size(), 7u) << p;  // p - 3 .. p + 3
  }
}

// With radius 1, a gene held only at position 10 can be at most g positions
// away after g generations, whatever the draws; and it does spread.
TEST(GeneticAlgorithmTest, RingOfRadiusOneSpreadsAtMostOnePositionPerGeneration) {
  constexpr std::size_t kN = 40;
  constexpr std::size_t kOrigin = 10;
  GeneLayout layout = wide_layout(4, 1);
  v1::GaConfig c = ring_config(kN, 1);
  c.set_mutation_rate(0.0);  // genes move only by selection and crossover
  const GeneticAlgorithm ga(c, layout);
  std::size_t farthest_overall = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    std::vector<Genes> population(kN, Genes(4, 0.0));
    population[kOrigin] = Genes(4, 1.0);
    Rng rng(seed);
    for (std::size_t gen = 1; gen <= 8; ++gen) {
      std::vector<double> fitness(kN);
      for (std::size_t i = 0; i < kN; ++i)
        fitness[i] = population[i][0] + population[i][3];  // carriers of the marker win
      population = ga.next_generation(population, fitness, rng);
      std::size_t farthest = 0;
      for (std::size_t i = 0; i < kN; ++i) {
        const bool carrier = std::any_of(population[i].begin(), population[i].end(),
                                         [](double v) { return v != 0.0; });
        if (carrier)
          farthest = std::max(farthest, ring_distance(i, kOrigin, kN));
      }
      ASSERT_LE(farthest, gen) << "seed " << seed << " generation " << gen;
      farthest_overall = std::max(farthest_overall, farthest);
    }
  }
  EXPECT_GE(farthest_overall, 4u);  // it spreads, not just stays put
  // A radius of 3 lets it jump further than one position in one generation.
  const GeneticAlgorithm wider(ring_config(kN, 3), layout);
  std::size_t jump = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    std::vector<Genes> population(kN, Genes(4, 0.0));
    population[kOrigin] = Genes(4, 1.0);
    std::vector<double> fitness(kN, 0.0);
    fitness[kOrigin] = 1.0;
    Rng rng(seed);
    const auto next = wider.next_generation(population, fitness, rng);
    for (std::size_t i = 0; i < kN; ++i) {
      if (next[i][0] != 0.0 || next[i][3] != 0.0)
        jump = std::max(jump, ring_distance(i, kOrigin, kN));
    }
  }
  EXPECT_GT(jump, 1u);
}

// Single-point crossover: a prefix from a, the rest from b, the cut uniform
// over the n - 1 places between genes.
TEST(GeneticAlgorithmTest, SinglePointCrossoverTakesAPrefixAndASuffix) {
  const GeneticAlgorithm ga(ring_config(10, 1), wide_layout(6, 1));
  const Genes a(6, 1.0);
  const Genes b(6, 2.0);
  std::vector<int> cuts(7, 0);
  Rng rng(11);
  for (int k = 0; k < 5000; ++k) {
    const Genes child = ga.crossover(a, b, rng);
    ASSERT_EQ(child.size(), 6u);
    const auto cut = static_cast<std::size_t>(std::count(child.begin(), child.end(), 1.0));
    ASSERT_GE(cut, 1u);
    ASSERT_LE(cut, 5u);
    for (std::size_t i = 0; i < 6; ++i)
      ASSERT_EQ(child[i], i < cut ? 1.0 : 2.0);
    ++cuts[cut];
  }
  for (int cut = 1; cut <= 5; ++cut)
    expect_binomial(static_cast<std::size_t>(cuts[static_cast<std::size_t>(cut)]), 5000, 0.2,
                    "cut " + std::to_string(cut));
}

TEST(GeneticAlgorithmTest, KeepsThePopulationSizeAndChecksItsInputs) {
  const GeneticAlgorithm ga({}, wide_layout(8, 4));
  const std::vector<Genes> small(7, Genes(8, 1.0));
  const std::vector<double> fitness(7, 0.0);
  Rng rng(53);
  EXPECT_EQ(ga.next_generation(small, fitness, rng).size(), 100u);
  EXPECT_THROW(ga.next_generation(small, std::vector<double>(6, 0.0), rng), Error);
  EXPECT_THROW(ga.next_generation({}, {}, rng), Error);
  const std::vector<Genes> wrong(7, Genes(9, 1.0));
  EXPECT_THROW(ga.next_generation(wrong, fitness, rng), Error);
}

}  // namespace
}  // namespace sinew::ga
