#pragma once

// Shared by the worker tests: scenarios from inline config, reproducible
// genomes, and exact comparison of results.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "sinew/common/Config.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/v1/wire.pb.h"

namespace sinew::test {

// The sanitizer build runs evaluations 30 to 80 times slower: its random
// surveys evaluate their first few genomes, for memory errors; the release
// suite runs them whole.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitizerBuild = true;
#else
inline constexpr bool kSanitizerBuild = false;
#endif

// An experiment config's scenario, compiled for the worker (generators run).
inline v1::ScenarioConfig scenario_from_yaml(const std::string& yaml,
                                             const std::vector<std::string>& overrides = {}) {
  std::vector<ConfigOverride> parsed;
  for (const auto& o : overrides)
    parsed.push_back(parse_override(o));
  return compile_scenario(parse_experiment(yaml, "test.yaml", parsed).scenario());
}

// The default experiment: the chapter 6 quadruped with the DMM controller.
inline v1::ScenarioConfig chapter6(const std::vector<std::string>& overrides = {}) {
  return scenario_from_yaml("", overrides);
}

// Genes drawn from Rng(seed) over the scenario's layout, as a first
// generation is: uniform within bounds, or the initial value if any.
inline v1::Genome random_genome(const v1::ScenarioConfig& compiled, std::uint64_t seed) {
  Rng rng(seed);
  v1::Genome g;
  for (const GeneSpec& s : gene_layout(compiled).genes) {
    g.add_genes(s.has_initial ? s.initial : rng.uniform(s.lo, s.hi));
  }
  return g;
}

// A NEAT genome of the scenario's network shape: the seed genome (every
// input and the bias linked to every output) with weights uniform in
// +-max_weight, then `hidden` neurons each splitting a random link, then
// `extra_links` more links between random neurons (recurrent ones
// included), all from Rng(seed). Valid per neat::validate.
inline neat::Genome random_network(std::uint32_t inputs, std::uint32_t outputs, int hidden,
                                   int extra_links, double max_weight, std::uint64_t seed) {
  Rng rng(seed);
  neat::Genome g = neat::seed_genome(inputs, outputs, v1::NeatNeuronGene::SIGMOID_STEEPENED);
  for (auto& l : g.links)
    l.weight = rng.uniform(-max_weight, max_weight);
  std::uint32_t innovation = static_cast<std::uint32_t>(g.links.size());
  std::uint32_t next_id = g.fixed_count();
  for (int h = 0; h < hidden; ++h) {
    const auto at = static_cast<std::size_t>(rng.below(g.links.size()));
    const neat::LinkGene split = g.links[at];
    g.links.erase(g.links.begin() + static_cast<std::ptrdiff_t>(at));
    const std::uint32_t id = next_id++;
    g.neurons.push_back({id, v1::NeatNeuronGene::HIDDEN, v1::NeatNeuronGene::SIGMOID_STEEPENED});
    g.links.push_back({innovation++, split.from, id, rng.uniform(-max_weight, max_weight)});
    g.links.push_back({innovation++, id, split.to, split.weight});
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (const auto& l : g.links)
    pairs.emplace_back(l.from, l.to);
  for (int tries = 0, added = 0; added < extra_links && tries < 100 * extra_links + 100; ++tries) {
    const auto from = g.neurons[rng.below(g.neurons.size())].id;
    const auto to = g.neurons[rng.below(g.neurons.size())].id;
    if (to <= g.bias_id() ||
        std::find(pairs.begin(), pairs.end(), std::pair{from, to}) != pairs.end())
      continue;
    pairs.emplace_back(from, to);
    g.links.push_back({innovation++, from, to, rng.uniform(-max_weight, max_weight), true});
    ++added;
  }
  return g;
}

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Outcome, fitness and every metric, bit for bit.
inline bool identical(const v1::Result& a, const v1::Result& b) {
  if (a.outcome() != b.outcome() || !same_bits(a.fitness(), b.fitness()))
    return false;
  if (a.metrics_size() != b.metrics_size())
    return false;
  for (int i = 0; i < a.metrics_size(); ++i) {
    if (a.metrics(i).name() != b.metrics(i).name())
      return false;
    if (!same_bits(a.metrics(i).value(), b.metrics(i).value()))
      return false;
  }
  return true;
}

}  // namespace sinew::test
