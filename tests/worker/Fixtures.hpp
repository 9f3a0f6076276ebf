#pragma once

// Shared by the worker tests: scenarios from inline config, reproducible
// genomes, and exact comparison of results.

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "sinew/common/Config.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/v1/wire.pb.h"

namespace sinew::test {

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
