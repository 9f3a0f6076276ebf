#include "bench_support.hpp"

#include "sinew/common/Random.hpp"
#include "sinew/common/Scenario.hpp"

namespace sinew::bench {

v1::ScenarioConfig chapter6_scenario(const std::vector<std::string>& overrides) {
  std::vector<ConfigOverride> parsed;
  for (const auto& o : overrides)
    parsed.push_back(parse_override(o));
  return compile_scenario(parse_experiment("", "chapter6", parsed).scenario());
}

v1::Genome random_genome(const v1::ScenarioConfig& compiled, std::uint64_t seed,
                         bool random_theta) {
  Rng rng(seed);
  v1::Genome genome;
  genome.set_id(seed);
  for (const GeneSpec& g : gene_layout(compiled).genes) {
    genome.add_genes(g.has_initial && !random_theta ? g.initial : rng.uniform(g.lo, g.hi));
  }
  return genome;
}

}  // namespace sinew::bench
