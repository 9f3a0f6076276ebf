#include "bench_support.hpp"

#include <algorithm>
#include <set>
#include <utility>

#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/common/robots/Robot.hpp"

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

v1::ScenarioConfig scenario_from_yaml(const std::string& yaml,
                                      const std::vector<std::string>& overrides) {
  std::vector<ConfigOverride> parsed;
  for (const auto& o : overrides)
    parsed.push_back(parse_override(o));
  return compile_scenario(parse_experiment(yaml, "bench", parsed).scenario());
}

v1::ScenarioConfig scenario_from_file(const std::string& file,
                                      const std::vector<std::string>& overrides) {
  std::vector<ConfigOverride> parsed;
  for (const auto& o : overrides)
    parsed.push_back(parse_override(o));
  return compile_scenario(load_experiment(file, parsed).scenario());
}

v1::RobotDescription nominal_robot(const v1::ScenarioConfig& compiled) {
  if (const RobotKind* kind = find_robot_kind(compiled.robot());
      kind != nullptr && kind->genome_shape != nullptr)
    return kind->genome_shape->nominal(compiled).robot;
  return compiled.robot().description();
}

v1::Genome random_network_genome(const v1::ScenarioConfig& compiled, int hidden, int links,
                                 double weight, std::uint64_t seed) {
  const NetworkShape shape = network_shape(compiled);
  v1::Genome genome = random_genome(compiled, seed);
  Rng rng(seed ^ 0x9e3779b97f4a7c15ULL);
  neat::Genome g = neat::seed_genome(static_cast<std::uint32_t>(shape.inputs),
                                     static_cast<std::uint32_t>(shape.outputs),
                                     v1::NeatNeuronGene::SIGMOID_STEEPENED);
  for (auto& l : g.links)
    l.weight = rng.uniform(-weight, weight);
  auto innovation = static_cast<std::uint32_t>(g.links.size());
  std::uint32_t next_id = g.fixed_count();
  for (int h = 0; h < hidden; ++h) {
    const auto at = static_cast<std::ptrdiff_t>(rng.below(g.links.size()));
    const neat::LinkGene split = g.links[static_cast<std::size_t>(at)];
    g.links.erase(g.links.begin() + at);
    const std::uint32_t id = next_id++;
    g.neurons.push_back({id, v1::NeatNeuronGene::HIDDEN, v1::NeatNeuronGene::SIGMOID_STEEPENED});
    g.links.push_back({innovation++, split.from, id, rng.uniform(-weight, weight)});
    g.links.push_back({innovation++, id, split.to, split.weight});
  }
  std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (const auto& l : g.links)
    pairs.emplace(l.from, l.to);
  for (int tries = 0; static_cast<int>(g.links.size()) < links && tries < 100 * links; ++tries) {
    const std::uint32_t from = g.neurons[rng.below(g.neurons.size())].id;
    const std::uint32_t to = g.neurons[rng.below(g.neurons.size())].id;
    if (to <= g.bias_id() || !pairs.emplace(from, to).second)
      continue;
    g.links.push_back({innovation++, from, to, rng.uniform(-weight, weight), true});
  }
  if (const std::string why = neat::validate(g); !why.empty())
    throw Error("random_network_genome: " + why);
  *genome.mutable_neat() = neat::to_proto(g);
  return genome;
}

}  // namespace sinew::bench
