#include "sinew/master/evolution/neat/Crossover.hpp"

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace sinew::neat {
namespace {

// Drops every link that joins the same neurons as an earlier one.
void keep_first_link_per_pair(std::vector<LinkGene>& links) {
  std::vector<std::pair<std::uint64_t, std::size_t>> pairs;
  pairs.reserve(links.size());
  for (std::size_t k = 0; k < links.size(); ++k)
    pairs.emplace_back((static_cast<std::uint64_t>(links[k].from) << 32) | links[k].to, k);
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> repeated(links.size(), false);
  for (std::size_t k = 1; k < pairs.size(); ++k)
    repeated[pairs[k].second] = pairs[k].first == pairs[k - 1].first;
  std::size_t kept = 0;
  for (std::size_t k = 0; k < links.size(); ++k) {
    if (!repeated[k])
      links[kept++] = links[k];
  }
  links.resize(kept);
}

}  // namespace

Genome crossover(const Genome& mom, double mom_fitness, const Genome& dad, double dad_fitness,
                 const CrossoverOptions& options, Rng& rng) {
  bool mom_better = false;
  if (mom_fitness != dad_fitness) {
    mom_better = mom_fitness > dad_fitness;
  } else if (mom.links.size() != dad.links.size()) {
    mom_better = mom.links.size() < dad.links.size();
  } else {
    mom_better = rng.uniform() < 0.5;
  }
  const Genome& better = mom_better ? mom : dad;

  Genome baby;
  baby.inputs = better.inputs;
  baby.outputs = better.outputs;
  baby.links.reserve(options.take_all ? mom.links.size() + dad.links.size() : better.links.size());
  auto pm = mom.links.begin();
  auto pd = dad.links.begin();
  const auto em = mom.links.end();
  const auto ed = dad.links.end();
  while (pm != em || pd != ed) {
    if (pm != em && pd != ed && pm->innovation == pd->innovation) {
      LinkGene gene = *pm;
      if (options.average) {
        gene.weight = (pm->weight + pd->weight) / 2.0;
      } else if (rng.uniform() >= 0.5) {
        gene = *pd;
      }
      if (!pm->enabled || !pd->enabled) {
        const bool taken_enabled = options.average || !options.keep_disabled || gene.enabled;
        gene.enabled = !rng.chance(options.disable_rate) && taken_enabled;
      }
      baby.links.push_back(gene);
      ++pm;
      ++pd;
    } else if (pd == ed || (pm != em && pm->innovation < pd->innovation)) {
      if (mom_better || options.take_all)
        baby.links.push_back(*pm);
      ++pm;
    } else {
      if (!mom_better || options.take_all)
        baby.links.push_back(*pd);
      ++pd;
    }
  }

  if (options.one_link_per_pair)
    keep_first_link_per_pair(baby.links);

  if (!options.take_all) {
    baby.neurons = better.neurons;
  } else {
    const Genome& other = mom_better ? dad : mom;
    baby.neurons.reserve(better.neurons.size() + other.hidden_count());
    auto pb = better.neurons.begin();
    auto po = other.neurons.begin();
    while (pb != better.neurons.end() || po != other.neurons.end()) {
      if (po == other.neurons.end() || (pb != better.neurons.end() && pb->id <= po->id)) {
        if (po != other.neurons.end() && po->id == pb->id)
          ++po;
        baby.neurons.push_back(*pb++);
      } else {
        baby.neurons.push_back(*po++);
      }
    }
  }
  return baby;
}

}  // namespace sinew::neat
