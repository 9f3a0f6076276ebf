// Whole NEAT epochs: invariants, determinism, exact checkpoint and resume,
// the config rules of both vocabularies.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <vector>

#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/neat/Network.hpp"
#include "sinew/master/evolution/neat/Neat.hpp"

namespace sinew::neat {
namespace {

// XOR's fitness, written out here so the test needs no task library.
double xor_fitness(const Genome& g) {
  Network net(g, {v1::NeatNetworkConfig::FEED_FORWARD, 1.0});
  static constexpr double kPatterns[4][3] = {{0, 0, 0}, {0, 1, 1}, {1, 0, 1}, {1, 1, 0}};
  double error = 0.0;
  for (const auto& p : kPatterns) {
    net.reset();
    net.activate(p);
    error += std::fabs(p[2] - net.outputs()[0]);
  }
  return (4.0 - error) * (4.0 - error);
}

std::vector<double> evaluate(const Population& p) {
  std::vector<double> f;
  for (const Genome& g : p.genomes)
    f.push_back(xor_fitness(g));
  return f;
}

v1::NeatConfig multineat_config() {
  v1::NeatConfig c;
  c.set_population(60);
  c.set_compatibility_threshold(2.0);
  c.set_min_species(3);
  c.set_max_species(6);
  c.mutable_multineat();
  return c;
}

v1::NeatConfig stanley_config() {
  v1::NeatConfig c;
  c.set_population(60);
  c.set_compatibility_threshold(3.0);
  c.set_dynamic_compatibility(false);
  c.set_recurrent_prob(0.1);
  c.mutable_stanley()->set_dropoff_age(5);  // exercise the dropoff and the top-2 rule
  return c;
}

std::string state_bytes(const Population& p, const Rng& rng) {
  v1::NeatState m = to_proto(p);
  m.set_rng_state(rng.state());
  return m.SerializeAsString();
}

void expect_invariants(const Neat& neat, const Population& p) {
  ASSERT_EQ(p.genomes.size(), static_cast<std::size_t>(neat.settings().shared.population()));
  std::vector<int> seen(p.genomes.size(), 0);
  std::set<std::uint32_t> species_ids;
  for (const Species& s : p.species) {
    EXPECT_FALSE(s.members.empty());
    EXPECT_TRUE(species_ids.insert(s.id).second);
    EXPECT_EQ(validate(s.representative), "");
    for (std::uint32_t m : s.members) {
      ASSERT_LT(m, p.genomes.size());
      ++seen[m];
    }
  }
  std::set<std::uint64_t> ids;
  // One innovation per (from, to) across the whole population.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> numbers;
  for (std::size_t i = 0; i < p.genomes.size(); ++i) {
    const Genome& g = p.genomes[i];
    EXPECT_EQ(seen[i], 1) << "genome " << i << " in " << seen[i] << " species";
    EXPECT_EQ(validate(g), "") << "genome " << i;
    EXPECT_TRUE(ids.insert(g.id).second) << "duplicate genome id " << g.id;
    EXPECT_LT(g.id, p.next_genome_id);
    for (const LinkGene& l : g.links) {
      const auto [it, added] = numbers.try_emplace({l.from, l.to}, l.innovation);
      EXPECT_EQ(it->second, l.innovation) << l.from << " -> " << l.to;
      EXPECT_LE(std::fabs(l.weight), neat.settings().shared.max_weight());
    }
  }
}

TEST(NeatEngine, InitialPopulation) {
  const Neat neat(multineat_config(), 2, 1);
  Rng rng(1);
  const Population p = neat.initial_population(rng);
  expect_invariants(neat, p);
  EXPECT_EQ(p.generation, 0u);
  EXPECT_EQ(p.compatibility_threshold, 2.0);
  for (const Genome& g : p.genomes) {
    EXPECT_EQ(g.links.size(), 3u);
    for (const LinkGene& l : g.links)
      EXPECT_LE(std::fabs(l.weight), 1.0);
  }
}

TEST(NeatEngine, EpochsKeepEveryInvariant) {
  for (const v1::NeatConfig& config : {multineat_config(), stanley_config()}) {
    const Neat neat(config, 2, 1);
    Rng rng(7);
    Population p = neat.initial_population(rng);
    for (int gen = 0; gen < 40; ++gen) {
      const std::vector<double> f = evaluate(p);
      neat.epoch(p, f, rng);
      expect_invariants(neat, p);
      ASSERT_EQ(p.generation, static_cast<std::uint32_t>(gen + 1));
    }
    std::size_t hidden = 0;
    for (const Genome& g : p.genomes)
      hidden += g.hidden_count();
    EXPECT_GT(hidden, 0u) << "no structure grew in 40 generations";
  }
}

TEST(NeatEngine, SpeciesLeadersAreCarriedOverUnchanged) {
  const Neat neat(multineat_config(), 2, 1);
  Rng rng(3);
  Population p = neat.initial_population(rng);
  for (int gen = 0; gen < 10; ++gen) {
    const std::vector<double> f = evaluate(p);
    // Each species' leader (the first of the fittest), and the champion.
    std::vector<Genome> leaders;
    std::size_t champion = 0;
    for (const Species& s : p.species) {
      std::uint32_t leader = s.members.front();
      for (std::uint32_t m : s.members) {
        if (f[m] > f[leader] || (f[m] == f[leader] && m < leader))
          leader = m;
      }
      leaders.push_back(p.genomes[leader]);
      if (f[leader] > f[champion] || (f[leader] == f[champion] && leader < champion))
        champion = leader;
    }
    const Genome best = p.genomes[champion];
    neat.epoch(p, f, rng);
    // The champion comes first, unchanged; every baby that copies a leader
    // exactly starts its species' offspring.
    EXPECT_TRUE(p.genomes[0].same_genes(best)) << "generation " << gen;
    std::size_t copies = 0;
    for (const Genome& leader : leaders) {
      for (const Genome& g : p.genomes)
        copies += g.same_genes(leader) ? 1 : 0;
    }
    EXPECT_GE(copies, 1u);
  }
}

// MultiNEAT 2024's tournament (Species::GetIndividual): T members drawn
// uniformly from the whole species, not only its best survival_rate, and
// the one of rank i among them taken with weight T - i. With no crossover
// every baby but the leader's copy is a clone of its mom (the lineage
// names her), so the moms' ranks show the rule: under the old "fittest of
// T draws among the parents" none would rank below the parent pool.
TEST(NeatEngine, MultineatTournamentDrawsFromTheWholeSpeciesByRank) {
  constexpr int kSize = 200;
  constexpr int kTournament = 5;
  v1::NeatConfig c;
  c.set_population(kSize);
  c.set_compatibility_threshold(1e6);  // one species
  c.set_dynamic_compatibility(false);
  c.mutable_multineat()->set_crossover_rate(0.0);
  c.mutable_multineat()->set_tournament_size(kTournament);
  const Neat neat(c, 2, 1);
  // P(the chosen mom ranks at `k` or below, from 0): the i-th lowest rank
  // of T uniform draws is >= k when at most i draws are below k.
  const auto expected_at_or_below = [&](int k) {
    const double q = static_cast<double>(k) / kSize;  // a draw ranks above k
    double total = 0.0;
    for (int i = 0; i < kTournament; ++i) {
      double at_most_i = 0.0;
      for (int j = 0; j <= i; ++j) {
        double binomial = 1.0;
        for (int m = 0; m < j; ++m)
          binomial = binomial * (kTournament - m) / (m + 1);
        at_most_i += binomial * std::pow(q, j) * std::pow(1.0 - q, kTournament - j);
      }
      total += (kTournament - i) / (kTournament * (kTournament + 1) / 2.0) * at_most_i;
    }
    return total;
  };
  std::vector<double> fitness(kSize);
  for (int i = 0; i < kSize; ++i)
    fitness[static_cast<std::size_t>(i)] = i + 1.0;  // genome kSize - 1 - r has rank r
  std::map<int, int> moms_at_or_below;  // pool size 41 (ranks 0 .. 40) and the bottom half
  int babies = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Rng rng(seed);
    Population p = neat.initial_population(rng);
    ASSERT_EQ(p.species.size(), 1u);
    std::vector<Parents> lineage;
    neat.epoch(p, fitness, rng, &lineage);
    for (const Parents& b : lineage) {
      if (b.copied)
        continue;
      ASSERT_EQ(b.mom, b.dad) << "no crossover: a clone";
      const int rank = kSize - 1 - static_cast<int>(b.mom);
      ++babies;
      for (const int k : {41, 100})
        moms_at_or_below[k] += rank >= k ? 1 : 0;
    }
  }
  ASSERT_EQ(babies, 10 * (kSize - 1));
  for (const int k : {41, 100}) {
    const double want = expected_at_or_below(k);
    const double got = static_cast<double>(moms_at_or_below[k]) / babies;
    const double sd = std::sqrt(want * (1.0 - want) / babies);
    EXPECT_NEAR(got, want, 5.0 * sd) << "moms ranked " << k << " or below";
    EXPECT_GT(moms_at_or_below[k], 0) << "ranks below the parent pool are drawn";
  }
}

TEST(NeatEngine, SameSeedSameRun) {
  for (const v1::NeatConfig& config : {multineat_config(), stanley_config()}) {
    const Neat neat(config, 2, 1);
    std::string bytes[2];
    for (auto& b : bytes) {
      Rng rng(42);
      Population p = neat.initial_population(rng);
      for (int gen = 0; gen < 25; ++gen)
        neat.epoch(p, evaluate(p), rng);
      b = state_bytes(p, rng);
    }
    EXPECT_EQ(bytes[0], bytes[1]);
    Rng other(43);
    Population q = neat.initial_population(other);
    for (int gen = 0; gen < 25; ++gen)
      neat.epoch(q, evaluate(q), other);
    EXPECT_NE(state_bytes(q, other), bytes[0]);
  }
}

// stanley.multipoint_keeps_disabled reaches the crossover: off (the
// default) is the run without the key, on changes it, and on keeps more
// links disabled (a gene disabled in both parents is never enabled again by
// a multipoint mating).
TEST(NeatEngine, MultipointKeepsDisabledReachesTheCrossover) {
  const auto run = [](const v1::NeatConfig& config, std::size_t& disabled) {
    const Neat neat(config, 2, 1);
    Rng rng(42);
    Population p = neat.initial_population(rng);
    disabled = 0;
    for (int gen = 0; gen < 25; ++gen) {
      neat.epoch(p, evaluate(p), rng);
      for (const Genome& g : p.genomes)
        disabled += static_cast<std::size_t>(std::count_if(
            g.links.begin(), g.links.end(), [](const LinkGene& l) { return !l.enabled; }));
    }
    return state_bytes(p, rng);
  };
  v1::NeatConfig on = stanley_config();
  on.mutable_stanley()->set_multipoint_keeps_disabled(true);
  v1::NeatConfig off = stanley_config();
  off.mutable_stanley()->set_multipoint_keeps_disabled(false);
  std::size_t disabled_default = 0;
  std::size_t disabled_off = 0;
  std::size_t disabled_on = 0;
  const std::string by_default = run(stanley_config(), disabled_default);
  EXPECT_EQ(run(off, disabled_off), by_default);
  EXPECT_NE(run(on, disabled_on), by_default);
  EXPECT_GT(disabled_on, disabled_off);
}

// stanley.joined_babies_breed (NEAT 1.2.1's Species::reproduce): babies
// that join a species before it breeds become its parents, so they are
// mutated again within one epoch and species split faster. Off (the
// default) is the run without the key; with one species there is nothing
// to join before it breeds, so on changes nothing; with many, the species
// count grows faster over the first epochs (NEAT 1.2.1's trace on the double
// pole: 14, 44 and 91 species after 1, 2 and 3 epochs, Sinew without the
// key 9.5, 26 and 57; docs/neat.md).
TEST(NeatEngine, JoinedBabiesBreedSplitsSpeciesFaster) {
  const auto run = [](v1::NeatConfig config, std::uint64_t seed, double& species) {
    config.set_population(300);
    const Neat neat(config, 2, 1);
    Rng rng(seed);
    Population p = neat.initial_population(rng);
    species = 0.0;
    for (int gen = 0; gen < 4; ++gen) {
      neat.epoch(p, evaluate(p), rng);
      expect_invariants(neat, p);
      species += static_cast<double>(p.species.size());
    }
    return state_bytes(p, rng);
  };
  v1::NeatConfig split = stanley_config();  // NEAT 1.2.1's p2nv distance
  split.set_compatibility_threshold(4.0);
  split.mutable_stanley()->set_c3(3.0);
  split.mutable_stanley()->set_weight_mut_power(1.8);
  v1::NeatConfig one = split;
  one.set_compatibility_threshold(1e6);
  double off_species = 0.0;
  double on_species = 0.0;
  double ignored = 0.0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    v1::NeatConfig on = split;
    on.mutable_stanley()->set_joined_babies_breed(true);
    v1::NeatConfig off = split;
    off.mutable_stanley()->set_joined_babies_breed(false);
    double s_off = 0.0;
    double s_on = 0.0;
    const std::string by_default = run(split, seed, ignored);
    EXPECT_EQ(run(off, seed, s_off), by_default);
    EXPECT_NE(run(on, seed, s_on), by_default);
    off_species += s_off;
    on_species += s_on;
    v1::NeatConfig one_on = one;
    one_on.mutable_stanley()->set_joined_babies_breed(true);
    EXPECT_EQ(run(one_on, seed, ignored), run(one, seed, ignored));
  }
  EXPECT_GT(on_species, 1.1 * off_species) << on_species << " against " << off_species;
}

// Stop after `stop` generations, save, restore from the bytes in a fresh
// engine, carry on: the same bytes as a run that never stopped.
TEST(NeatEngine, CheckpointResumeIsExact) {
  v1::NeatConfig one_generation = stanley_config();
  one_generation.set_innovations_forever(false);
  v1::NeatConfig joined = stanley_config();
  joined.mutable_stanley()->set_joined_babies_breed(true);
  for (const v1::NeatConfig& config :
       {multineat_config(), stanley_config(), one_generation, joined}) {
    constexpr int kTotal = 30;
    for (int stop : {0, 1, 13}) {
      const Neat neat(config, 2, 1);
      Rng rng(99);
      Population p = neat.initial_population(rng);
      std::string saved;
      for (int gen = 0; gen < kTotal; ++gen) {
        if (gen == stop) {
          v1::NeatState m = to_proto(p);
          m.set_rng_state(rng.state());
          saved = m.SerializeAsString();
        }
        neat.epoch(p, evaluate(p), rng);
      }
      const std::string uninterrupted = state_bytes(p, rng);

      v1::NeatState m;
      ASSERT_TRUE(m.ParseFromString(saved));
      const Neat resumed_engine(config, 2, 1);
      Population q = from_proto(m);
      Rng resumed_rng;
      resumed_rng.set_state(m.rng_state());
      EXPECT_EQ(q.generation, static_cast<std::uint32_t>(stop));
      for (int gen = stop; gen < kTotal; ++gen)
        resumed_engine.epoch(q, evaluate(q), resumed_rng);
      EXPECT_EQ(state_bytes(q, resumed_rng), uninterrupted)
          << "vocabulary " << (config.has_stanley() ? "stanley" : "multineat")
          << ", innovations_forever " << config.innovations_forever() << ", stop " << stop;
    }
  }
}

TEST(NeatEngine, UnusableFitnessCountsAsTheWorst) {
  const Neat neat(multineat_config(), 2, 1);
  Rng rng(5);
  Population p = neat.initial_population(rng);
  std::vector<double> f(p.genomes.size(), 1.0);
  f[0] = std::numeric_limits<double>::quiet_NaN();
  f[1] = -3.0;
  f[2] = std::numeric_limits<double>::infinity();
  f[3] = 5.0;
  const Genome best = p.genomes[3];
  neat.epoch(p, f, rng);
  expect_invariants(neat, p);
  EXPECT_TRUE(p.genomes[0].same_genes(best));  // the champion's species breeds first
  std::vector<double> wrong(3, 1.0);
  EXPECT_THROW(neat.epoch(p, wrong, rng), Error);
}

TEST(NeatEngine, DynamicThresholdSteersTheSpeciesCount) {
  v1::NeatConfig c = multineat_config();
  c.set_compatibility_threshold(0.01);  // far too low: one species per genome
  c.set_compatibility_modifier(0.5);
  const Neat neat(c, 2, 1);
  Rng rng(6);
  Population p = neat.initial_population(rng);
  EXPECT_GT(p.species.size(), 30u);
  for (int gen = 0; gen < 40; ++gen)
    neat.epoch(p, evaluate(p), rng);
  EXPECT_GT(p.compatibility_threshold, 1.0);
  EXPECT_LT(p.species.size(), 30u);
}

TEST(NeatEngine, NormalizedDistanceKeepsStructuralVariantsTogether) {
  // Distance by structure only, threshold 0.5: one new gene (1) founds a
  // species unless normalize_genome_size divides it by the link count (>= 3).
  v1::NeatConfig c = multineat_config();
  c.set_compatibility_threshold(0.5);
  c.set_dynamic_compatibility(false);
  c.set_recurrent_prob(0.0);
  auto& m = *c.mutable_multineat();
  m.set_weight_diff_coeff(0.0);
  m.set_add_neuron_prob(0.3);
  m.set_add_link_prob(0.3);
  m.set_remove_link_prob(0.0);
  m.set_mutate_weights_prob(0.4);
  std::size_t species[2] = {0, 0};
  for (const bool normalize : {false, true}) {
    c.mutable_multineat()->set_normalize_genome_size(normalize);
    const Neat neat(c, 2, 1);
    Rng rng(8);
    Population p = neat.initial_population(rng);
    EXPECT_EQ(p.species.size(), 1u);  // one topology, weights ignored
    for (int gen = 0; gen < 6; ++gen)
      neat.epoch(p, evaluate(p), rng);
    expect_invariants(neat, p);
    species[normalize ? 1 : 0] = p.species.size();
  }
  EXPECT_GT(species[0], 10u);
  EXPECT_LT(species[1] * 3, species[0]);
}

// NEAT 1.2.1's delta coding: after dropoff_age + 5 epochs without a better
// champion, only the best two species breed, half the population each, and
// every baby is its species' champion: one unchanged, the rest with their
// weights mutated or (20%) one link added.
TEST(NeatEngine, StagnantStanleyPopulationBreedsFromTwoChampions) {
  v1::NeatConfig c = stanley_config();
  c.mutable_stanley()->set_mutate_add_link_prob(0.5);
  c.mutable_stanley()->set_mutate_add_node_prob(0.3);
  const Neat neat(c, 2, 1);
  Rng rng(12);
  Population p = neat.initial_population(rng);
  const std::vector<double> flat(p.genomes.size(), 1.0);  // never improves after the first
  for (int gen = 0; gen < 4; ++gen)
    neat.epoch(p, flat, rng);  // grow a few species
  ASSERT_GE(p.species.size(), 3u);
  bool seen = false;
  for (int gen = 0; gen < 12 && !seen; ++gen) {
    // Equal fitness: species rank by id and members by index, so the two
    // champions are the first members of the two lowest species ids.
    std::vector<const Species*> order;
    for (const Species& s : p.species)
      order.push_back(&s);
    std::sort(order.begin(), order.end(),
              [](const Species* a, const Species* b) { return a->id < b->id; });
    const auto first = [&](const Species* s) {
      return p.genomes[*std::min_element(s->members.begin(), s->members.end())];
    };
    const Genome champions[2] = {first(order[0]), first(order[1])};
    const std::uint32_t stagnant = p.gens_no_improvement;
    neat.epoch(p, flat, rng);
    expect_invariants(neat, p);
    if (p.gens_no_improvement >= stagnant)
      continue;  // not this epoch: the counter is reset when delta coding runs
    seen = true;
    EXPECT_EQ(stagnant + 1, static_cast<std::uint32_t>(c.stanley().dropoff_age()) + 5);
    int exact[2] = {0, 0};
    int weights[2] = {0, 0};
    int linked[2] = {0, 0};
    for (const Genome& g : p.genomes) {
      int from = -1;
      for (int k = 0; k < 2 && from < 0; ++k) {
        const Genome& champ = champions[k];
        if (g.neurons.size() != champ.neurons.size())
          continue;
        std::set<std::uint32_t> mine, theirs;
        for (const LinkGene& l : g.links)
          mine.insert(l.innovation);
        for (const LinkGene& l : champ.links)
          theirs.insert(l.innovation);
        if (g.same_genes(champ)) {
          ++exact[k];
          from = k;
        } else if (mine == theirs) {
          ++weights[k];
          from = k;
        } else if (mine.size() == theirs.size() + 1 &&
                   std::includes(mine.begin(), mine.end(), theirs.begin(), theirs.end())) {
          ++linked[k];
          from = k;
        }
      }
      EXPECT_GE(from, 0) << "genome " << g.id << " is no champion's baby";
    }
    for (int k = 0; k < 2; ++k) {
      EXPECT_GE(exact[k], 1) << "champion " << k;  // more if an add-link found no open pair
      EXPECT_EQ(exact[k] + weights[k] + linked[k], 30) << "champion " << k;  // half of 60
      EXPECT_GT(weights[k], linked[k]) << "champion " << k;                  // 80% / 20%
    }
  }
  EXPECT_TRUE(seen) << "delta coding never ran";
}

// NEAT 1.2.1's obliteration, every obliterate_interval epochs: the worst
// species at least 20 epochs old is marked for good (x 0.01, as a stagnant
// one); if no other is that old, the best species is.
TEST(NeatEngine, ObliterationMarksTheWorstOldSpecies) {
  v1::NeatConfig c = stanley_config();
  c.mutable_stanley()->set_dropoff_age(1000);  // keep stagnation out of it
  c.mutable_stanley()->set_obliterate_interval(10);
  const Neat neat(c, 2, 1);
  Rng rng(31);
  Population p = neat.initial_population(rng);
  for (int gen = 0; gen < 9; ++gen) {
    neat.epoch(p, evaluate(p), rng);
    for (const Species& s : p.species)
      EXPECT_FALSE(s.obliterated) << "epoch " << gen + 1;
  }
  ASSERT_GE(p.species.size(), 3u);
  // Rank the species as the epoch will (leader fitness, then the lower id).
  const std::vector<double> f = evaluate(p);
  const auto ranked = [&](const Population& q) {
    std::vector<std::pair<double, std::uint32_t>> r;
    for (const Species& s : q.species) {
      double best = 0.0;
      for (std::uint32_t m : s.members)
        best = std::max(best, f[m]);
      r.push_back({-best, s.id});
    }
    std::sort(r.begin(), r.end());
    return r;
  };

  // Epoch 10, no species 20 epochs old: the best one is marked, survives
  // (the champion's species always breeds), and the mark is checkpointed.
  Population young = p;
  Rng young_rng = rng;
  for (Species& s : young.species)
    s.age = 3;
  const std::uint32_t best_id = ranked(young).front().second;
  neat.epoch(young, f, young_rng);
  int marked = 0;
  for (const Species& s : young.species) {
    EXPECT_EQ(s.obliterated, s.id == best_id) << "species " << s.id;
    marked += s.obliterated ? 1 : 0;
  }
  EXPECT_EQ(marked, 1);
  const Population restored = from_proto(to_proto(young));
  for (std::size_t i = 0; i < young.species.size(); ++i)
    EXPECT_EQ(restored.species[i].obliterated, young.species[i].obliterated);

  // Epoch 10 with the worst species old: that one is marked, and its
  // fitness x 0.01 ends it (or it survives marked); no other is marked.
  Population old = p;
  Rng old_rng = rng;
  const std::uint32_t worst_id = ranked(old).back().second;
  for (Species& s : old.species)
    s.age = s.id == worst_id ? 25 : 3;
  neat.epoch(old, f, old_rng);
  for (const Species& s : old.species)
    EXPECT_EQ(s.obliterated, s.id == worst_id) << "species " << s.id;

  // Interval 0: never.
  c.mutable_stanley()->set_obliterate_interval(0);
  const Neat never(c, 2, 1);
  Population off = p;
  Rng off_rng = rng;
  for (Species& s : off.species)
    s.age = 3;
  never.epoch(off, f, off_rng);
  for (const Species& s : off.species)
    EXPECT_FALSE(s.obliterated);
}

TEST(NeatEngine, StateRejectsBrokenMembership) {
  const Neat neat(multineat_config(), 2, 1);
  Rng rng(1);
  const Population p = neat.initial_population(rng);
  v1::NeatState m = to_proto(p);
  m.mutable_species(0)->add_members(0);  // genome 0 twice
  EXPECT_THROW(from_proto(m), Error);
  v1::NeatState m2 = to_proto(p);
  m2.mutable_species(0)->set_members(0, 1000);
  EXPECT_THROW(from_proto(m2), Error);
}

TEST(NeatSettings, VocabularyIsTheGivenOne) {
  v1::NeatConfig c;
  EXPECT_FALSE(resolve(c).stanley_rules());  // neither given: MultiNEAT
  EXPECT_EQ(resolve(c).multineat.crossover_rate(), 0.75);
  EXPECT_EQ(resolve(c).excess_coeff, 1.0);
  c.mutable_stanley()->set_c3(2.5);
  const Settings s = resolve(c);
  EXPECT_TRUE(s.stanley_rules());
  EXPECT_EQ(s.weight_coeff, 2.5);
  EXPECT_EQ(s.parent_fraction, 0.2);
  EXPECT_EQ(s.stanley.dropoff_age(), 200);
}

TEST(NeatSettings, RejectsBadValues) {
  v1::NeatConfig c;
  c.set_min_species(10);
  c.set_max_species(5);
  EXPECT_THROW(resolve(c), ConfigError);
  v1::NeatConfig r;
  r.mutable_multineat()->set_crossover_rate(1.5);
  EXPECT_THROW(resolve(r), ConfigError);
  v1::NeatConfig z;
  auto* m = z.mutable_multineat();
  m->set_add_neuron_prob(0);
  m->set_add_link_prob(0);
  m->set_remove_link_prob(0);
  m->set_mutate_weights_prob(0);
  EXPECT_THROW(resolve(z), ConfigError);
  EXPECT_THROW(Neat(v1::NeatConfig{}, 2, 0), ConfigError);
}

}  // namespace
}  // namespace sinew::neat
