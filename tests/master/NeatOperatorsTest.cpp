// The NEAT operators alone: innovation history, mutations, crossover,
// compatibility distance.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/common/neat/Network.hpp"
#include "sinew/master/evolution/neat/Crossover.hpp"
#include "sinew/master/evolution/neat/Distance.hpp"
#include "sinew/master/evolution/neat/InnovationHistory.hpp"
#include "sinew/master/evolution/neat/Mutation.hpp"
#include "sinew/master/evolution/neat/Settings.hpp"

namespace sinew::neat {
namespace {

constexpr auto kSigmoid = v1::NeatNeuronGene::SIGMOID_STEEPENED;

Settings multineat_settings(double recurrent_prob = 0.25) {
  v1::NeatConfig c;
  c.set_recurrent_prob(recurrent_prob);
  c.mutable_multineat();
  return resolve(c);
}

Settings stanley_settings() {
  v1::NeatConfig c;
  c.mutable_stanley();
  return resolve(c);
}

// True if the non-recurrent, non-loop links of g hold no cycle.
bool forward_links_acyclic(const Genome& g) {
  const std::size_t n = g.neurons.size();
  std::vector<std::vector<std::size_t>> out(n);
  std::vector<int> in(n, 0);
  for (const LinkGene& l : g.links) {
    if (l.recurrent || l.from == l.to)
      continue;
    out[static_cast<std::size_t>(g.neuron_index(l.from))].push_back(
        static_cast<std::size_t>(g.neuron_index(l.to)));
    ++in[static_cast<std::size_t>(g.neuron_index(l.to))];
  }
  std::vector<std::size_t> ready;
  for (std::size_t i = 0; i < n; ++i) {
    if (in[i] == 0)
      ready.push_back(i);
  }
  std::size_t seen = 0;
  while (!ready.empty()) {
    const std::size_t i = ready.back();
    ready.pop_back();
    ++seen;
    for (std::size_t j : out[i]) {
      if (--in[j] == 0)
        ready.push_back(j);
    }
  }
  return seen == n;
}

// Every link of g has the number the history gives its (from, to).
void expect_numbers_match_history(const Genome& g, InnovationHistory& h) {
  const std::size_t before = h.link_count();
  for (const LinkGene& l : g.links)
    EXPECT_EQ(h.link(l.from, l.to), l.innovation) << l.from << " -> " << l.to;
  EXPECT_EQ(h.link_count(), before) << "a genome used a link the history never made";
}

TEST(NeatInnovationHistory, SameLinkSameNumber) {
  const Genome seed = seed_genome(2, 1, kSigmoid);
  InnovationHistory h(seed);
  EXPECT_EQ(h.next_innovation(), 3u);
  EXPECT_EQ(h.next_neuron(), 4u);
  EXPECT_EQ(h.link(1, 3), 1u);  // a seed link keeps its number
  const std::uint32_t a = h.link(3, 3);
  EXPECT_EQ(a, 3u);
  EXPECT_EQ(h.link(3, 3), a);
  EXPECT_EQ(h.link(0, 3), 0u);
  EXPECT_NE(h.link(2, 3), a);
}

TEST(NeatInnovationHistory, SameSplitSameNeuronUnlessTheGenomeHasIt) {
  Genome g = seed_genome(2, 1, kSigmoid);
  InnovationHistory h(g);
  const auto s1 = h.split(0, 3, g);
  const auto s2 = h.split(0, 3, g);  // another genome making the same mutation
  EXPECT_EQ(s1.neuron, s2.neuron);
  EXPECT_EQ(s1.in_link, s2.in_link);
  EXPECT_EQ(s1.out_link, s2.out_link);
  EXPECT_EQ(h.link(0, s1.neuron), s1.in_link);
  EXPECT_EQ(h.link(s1.neuron, 3), s1.out_link);
  g.neurons.push_back({s1.neuron, v1::NeatNeuronGene::HIDDEN, kSigmoid});
  const auto s3 = h.split(0, 3, g);  // this genome split (0, 3) before
  EXPECT_NE(s3.neuron, s1.neuron);
  EXPECT_EQ(h.split_count(), 2u);
}

TEST(NeatInnovationHistory, ForgottenLinksAndSplitsGetNewNumbers) {
  // NEAT 1.2.1 (innovations_forever: false): the list lives one generation.
  const Genome g = seed_genome(2, 1, kSigmoid);
  InnovationHistory h(g);
  const std::uint32_t loop = h.link(3, 3);
  const auto split = h.split(0, 3, g);
  h.forget();
  EXPECT_EQ(h.link_count(), 0u);
  EXPECT_EQ(h.split_count(), 0u);
  const std::uint32_t again = h.link(3, 3);
  EXPECT_NE(again, loop);
  EXPECT_EQ(again, split.out_link + 1);  // the counters go on
  EXPECT_EQ(h.link(3, 3), again);        // and match again within the generation
  const auto split_again = h.split(0, 3, g);
  EXPECT_EQ(split_again.neuron, split.neuron + 1);
  EXPECT_EQ(h.split(0, 3, g).neuron, split_again.neuron);
}

TEST(NeatInnovationHistory, ProtoRoundTripIsExact) {
  Genome g = seed_genome(3, 2, kSigmoid);
  InnovationHistory h(g);
  h.split(0, 4, g);
  h.split(1, 5, g);
  h.link(5, 4);
  const auto m = h.to_proto();
  const InnovationHistory back = InnovationHistory::from_proto(m);
  EXPECT_EQ(back.to_proto().SerializeAsString(), m.SerializeAsString());
  auto bad = m;
  bad.mutable_links(0)->set_innovation(bad.next_innovation());
  EXPECT_THROW(InnovationHistory::from_proto(bad), Error);
}

TEST(NeatMutation, AddNeuronSplitsALink) {
  const Settings s = multineat_settings();
  Genome g = seed_genome(2, 1, kSigmoid);
  g.links[0].weight = 0.75;  // 0 -> 3
  g.links[1].weight = -0.5;  // 1 -> 3
  InnovationHistory h(g);
  Rng rng(3);
  ASSERT_TRUE(add_neuron(g, h, s, rng));
  EXPECT_EQ(validate(g), "");
  ASSERT_EQ(g.hidden_count(), 1u);
  const std::uint32_t n = g.neurons.back().id;
  ASSERT_EQ(g.links.size(), 4u);  // one split, two added
  const LinkGene& in = g.links[2];
  const LinkGene& out = g.links[3];
  EXPECT_EQ(in.to, n);
  EXPECT_EQ(out.from, n);
  EXPECT_EQ(in.weight, 1.0);
  EXPECT_EQ(out.weight, in.from == 0 ? 0.75 : -0.5);
  EXPECT_NE(in.from, g.bias_id());  // never splits a link from the bias
}

TEST(NeatMutation, AddNeuronNeedsASplittableLink) {
  const Settings s = multineat_settings();
  Genome g = seed_genome(0, 1, kSigmoid);  // only bias -> output
  InnovationHistory h(g);
  Rng rng(1);
  const Genome before = g;
  EXPECT_FALSE(add_neuron(g, h, s, rng));
  EXPECT_EQ(g, before);
}

TEST(NeatMutation, ForwardLinksNeverCloseACycle) {
  const Settings s = multineat_settings(0.0);
  Genome g = seed_genome(3, 2, kSigmoid);
  InnovationHistory h(g);
  Rng rng(11);
  for (int i = 0; i < 300; ++i) {
    if (rng.chance(0.3)) {
      add_neuron(g, h, s, rng);
    } else {
      add_link(g, h, s, rng);
    }
    ASSERT_EQ(validate(g), "") << "after mutation " << i;
    ASSERT_TRUE(forward_links_acyclic(g)) << "after mutation " << i;
  }
  for (const LinkGene& l : g.links)
    EXPECT_FALSE(l.recurrent);
  EXPECT_GT(g.links.size(), 50u);
}

TEST(NeatMutation, RecurrentLinksCloseCyclesOrLeaveOutputs) {
  v1::NeatConfig c;
  c.set_recurrent_prob(1.0);
  c.set_recurrent_loop_prob(0.0);
  c.mutable_multineat();
  const Settings s = resolve(c);
  Genome g = seed_genome(2, 2, kSigmoid);
  InnovationHistory h(g);
  Rng rng(5);
  for (int i = 0; i < 6; ++i)
    add_neuron(g, h, s, rng);
  const std::size_t before = g.links.size();
  int added = 0;
  for (int i = 0; i < 40; ++i)
    added += add_link(g, h, s, rng) ? 1 : 0;
  EXPECT_GT(added, 5);
  EXPECT_EQ(validate(g), "");
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    const LinkGene& l = g.links[k];
    if (!l.recurrent)
      continue;
    EXPECT_NE(l.from, l.to);
    // From an output, or the target reaches the source by forward links.
    Genome without = g;
    without.links.erase(without.links.begin() + static_cast<std::ptrdiff_t>(k));
    without.links.push_back({999999, l.from, l.to, 0.0, false});
    const bool from_output = l.from > g.inputs && l.from < g.fixed_count();
    EXPECT_TRUE(from_output || !forward_links_acyclic(without)) << l.from << " -> " << l.to;
  }
  EXPECT_GT(g.links.size(), before);
}

TEST(NeatMutation, SelfLoopsWithLoopProbability) {
  v1::NeatConfig c;
  c.set_recurrent_prob(1.0);
  c.set_recurrent_loop_prob(1.0);
  c.mutable_multineat();
  const Settings s = resolve(c);
  Genome g = seed_genome(2, 3, kSigmoid);
  InnovationHistory h(g);
  Rng rng(2);
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(add_link(g, h, s, rng));
  EXPECT_FALSE(add_link(g, h, s, rng));  // every output has its loop
  int loops = 0;
  for (const LinkGene& l : g.links)
    loops += (l.from == l.to && l.recurrent) ? 1 : 0;
  EXPECT_EQ(loops, 3);
}

// The double pole's start genome: every input and the bias already feed the
// one output, so the only link a recurrent add-link can make is the output's
// self-loop. Drawn once per mutation (MultiNEAT), a recurrent add-link at
// loop probability 0.5 makes it half the time; drawn at each of 20 tries
// (NEAT 1.2.1's mutate_add_link, loop_each_try), nearly always.
TEST(NeatMutation, LoopEachTryMakesTheOnlyPossibleSelfLoopNearlyAlways) {
  const auto self_loops_made = [](bool each_try) {
    v1::NeatConfig c;
    c.set_recurrent_prob(1.0);
    c.set_recurrent_loop_prob(0.5);
    c.set_link_tries(20);
    c.set_loop_each_try(each_try);
    c.mutable_stanley();
    const Settings s = resolve(c);
    const Genome start = seed_genome(3, 1, kSigmoid);
    InnovationHistory h(start);
    Rng rng(11);
    int made = 0;
    for (int i = 0; i < 1000; ++i) {
      Genome g = start;
      if (add_link(g, h, s, rng)) {
        EXPECT_EQ(g.links.back().from, g.links.back().to);
        EXPECT_TRUE(g.links.back().recurrent);
        EXPECT_EQ(validate(g), "");
        ++made;
      }
    }
    return made;
  };
  const int once = self_loops_made(false);
  EXPECT_GT(once, 430);
  EXPECT_LT(once, 570);
  EXPECT_GE(self_loops_made(true), 995);
}

TEST(NeatMutation, RemoveLinkLeavesNoDeadEnds) {
  const Settings s = multineat_settings();
  Genome g = seed_genome(2, 1, kSigmoid);
  InnovationHistory h(g);
  Rng rng(9);
  for (int i = 0; i < 10; ++i)
    add_neuron(g, h, s, rng);
  for (int i = 0; i < 10; ++i)
    add_link(g, h, s, rng);
  int removed = 0;
  while (remove_link(g, s, rng)) {
    ++removed;
    ASSERT_EQ(validate(g), "");
  }
  EXPECT_GT(removed, 3);
  EXPECT_GE(g.links.size(), 1u);
}

TEST(NeatMutation, WeightsStayClamped) {
  v1::NeatConfig c;
  c.set_max_weight(2.0);
  c.mutable_multineat()->set_weight_mutation_max_power(10.0);
  c.mutable_multineat()->set_weight_replacement_max_power(10.0);
  const Settings m = resolve(c);
  c.mutable_stanley()->set_weight_mut_power(10.0);
  const Settings st = resolve(c);
  Genome g = seed_genome(10, 3, kSigmoid);
  Rng rng(4);
  for (int i = 0; i < 200; ++i) {
    mutate_weights_multineat(g, m, rng);
    mutate_weights_stanley(g, st, rng);
    for (const LinkGene& l : g.links) {
      ASSERT_LE(std::fabs(l.weight), 2.0);
      ASSERT_TRUE(std::isfinite(l.weight));
    }
  }
}

TEST(NeatMutation, MultineatWeightRateChangesThatShareOfLinks) {
  v1::NeatConfig c;
  auto* m = c.mutable_multineat();
  m->set_weight_mutation_rate(0.25);
  m->set_mutate_weights_severe_prob(0.0);
  const Settings s = resolve(c);
  Genome g = seed_genome(99, 10, kSigmoid);  // 1000 links
  const Genome before = g;
  Rng rng(8);
  mutate_weights_multineat(g, s, rng);
  std::size_t changed = 0;
  for (std::size_t k = 0; k < g.links.size(); ++k)
    changed += g.links[k].weight != before.links[k].weight ? 1 : 0;
  // 250 expected; sd about 14.
  EXPECT_NEAR(static_cast<double>(changed), 250.0, 70.0);
}

// Random mutation sequences under both vocabularies: valid genomes, no
// duplicate innovations, numbers consistent with the history.
TEST(NeatMutation, ManyMutationsKeepGenomesValid) {
  for (const Settings& s : {multineat_settings(), stanley_settings()}) {
    Genome g = seed_genome(4, 2, kSigmoid);
    InnovationHistory h(g);
    Rng rng(21);
    std::set<Mutation> seen;
    for (int i = 0; i < 2000; ++i) {
      seen.insert(mutate(g, h, s, rng));
      if (i % 50 == 0) {
        ASSERT_EQ(validate(g), "") << "after " << i;
        ASSERT_TRUE(forward_links_acyclic(g));
      }
    }
    ASSERT_EQ(validate(g), "");
    std::set<std::uint32_t> innovations;
    for (const LinkGene& l : g.links)
      EXPECT_TRUE(innovations.insert(l.innovation).second);
    expect_numbers_match_history(g, h);
    EXPECT_TRUE(seen.count(Mutation::kAddNeuron) && seen.count(Mutation::kAddLink) &&
                seen.count(Mutation::kWeights));
    // It decodes in both modes.
    Network ff(g, {v1::NeatNetworkConfig::FEED_FORWARD, 1.0});
    Network sync(g, {v1::NeatNetworkConfig::SYNCHRONOUS, 1.0});
    EXPECT_EQ(ff.link_count(),
              static_cast<std::size_t>(std::count_if(g.links.begin(), g.links.end(),
                                                     [](const LinkGene& l) { return l.enabled; })));
  }
}

TEST(NeatMutation, MultineatRouletteFollowsItsWeights) {
  v1::NeatConfig c;
  auto* m = c.mutable_multineat();
  m->set_add_neuron_prob(0.0);
  m->set_add_link_prob(0.0);
  m->set_remove_link_prob(0.0);
  m->set_mutate_weights_prob(1.0);
  const Settings s = resolve(c);
  Genome g = seed_genome(2, 1, kSigmoid);
  InnovationHistory h(g);
  Rng rng(1);
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(mutate(g, h, s, rng), Mutation::kWeights);
  m->set_mutate_weights_prob(0.0);
  m->set_add_neuron_prob(1.0);
  const Settings only_neurons = resolve(c);
  for (int i = 0; i < 20; ++i)
    EXPECT_EQ(mutate(g, h, only_neurons, rng), Mutation::kAddNeuron);
  EXPECT_EQ(g.hidden_count(), 20u);
}

// Seed 2 x 1 (links 0-2 -> 3) and a hidden neuron 4 on 0 -> 4 -> 3, so
// neuron 0 has two links out and every other source one.
Genome two_links_from_input_0() {
  Genome g = seed_genome(2, 1, kSigmoid);
  g.neurons.push_back({4, v1::NeatNeuronGene::HIDDEN, kSigmoid});
  g.links.push_back({3, 0, 4, 0.5});
  g.links.push_back({4, 4, 3, 0.5});
  return g;
}

TEST(NeatMutation, ToggleEnableDisablesOnlyALinkWhoseSourceKeepsAnother) {
  int disabled = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    Genome g = two_links_from_input_0();
    Rng rng(seed);
    const Genome before = g;
    const bool changed = toggle_enable(g, rng);
    EXPECT_EQ(changed, g != before);
    EXPECT_EQ(validate(g), "");
    for (const LinkGene& l : g.links) {
      if (l.enabled)
        continue;
      ++disabled;
      EXPECT_EQ(l.from, 0u) << "a link whose source had no other was disabled";
      EXPECT_EQ(std::count_if(g.links.begin(), g.links.end(),
                              [&](const LinkGene& o) { return o.enabled && o.from == l.from; }),
                1);
    }
    // A disabled link, drawn again, is enabled again.
    if (changed) {
      for (int i = 0; i < 64 && g != before; ++i)
        toggle_enable(g, rng);
      EXPECT_EQ(g, before);
    }
  }
  EXPECT_GT(disabled, 0);
}

TEST(NeatMutation, ReenableEnablesTheFirstDisabledLink) {
  Genome g = two_links_from_input_0();
  g.links[1].enabled = false;
  g.links[3].enabled = false;
  ASSERT_TRUE(reenable_link(g));
  EXPECT_TRUE(g.links[1].enabled);
  EXPECT_FALSE(g.links[3].enabled);
  ASSERT_TRUE(reenable_link(g));
  EXPECT_TRUE(g.links[3].enabled);
  EXPECT_FALSE(reenable_link(g));
}

// Stanley's non-structural mutations, in NEAT 1.2.1's order; a probability
// of 0 draws nothing, so older configs keep their random streams.
TEST(NeatMutation, StanleyToggleAndReenableDrawOnlyWhenOn) {
  v1::NeatConfig c;
  auto* st = c.mutable_stanley();
  st->set_mutate_add_node_prob(0.0);
  st->set_mutate_add_link_prob(0.0);
  st->set_mutate_link_weights_prob(0.0);
  const Genome start = two_links_from_input_0();
  {
    Genome g = start;
    InnovationHistory h(g);
    Rng rng(3);
    Rng three(3);
    for (int i = 0; i < 3; ++i)
      three.uniform();
    EXPECT_EQ(mutate(g, h, resolve(c), rng), Mutation::kNone);
    EXPECT_EQ(rng.state(), three.state());  // add node, add link, weights: 3 draws
    EXPECT_EQ(g, start);
  }
  st->set_mutate_gene_reenable_prob(1.0);
  Genome g = start;
  g.links[2].enabled = false;
  InnovationHistory h(g);
  Rng rng(3);
  EXPECT_EQ(mutate(g, h, resolve(c), rng), Mutation::kEnable);
  EXPECT_TRUE(g.links[2].enabled);
  st->set_mutate_gene_reenable_prob(0.0);
  st->set_mutate_toggle_enable_prob(1.0);
  int toggled = 0;
  for (int i = 0; i < 50; ++i)
    toggled += mutate(g, h, resolve(c), rng) == Mutation::kEnable;
  EXPECT_GT(toggled, 0);
  EXPECT_EQ(validate(g), "");
}

Genome random_genome(std::uint32_t inputs, std::uint32_t outputs, int mutations,
                     InnovationHistory& h, const Settings& s, Rng& rng) {
  Genome g = seed_genome(inputs, outputs, kSigmoid);
  for (LinkGene& l : g.links)
    l.weight = rng.uniform(-1.0, 1.0);
  for (int i = 0; i < mutations; ++i)
    mutate(g, h, s, rng);
  return g;
}

TEST(NeatCrossover, IdenticalParentsGiveTheParent) {
  const Settings s = multineat_settings();
  Rng rng(13);
  InnovationHistory h(seed_genome(3, 2, kSigmoid));
  const Genome parent = random_genome(3, 2, 200, h, s, rng);
  ASSERT_EQ(validate(parent), "");
  for (bool average : {false, true}) {
    for (bool take_all : {false, true}) {
      const Genome baby = crossover(parent, 2.0, parent, 2.0, {average, take_all}, rng);
      EXPECT_TRUE(baby.same_genes(parent)) << average << take_all;
    }
  }
}

// NEAT 1.2.1's two matings differ on a matching gene disabled in a parent:
// mate_multipoint copies the gene of the parent it takes, then disables it
// with 75%, so a gene disabled in both parents stays disabled and one
// disabled in one parent is disabled with 0.75 + 0.25 / 2; mate_multipoint_avg
// starts the averaged gene enabled, so either way it is enabled with 25%.
TEST(NeatCrossover, OneLinkPerNeuronPairWhenNumbersLiveOneGeneration) {
  // Two genomes grew the same self-loop in different generations, so under
  // different numbers; a baby taking the unmatched genes of both keeps one.
  const Genome seed = seed_genome(2, 1, kSigmoid);
  Genome mom = seed;
  Genome dad = seed;
  mom.links.push_back({10, 3, 3, 0.5, true, true});
  dad.links.push_back({20, 3, 3, -0.5, true, true});
  Rng rng(3);
  for (int r = 0; r < 50; ++r) {
    const Genome kept = crossover(mom, 1.0, dad, 1.0, {false, true, 0.0, false, true}, rng);
    ASSERT_EQ(kept.links.size(), seed.links.size() + 1);
    EXPECT_EQ(kept.links.back().innovation, 10u);  // the first of the pair
    const Genome both = crossover(mom, 1.0, dad, 1.0, {false, true, 0.0, false, false}, rng);
    EXPECT_EQ(both.links.size(), seed.links.size() + 2);
  }
}

TEST(NeatCrossover, StanleyKeepsAGeneDisabledInTheParentItComesFrom) {
  const Settings s = stanley_settings();
  Rng rng(29);
  const Genome seed = seed_genome(2, 1, kSigmoid);
  InnovationHistory h(seed);
  Genome split = seed;
  ASSERT_TRUE(add_neuron(split, h, s, rng));
  const auto off = std::find_if(split.links.begin(), split.links.end(),
                                [](const LinkGene& l) { return !l.enabled; });
  ASSERT_NE(off, split.links.end());
  const std::uint32_t innovation = off->innovation;
  Genome other = split;  // the same genes, the split link enabled
  for (LinkGene& l : other.links)
    l.enabled = true;
  const auto enabled_share = [&](const Genome& mom, const Genome& dad, bool average,
                                 bool keep_disabled) {
    const int rounds = 4000;
    int enabled = 0;
    for (int r = 0; r < rounds; ++r) {
      const Genome baby = crossover(mom, 1.0, dad, 1.0, {average, false, 0.75, keep_disabled}, rng);
      for (const LinkGene& l : baby.links)
        enabled += l.innovation == innovation && l.enabled ? 1 : 0;
    }
    return static_cast<double>(enabled) / rounds;
  };
  // Disabled in both parents.
  EXPECT_EQ(enabled_share(split, split, false, true), 0.0);
  EXPECT_NEAR(enabled_share(split, split, true, true), 0.25, 0.03);
  EXPECT_NEAR(enabled_share(split, split, false, false), 0.25, 0.03);  // MultiNEAT's reading
  // Disabled in one parent: the taken gene is the disabled one half the time.
  EXPECT_NEAR(enabled_share(split, other, false, true), 0.125, 0.03);
  EXPECT_NEAR(enabled_share(split, other, true, true), 0.25, 0.03);
}

TEST(NeatCrossover, UnmatchedGenesComeFromTheFitterParent) {
  const Settings s = multineat_settings(0.0);
  Rng rng(17);
  const Genome seed = seed_genome(3, 1, kSigmoid);
  InnovationHistory h(seed);
  Genome a = seed;
  Genome b = seed;
  for (int i = 0; i < 3; ++i) {
    add_neuron(a, h, s, rng);
    add_neuron(b, h, s, rng);
    add_link(a, h, s, rng);
  }
  for (LinkGene& l : a.links)
    l.weight = 1.0;
  for (LinkGene& l : b.links)
    l.weight = 3.0;
  ASSERT_EQ(validate(a), "");
  ASSERT_EQ(validate(b), "");
  for (int round = 0; round < 10; ++round) {
    const Genome baby = crossover(a, 1.0, b, 5.0, {false, false}, rng);  // b fitter
    ASSERT_EQ(baby.links.size(), b.links.size());
    for (std::size_t k = 0; k < baby.links.size(); ++k) {
      EXPECT_EQ(baby.links[k].innovation, b.links[k].innovation);
      EXPECT_TRUE(baby.links[k].weight == 1.0 || baby.links[k].weight == 3.0);
    }
    EXPECT_EQ(baby.neurons, b.neurons);
    EXPECT_EQ(validate(baby), "");
    const Genome avg = crossover(a, 1.0, b, 5.0, {true, false}, rng);
    for (const LinkGene& l : avg.links) {
      const bool matching = std::any_of(a.links.begin(), a.links.end(), [&](const LinkGene& x) {
        return x.innovation == l.innovation;
      });
      EXPECT_EQ(l.weight, matching ? 2.0 : 3.0);
    }
  }
  // Equal fitness: the smaller genome wins.
  const Genome smaller = a.links.size() < b.links.size() ? a : b;
  const Genome tie = crossover(a, 2.0, b, 2.0, {false, false}, rng);
  EXPECT_EQ(tie.links.size(), smaller.links.size());
  // Interspecies (MultiNEAT): the union, still valid.
  const Genome all = crossover(a, 1.0, b, 5.0, {false, true}, rng);
  EXPECT_EQ(validate(all), "");
  EXPECT_GE(all.links.size(), std::max(a.links.size(), b.links.size()));
  EXPECT_GE(all.hidden_count(), std::max(a.hidden_count(), b.hidden_count()));
}

TEST(NeatDistance, CountsExcessDisjointAndWeights) {
  // a: innovations 0 1 2 4 7, b: 0 1 3 4; matching 0 1 4; disjoint 2 3; excess 7.
  Genome a = seed_genome(1, 1, kSigmoid);
  Genome b = a;
  a.links = {{0, 0, 2, 1.0, false},
             {1, 1, 2, 2.0, false},
             {2, 0, 2, 0.0, false},
             {4, 0, 2, -1.0, false},
             {7, 0, 2, 0.0, false}};
  b.links = {
      {0, 0, 2, 1.5, false}, {1, 1, 2, 1.0, false}, {3, 0, 2, 0.0, false}, {4, 0, 2, 1.0, false}};
  const DistanceCoefficients c{2.0, 3.0, 0.5};
  const double mean_dw = (0.5 + 1.0 + 2.0) / 3.0;
  const double expected = 2.0 * 1 + 3.0 * 2 + 0.5 * mean_dw;
  EXPECT_DOUBLE_EQ(compatibility_distance(a, b, c), expected);
  EXPECT_DOUBLE_EQ(compatibility_distance(b, a, c), expected);
  EXPECT_TRUE(compatible(a, b, c, expected));
  EXPECT_FALSE(compatible(a, b, c, expected - 1e-9));
  EXPECT_EQ(compatibility_distance(a, a, c), 0.0);

  // MultiNEAT's NormalizeGenomeSize: E and D over the larger genome's 5 links.
  const DistanceCoefficients n{2.0, 3.0, 0.5, true};
  const double normalized = 2.0 * 1 / 5.0 + 3.0 * 2 / 5.0 + 0.5 * mean_dw;
  EXPECT_DOUBLE_EQ(compatibility_distance(a, b, n), normalized);
  EXPECT_DOUBLE_EQ(compatibility_distance(b, a, n), normalized);
  EXPECT_TRUE(compatible(a, b, n, normalized));
  EXPECT_FALSE(compatible(a, b, n, normalized - 1e-9));
}

TEST(NeatDistance, CompatibleAgreesWithTheDistance) {
  const Settings s = multineat_settings();
  Rng rng(23);
  InnovationHistory h(seed_genome(4, 2, kSigmoid));
  std::vector<Genome> genomes;
  for (int i = 0; i < 20; ++i)
    genomes.push_back(random_genome(4, 2, 30, h, s, rng));
  for (const bool normalize : {false, true}) {
    const DistanceCoefficients c{1.0, 1.0, 0.5, normalize};
    for (const Genome& a : genomes) {
      for (const Genome& b : genomes) {
        const double d = compatibility_distance(a, b, c);
        for (double t : {0.1, 0.5, 2.0, 5.0, 10.0})
          EXPECT_EQ(compatible(a, b, c, t), d <= t) << "normalize " << normalize;
      }
    }
  }
}

}  // namespace
}  // namespace sinew::neat
