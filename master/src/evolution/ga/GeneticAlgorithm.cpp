#include "sinew/master/evolution/ga/GeneticAlgorithm.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <utility>

#include "sinew/common/Error.hpp"

namespace sinew::ga {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The rules the config loader checks too, for configs built in code.
void check_config(const v1::GaConfig& c) {
  auto fail = [](const std::string& key, const std::string& what) {
    throw ConfigError("ga." + key + ": " + what);
  };
  if (c.population() < 1)
    fail("population", "must be at least 1");
  if (c.tournament_size() < 1)
    fail("tournament_size", "must be at least 1");
  if (c.elitism() < 0)
    fail("elitism", "must not be negative");
  if (c.elitism() >= c.population()) {
    fail("elitism",
         number(c.elitism()) + " must be below ga.population (" + number(c.population()) + ")");
  }
  auto in_unit = [&](const std::string& key, double v) {
    if (!(v >= 0.0 && v <= 1.0))
      fail(key, number(v) + " must be within [0, 1]");
  };
  in_unit("crossover_rate", c.crossover_rate());
  in_unit("mutation_rate", c.mutation_rate());
  if (!(c.mutation_sigma() >= 0.0) || !std::isfinite(c.mutation_sigma())) {
    fail("mutation_sigma", number(c.mutation_sigma()) + " must be finite and >= 0");
  }
  if (!(c.mutation_sigma_floor() >= 0.0) || !std::isfinite(c.mutation_sigma_floor())) {
    fail("mutation_sigma_floor", number(c.mutation_sigma_floor()) + " must be finite and >= 0");
  }
}

void check_layout(const GeneLayout& layout) {
  const std::size_t n = layout.genes.size();
  if (n == 0)
    throw ConfigError("gene layout: no genes");
  if (layout.block_size < 1 || n % static_cast<std::size_t>(layout.block_size) != 0) {
    throw ConfigError("gene layout: block_size " + std::to_string(layout.block_size) +
                      " does not divide the " + std::to_string(n) + " genes");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const GeneSpec& g = layout.genes[i];
    const std::string where = "gene layout: gene " + std::to_string(i) + ": ";
    if (!std::isfinite(g.lo) || !std::isfinite(g.hi) || g.lo > g.hi) {
      throw ConfigError(where + "bounds [" + number(g.lo) + ", " + number(g.hi) +
                        "] are not finite and ordered");
    }
    if (g.circular && !(g.lo < g.hi))
      throw ConfigError(where + "circular with an empty range");
    if (g.has_initial) {
      const bool inside = g.initial >= g.lo && (g.circular ? g.initial < g.hi : g.initial <= g.hi);
      if (!inside)
        throw ConfigError(where + "initial value " + number(g.initial) + " out of bounds");
    }
  }
}

// NaN loses to every number; among numbers, higher wins.
bool better(double x, double y) {
  return !std::isnan(x) && (std::isnan(y) || x > y);
}

double clamp_gene(double v, const GeneSpec& g) {
  if (std::isnan(v))
    return g.lo;
  return std::clamp(v, g.lo, g.hi);
}

double wrap_gene(double v, const GeneSpec& g) {
  if (v >= g.lo && v < g.hi)
    return v;
  const double span = g.hi - g.lo;
  double r = std::fmod(v - g.lo, span);  // exact; NaN if v - lo is not finite
  if (r < 0.0)
    r += span;
  const double w = g.lo + r;
  // NaN and results that rounded onto hi (r just below span) land on lo.
  return (w >= g.lo && w < g.hi) ? w : g.lo;
}

void check_size(const Genes& genes, std::size_t expected, const char* what) {
  if (genes.size() != expected) {
    throw Error(std::string("GeneticAlgorithm: ") + what + " has " + std::to_string(genes.size()) +
                " genes, the layout " + std::to_string(expected));
  }
}

}  // namespace

GeneticAlgorithm::GeneticAlgorithm(v1::GaConfig config, GeneLayout layout)
    : config_(std::move(config)), layout_(std::move(layout)) {
  check_config(config_);
  check_layout(layout_);
}

std::vector<Genes> GeneticAlgorithm::initial_population(Rng& rng) const {
  const auto count = static_cast<std::size_t>(config_.population());
  std::vector<Genes> population;
  population.reserve(count);
  for (std::size_t p = 0; p < count; ++p) {
    Genes genes;
    for (int attempt = 0;; ++attempt) {
      genes.clear();
      genes.reserve(layout_.genes.size());
      for (const GeneSpec& g : layout_.genes) {
        genes.push_back(g.has_initial ? g.initial : rng.uniform(g.lo, g.hi));
      }
      const GeneConstraint* broken = broken_constraint(layout_, genes);
      if (broken == nullptr)
        break;
      if (attempt + 1 == kMaxInitialDraws) {
        throw ConfigError("gene layout: no genome drawn within the bounds satisfies \"" +
                          broken->what + "\" in " + std::to_string(kMaxInitialDraws) +
                          " draws; widen the bound");
      }
    }
    population.push_back(std::move(genes));
  }
  return population;
}

bool GeneticAlgorithm::feasible(const Genes& genes) const {
  return broken_constraint(layout_, genes) == nullptr;
}

std::vector<Genes> GeneticAlgorithm::next_generation(std::span<const Genes> population,
                                                     std::span<const double> fitness,
                                                     Rng& rng) const {
  if (population.empty() || population.size() != fitness.size()) {
    throw Error("GeneticAlgorithm: " + std::to_string(population.size()) + " genomes and " +
                std::to_string(fitness.size()) + " fitness values");
  }
  for (std::size_t i = 0; i < population.size(); ++i) {
    check_size(population[i], layout_.genes.size(), "a genome");
    if (const GeneConstraint* broken = broken_constraint(layout_, population[i])) {
      throw Error("GeneticAlgorithm: genome " + std::to_string(i) +
                  " of the population breaks the constraint " + broken->what);
    }
  }

  const auto count = static_cast<std::size_t>(config_.population());
  std::vector<Genes> next;
  next.reserve(count);

  // Select: the elites, best first, ties to the lower index.
  const std::size_t elites =
      std::min({static_cast<std::size_t>(config_.elitism()), population.size(), count});
  if (elites > 0) {
    std::vector<std::size_t> order(population.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(elites),
                      order.end(), [&](std::size_t i, std::size_t j) {
                        if (better(fitness[i], fitness[j]))
                          return true;
                        if (better(fitness[j], fitness[i]))
                          return false;
                        return i < j;
                      });
    for (std::size_t e = 0; e < elites; ++e)
      next.push_back(population[order[e]]);
  }

  // Reproduce: the rest, one child at a time in the documented draw order.
  // Under ring selection the child at position p draws its parents from
  // p's neighbours in this generation.
  // A child that breaks a constraint between genes is bred again from
  // fresh draws (docs/ga.md, "Constraints"); after kMaxBreedAttempts it is
  // its last first parent, unchanged (feasible, as the population is).
  while (next.size() < count) {
    const std::size_t position = next.size() % population.size();
    Genes child;
    for (int attempt = 0;; ++attempt) {
      const Genes& a = population[tournament_at(fitness, position, rng)];
      if (rng.chance(config_.crossover_rate())) {
        const Genes& b = population[tournament_at(fitness, position, rng)];
        child = crossover(a, b, rng);
      } else {
        child = a;
      }
      mutate(child, rng);
      if (feasible(child))
        break;
      if (attempt + 1 == kMaxBreedAttempts) {
        child = a;
        break;
      }
    }
    next.push_back(std::move(child));
  }
  return next;
}

std::size_t GeneticAlgorithm::tournament(std::span<const double> fitness, Rng& rng) const {
  if (fitness.empty())
    throw Error("GeneticAlgorithm: tournament over no individuals");
  const std::uint64_t n = fitness.size();
  auto best = static_cast<std::size_t>(rng.below(n));
  for (int t = 1; t < config_.tournament_size(); ++t) {
    const auto c = static_cast<std::size_t>(rng.below(n));
    if (better(fitness[c], fitness[best]))
      best = c;
  }
  return best;
}

bool GeneticAlgorithm::ring_covers(std::size_t n) const {
  return config_.selection() == v1::GaConfig::PANMICTIC ||
         2 * static_cast<std::uint64_t>(config_.ring_radius()) + 1 >= n;
}

std::size_t GeneticAlgorithm::tournament_at(std::span<const double> fitness, std::size_t position,
                                            Rng& rng) const {
  const std::size_t n = fitness.size();
  if (ring_covers(n))
    return tournament(fitness, rng);
  const auto r = static_cast<std::uint64_t>(config_.ring_radius());
  // n + position - r, then + u: never negative, reduced mod n.
  auto draw = [&] {
    return static_cast<std::size_t>((n + position - r + rng.below(2 * r + 1)) % n);
  };
  std::size_t best = draw();
  for (int t = 1; t < config_.tournament_size(); ++t) {
    const std::size_t c = draw();
    if (better(fitness[c], fitness[best]))
      best = c;
  }
  return best;
}

Genes GeneticAlgorithm::crossover(const Genes& a, const Genes& b, Rng& rng) const {
  const std::size_t n = layout_.genes.size();
  check_size(a, n, "parent a");
  check_size(b, n, "parent b");
  if (config_.crossover() == v1::GaConfig::SINGLE_POINT) {
    if (n < 2)
      return a;
    const auto cut = static_cast<std::ptrdiff_t>(1 + rng.below(n - 1));
    Genes child(a.begin(), a.begin() + cut);
    child.insert(child.end(), b.begin() + cut, b.end());
    return child;
  }
  const auto block = static_cast<std::size_t>(layout_.block_size);
  Genes child;
  child.reserve(n);
  for (std::size_t start = 0; start < n; start += block) {
    const Genes& from = rng.chance(0.5) ? a : b;
    const auto first = from.begin() + static_cast<std::ptrdiff_t>(start);
    child.insert(child.end(), first, first + static_cast<std::ptrdiff_t>(block));
  }
  return child;
}

std::size_t GeneticAlgorithm::mutate(Genes& genes, Rng& rng) const {
  check_size(genes, layout_.genes.size(), "the genome");
  const double rate = config_.mutation_rate();
  const double sigma = config_.mutation_sigma();
  const double floor = config_.mutation_sigma_floor();
  std::size_t steps = 0;
  // Relative to the value as the dissertation has it; the floor keeps genes
  // at or near zero from freezing.
  auto step = [&](std::size_t i) {
    const GeneSpec& g = layout_.genes[i];
    const double v = genes[i];
    const double sd = std::max(sigma * std::abs(v), floor * (g.hi - g.lo));
    genes[i] = rng.normal(v, sd);
    ++steps;
  };
  if (config_.mutation_scope() == v1::GaConfig::PER_GENOME) {
    if (rng.chance(rate))
      step(static_cast<std::size_t>(rng.below(genes.size())));
  } else {
    for (std::size_t i = 0; i < genes.size(); ++i) {
      if (rng.chance(rate))
        step(i);
    }
  }
  repair(genes);
  return steps;
}

void GeneticAlgorithm::repair(Genes& genes) const {
  check_size(genes, layout_.genes.size(), "the genome");
  for (std::size_t i = 0; i < genes.size(); ++i) {
    const GeneSpec& g = layout_.genes[i];
    genes[i] = g.circular ? wrap_gene(genes[i], g) : clamp_gene(genes[i], g);
  }
}

}  // namespace sinew::ga
