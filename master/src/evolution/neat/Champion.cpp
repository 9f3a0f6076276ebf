#include "sinew/master/evolution/neat/Champion.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "sinew/common/Error.hpp"

namespace sinew::neat {
namespace {

double counted(double f) {  // as the epoch counts fitness
  return std::isfinite(f) && f > 0.0 ? f : 1e-10;
}

}  // namespace

std::uint32_t champion_to_test(Population& population, std::span<const double> fitness) {
  if (fitness.size() != population.genomes.size() || population.species.empty()) {
    throw Error("champion_to_test: " + std::to_string(fitness.size()) + " fitness values for " +
                std::to_string(population.genomes.size()) + " genomes in " +
                std::to_string(population.species.size()) + " species");
  }
  const std::size_t n = population.species.size();
  std::vector<std::uint32_t> champion(n);
  std::vector<double> best(n);
  for (std::size_t s = 0; s < n; ++s) {
    Species& species = population.species[s];
    champion[s] = species.members.front();
    for (std::uint32_t m : species.members) {
      if (m >= fitness.size())
        throw Error("champion_to_test: species " + std::to_string(species.id) + " has member " +
                    std::to_string(m) + " of " + std::to_string(fitness.size()));
      if (counted(fitness[m]) > counted(fitness[champion[s]]))
        champion[s] = m;
    }
    best[s] = counted(fitness[champion[s]]);
    if (best[s] > species.best_fitness)
      species.checked = false;
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return best[a] > best[b]; });
  const auto unchecked = std::find_if(
      order.begin(), order.end(), [&](std::size_t s) { return !population.species[s].checked; });
  const std::size_t chosen = unchecked == order.end() ? order.front() : *unchecked;
  population.species[chosen].checked = true;
  return champion[chosen];
}

}  // namespace sinew::neat
