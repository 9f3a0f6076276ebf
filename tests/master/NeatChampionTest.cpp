// NEAT 1.2.1's champion rule (pole2_epoch): which genome a generation
// solve-tests, on hand-built species and through whole epochs.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/master/evolution/neat/Champion.hpp"
#include "sinew/master/evolution/neat/Neat.hpp"

namespace sinew::neat {
namespace {

Species species(std::uint32_t id, std::vector<std::uint32_t> members, double best, bool checked) {
  Species s;
  s.id = id;
  s.members = std::move(members);
  s.best_fitness = best;
  s.checked = checked;
  return s;
}

// Species 1 (genomes 0, 1; best ever 5, tested), 2 (genomes 2, 3; best ever
// 3, tested) and 3 (genome 4; new).
Population three_species() {
  Population p;
  p.genomes.resize(5);
  p.species = {species(1, {0, 1}, 5.0, true), species(2, {2, 3}, 3.0, true),
               species(3, {4}, 0.0, false)};
  return p;
}

TEST(NeatChampion, ASpeciesThatImprovesIsTestedBeforeAnUnchangedElite) {
  Population p = three_species();
  // Species 1's elite is unchanged at 5 (its best ever): it stays checked.
  // Species 2 improved from 3 to 3.5: unchecked again, and the best
  // unchecked species, ahead of the new species 3 (best 2).
  const std::vector<double> f = {5.0, 4.0, 1.0, 3.5, 2.0};
  EXPECT_EQ(champion_to_test(p, f), 3u);
  EXPECT_TRUE(p.species[0].checked);
  EXPECT_TRUE(p.species[1].checked);
  EXPECT_FALSE(p.species[2].checked);

  // The next generation, nothing improved (the epoch raised the bests):
  // the new species' champion, not the elite of species 1 again.
  p.species[1].best_fitness = 3.5;
  EXPECT_EQ(champion_to_test(p, f), 4u);
  p.species[2].best_fitness = 2.0;
  // Every species tested and none improved: NEAT 1.2.1 retests the best
  // species' champion (the first of its best, on ties).
  const std::vector<double> tie = {5.0, 5.0, 1.0, 3.5, 2.0};
  EXPECT_EQ(champion_to_test(p, tie), 0u);

  // Species 1 improves (a member at 6 over its best ever 5): tested next,
  // its new best member.
  const std::vector<double> better = {5.0, 6.0, 1.0, 3.5, 2.0};
  EXPECT_EQ(champion_to_test(p, better), 1u);
  EXPECT_TRUE(p.species[0].checked);
}

TEST(NeatChampion, AnUnchangedEliteIsNotRetestedWhileAnotherSpeciesIsUnchecked) {
  Population p = three_species();
  p.species[1].checked = false;
  p.species[2].checked = true;
  const std::vector<double> f = {5.0, 4.0, 1.0, 2.0, 9.0};  // species 3 best but tested
  // Species 3 leads with 9 > its best ever 0: it improved, so unchecked.
  EXPECT_EQ(champion_to_test(p, f), 4u);
  p.species[2].best_fitness = 9.0;
  // Now species 3 (unchanged) and 1 (unchanged) are checked: species 2.
  EXPECT_EQ(champion_to_test(p, f), 3u);
}

TEST(NeatChampion, TiesGoToThePopulationsSpeciesOrder) {
  Population p = three_species();
  for (Species& s : p.species) {
    s.checked = false;
    s.best_fitness = 4.0;  // none improves
  }
  const std::vector<double> f = {4.0, 4.0, 4.0, 1.0, 4.0};
  EXPECT_EQ(champion_to_test(p, f), 0u);
  EXPECT_EQ(champion_to_test(p, f), 2u);
  EXPECT_EQ(champion_to_test(p, f), 4u);
}

TEST(NeatChampion, UnusableFitnessCountsAsTheEpochCountsIt) {
  Population p = three_species();
  p.species[0].checked = false;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // NaN and negatives count as 1e-10: genome 1 (0.5) is species 1's best.
  EXPECT_EQ(champion_to_test(p, std::vector<double>{nan, 0.5, -1.0, nan, 0.1}), 1u);
}

TEST(NeatChampion, RejectsAFitnessVectorThatDoesNotFit) {
  Population p = three_species();
  EXPECT_THROW(champion_to_test(p, std::vector<double>{1.0, 2.0}), Error);
}

// The rule draws nothing and changes only the checked flags: an evolution
// that tests a champion every generation is the evolution that does not,
// and the flags survive a checkpoint.
TEST(NeatChampion, DoesNotChangeTheEvolutionAndSurvivesACheckpoint) {
  v1::NeatConfig c;
  c.set_population(60);
  c.set_compatibility_threshold(3.0);
  c.set_dynamic_compatibility(false);
  c.mutable_stanley();
  const Neat engine(c, 2, 1);
  Rng rng_a(5);
  Rng rng_b(5);
  Population a = engine.initial_population(rng_a);
  Population b = engine.initial_population(rng_b);
  for (int gen = 0; gen < 12; ++gen) {
    std::vector<double> f;
    for (const Genome& g : a.genomes) {
      double sum = 0.0;
      for (const LinkGene& l : g.links)
        sum += std::fabs(l.weight);
      f.push_back(1.0 + sum + static_cast<double>(g.links.size()));
    }
    const std::uint32_t tested = champion_to_test(a, f);
    ASSERT_LT(tested, a.genomes.size());
    EXPECT_EQ(std::count_if(a.species.begin(), a.species.end(),
                            [&](const Species& s) {
                              return s.checked && std::find(s.members.begin(), s.members.end(),
                                                            tested) != s.members.end();
                            }),
              1);
    const Population restored = from_proto(to_proto(a));
    EXPECT_EQ(restored.species, a.species);
    engine.epoch(a, f, rng_a);
    engine.epoch(b, f, rng_b);
    ASSERT_EQ(a.genomes, b.genomes) << "generation " << gen;
    ASSERT_EQ(rng_a.state(), rng_b.state());
  }
}

}  // namespace
}  // namespace sinew::neat
