#include "sinew/master/evolution/neat/Neat.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "sinew/common/Error.hpp"
#include "sinew/master/evolution/neat/Crossover.hpp"
#include "sinew/master/evolution/neat/Distance.hpp"
#include "sinew/master/evolution/neat/Mutation.hpp"

namespace sinew::neat {
namespace {

constexpr double kFloorFitness = 1e-10;
constexpr double kMultineatStagnationPenalty = 1e-7;
constexpr double kStanleyDropoffPenalty = 0.01;
constexpr std::uint32_t kStanleyYoungAge = 10;
constexpr std::uint32_t kStanleyObliterateAge = 20;     // the youngest species obliteration picks
constexpr std::uint32_t kStanleyEliteMinOffspring = 6;  // champion kept if offspring > 5
constexpr double kStanleyDisableRate = 0.75;
constexpr double kStanleySuperChampWeightsProb = 0.8;  // else a super-champion baby adds a link

double usable(double f) {
  return std::isfinite(f) && f > 0.0 ? f : kFloorFitness;
}

DistanceCoefficients coefficients(const Settings& s) {
  return {s.excess_coeff, s.disjoint_coeff, s.weight_coeff,
          !s.stanley_rules() && s.multineat.normalize_genome_size()};
}

// Genome `index` joins the first species whose representative is within
// the threshold, or founds a new one; returns the species' position.
std::size_t speciate(std::vector<Species>& species, const Genome& genome, std::uint32_t index,
                     const DistanceCoefficients& c, double threshold,
                     std::uint32_t& next_species_id) {
  for (std::size_t i = 0; i < species.size(); ++i) {
    if (compatible(genome, species[i].representative, c, threshold)) {
      species[i].members.push_back(index);
      return i;
    }
  }
  Species founded;
  founded.id = next_species_id++;
  founded.representative = genome;
  founded.members.push_back(index);
  species.push_back(std::move(founded));
  return species.size() - 1;
}

// The parents of a species: its best floor(fraction x size + 1) members
// (at least one), best first.
std::size_t parent_count(const Species& s, double fraction) {
  const double n = static_cast<double>(s.members.size());
  const auto k = static_cast<std::size_t>(std::floor(fraction * n + 1.0));
  return std::clamp<std::size_t>(k, 1, s.members.size());
}

// Offspring per species in proportion to `share`, summing to `total` by
// largest remainders (ties to the earlier species).
std::vector<std::uint32_t> largest_remainder(const std::vector<double>& share,
                                             std::uint32_t total) {
  const double sum = std::accumulate(share.begin(), share.end(), 0.0);
  std::vector<std::uint32_t> counts(share.size(), 0);
  std::vector<std::pair<double, std::size_t>> remainder(share.size());
  std::uint64_t assigned = 0;
  for (std::size_t i = 0; i < share.size(); ++i) {
    const double expected = share[i] / sum * static_cast<double>(total);
    const double whole = std::floor(expected);
    counts[i] = static_cast<std::uint32_t>(whole);
    assigned += counts[i];
    remainder[i] = {expected - whole, i};
  }
  std::stable_sort(remainder.begin(), remainder.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t r = 0; assigned < total; r = (r + 1) % remainder.size()) {
    ++counts[remainder[r].second];
    ++assigned;
  }
  while (assigned > total) {  // only if rounding pushed a floor up
    --*std::max_element(counts.begin(), counts.end());
    --assigned;
  }
  return counts;
}

// One epoch's working state: the ranked, evaluated generation it breeds
// from. Stages are member functions, called in the order Neat::epoch lists.
class Epoch {
 public:
  Epoch(const Settings& s, Population& p, std::span<const double> fitness, Rng& rng,
        std::vector<Parents>* lineage)
      : s_(s), p_(p), rng_(rng), lineage_(lineage), coefficients_(coefficients(s)) {
    f_.reserve(fitness.size());
    for (double f : fitness)
      f_.push_back(usable(f));
  }

  // Members best first (ties to the lower index); species by their
  // leader's fitness (ties to the lower id).
  void rank() {
    for (Species& s : p_.species) {
      std::sort(s.members.begin(), s.members.end(), [this](std::uint32_t a, std::uint32_t b) {
        return f_[a] > f_[b] || (f_[a] == f_[b] && a < b);
      });
    }
    std::sort(p_.species.begin(), p_.species.end(), [this](const Species& a, const Species& b) {
      const double fa = f_[a.members.front()];
      const double fb = f_[b.members.front()];
      return fa > fb || (fa == fb && a.id < b.id);
    });
  }

  // Ages and improvement counters; the best species is the champion's.
  void update_species() {
    for (Species& s : p_.species) {
      ++s.age;
      ++s.gens_no_improvement;
      const double leader = f_[s.members.front()];
      if (leader > s.best_fitness) {
        s.best_fitness = leader;
        s.gens_no_improvement = 0;
      }
    }
    const double champion = f_[p_.species.front().members.front()];
    if (champion > p_.best_fitness_ever) {
      p_.best_fitness_ever = champion;
      p_.gens_no_improvement = 0;
    } else {
      ++p_.gens_no_improvement;
    }
    const std::uint32_t best = p_.species.front().id;
    if (!s_.stanley_rules() && p_.best_species_id != 0 && p_.best_species_id != best) {
      // MultiNEAT: a species that loses the lead starts its age again.
      for (Species& s : p_.species) {
        if (s.id == p_.best_species_id)
          s.age = 0;
      }
    }
    p_.best_species_id = best;
  }

  // NEAT 1.2.1, every obliterate_interval epochs: the worst species at
  // least 20 epochs old (the best if none is) is marked, and from then on
  // shares as a stagnant one does. Species are ranked best first.
  void obliterate() {
    const auto interval = static_cast<std::uint32_t>(s_.stanley.obliterate_interval());
    if (!s_.stanley_rules() || interval == 0 || (p_.generation + 1) % interval != 0)
      return;
    std::size_t i = p_.species.size() - 1;
    while (i > 0 && p_.species[i].age < kStanleyObliterateAge)
      --i;
    p_.species[i].obliterated = true;
  }

  // Explicit fitness sharing: each species' share is its members' mean
  // fitness times the vocabulary's age and stagnation multipliers.
  void share_fitness() {
    share_.assign(p_.species.size(), 0.0);
    for (std::size_t i = 0; i < p_.species.size(); ++i) {
      const Species& s = p_.species[i];
      double sum = 0.0;
      for (std::uint32_t m : s.members)
        sum += f_[m];
      share_[i] = multiplier(s, i == 0) * sum / static_cast<double>(s.members.size());
    }
  }

  void allocate_offspring() {
    const auto total = static_cast<std::uint32_t>(s_.shared.population());
    delta_coding_ = false;
    if (s_.stanley_rules() &&
        p_.gens_no_improvement >= static_cast<std::uint32_t>(s_.stanley.dropoff_age()) + 5) {
      // NEAT 1.2.1's delta coding: a population stagnant for dropoff_age + 5
      // generations breeds only its best two species, half each, every baby
      // from the species' champion (reproduce()).
      delta_coding_ = true;
      counts_.assign(p_.species.size(), 0);
      p_.gens_no_improvement = 0;
      if (p_.species.size() >= 2) {
        counts_[0] = total / 2;
        counts_[1] = total - total / 2;
        p_.species[1].gens_no_improvement = 0;
      } else {
        counts_[0] = total;
      }
      p_.species[0].gens_no_improvement = 0;
      return;
    }
    counts_ = largest_remainder(share_, total);
    if (counts_[0] == 0) {  // the champion's species always breeds
      --*std::max_element(counts_.begin(), counts_.end());
      counts_[0] = 1;
    }
  }

  void steer_threshold() {
    const auto& c = s_.shared;
    if (!c.dynamic_compatibility())
      return;
    const auto count = static_cast<std::int64_t>(p_.species.size());
    if (count > c.max_species()) {
      p_.compatibility_threshold += c.compatibility_modifier();
    } else if (count < c.min_species()) {
      p_.compatibility_threshold -= c.compatibility_modifier();
    }
    p_.compatibility_threshold =
        std::max(p_.compatibility_threshold, c.min_compatibility_threshold());
  }

  // Each species breeds its offspring: the leader first, unchanged (always
  // under MultiNEAT; under Stanley if it has more than 5 offspring or is the
  // champion's species), then babies. Every one, the leader's copy too, joins
  // the first species whose leader it is compatible with (the species of
  // this generation, best first, then those founded since), so species merge
  // as the threshold rises. With stanley.joined_babies_breed a baby that
  // joins a species yet to breed is one of that species' parents.
  void reproduce() {
    const std::size_t total = static_cast<std::size_t>(s_.shared.population());
    next_.reserve(total);
    next_species_ = p_.species;
    for (Species& s : next_species_) {
      s.representative = p_.genomes[s.members.front()];  // the leader, as MultiNEAT compares
      s.members.clear();
    }
    parents_.resize(p_.species.size());
    for (std::size_t i = 0; i < p_.species.size(); ++i)
      parents_[i] = parent_count(p_.species[i], s_.parent_fraction);
    const bool joined_breed = s_.stanley_rules() && s_.stanley.joined_babies_breed();
    joined_.assign(joined_breed ? p_.species.size() : 0, {});
    stand_in_.clear();

    for (std::size_t si = 0; si < p_.species.size(); ++si) {
      std::uint32_t count = counts_[si];
      if (count == 0)
        continue;
      const bool super_champion = delta_coding_ && si < 2;
      const bool elite =
          !s_.stanley_rules() || count >= kStanleyEliteMinOffspring || si == 0 || super_champion;
      for (bool leader = elite; count > 0; --count, leader = false) {
        const std::uint32_t leader_index = p_.species[si].members.front();
        last_ = {leader_index, leader_index, true};
        Genome baby = leader               ? p_.genomes[leader_index]
                      : super_champion     ? super_champion_baby(si)
                      : s_.stanley_rules() ? stanley_baby(si)
                                           : multineat_baby(si);
        baby.id = p_.next_genome_id++;
        if (lineage_ != nullptr)
          lineage_->push_back(last_);
        const auto index = static_cast<std::uint32_t>(next_.size());
        next_.push_back(std::move(baby));
        const std::size_t joined = speciate(next_species_, next_.back(), index, coefficients_,
                                            p_.compatibility_threshold, p_.next_species_id);
        if (joined_breed) {
          stand_in_.push_back(last_.mom);
          if (joined > si && joined < joined_.size())
            joined_[joined].push_back(index);
        }
      }
    }

    std::erase_if(next_species_, [](const Species& s) { return s.members.empty(); });
    for (Species& s : next_species_)
      s.representative = next_[s.members.front()];
    p_.genomes = std::move(next_);
    p_.species = std::move(next_species_);
    ++p_.generation;
  }

 private:
  double multiplier(const Species& s, bool best) const {
    double m = 1.0;
    if (s_.stanley_rules()) {
      if (s.age <= kStanleyYoungAge)
        m *= s_.stanley.age_significance();
      if (s.gens_no_improvement + 1 >= static_cast<std::uint32_t>(s_.stanley.dropoff_age()) ||
          s.obliterated) {
        m *= kStanleyDropoffPenalty;
      }
      return m;
    }
    const auto& mn = s_.multineat;
    if (s.age < static_cast<std::uint32_t>(mn.young_age_threshold()))
      m *= mn.young_age_fitness_boost();
    if (s.age > static_cast<std::uint32_t>(mn.old_age_threshold()))
      m *= mn.old_age_penalty();
    if (!best && s.gens_no_improvement > static_cast<std::uint32_t>(mn.species_stagnation()))
      m *= kMultineatStagnationPenalty;
    return m;
  }

  // MultiNEAT: a parent of species `si`, uniform among its parents (one
  // draw), or, with tournament_size T > 1, MultiNEAT 2024's
  // `Species::GetIndividual`: a species of one gives its member, of two
  // either by a coin; else T members are drawn uniformly from the whole
  // species (not only its parents), with replacement, and ranked best
  // first, and the one of rank i (from 0) is taken with weight T - i
  // (a roulette over T, T - 1, .., 1).
  std::uint32_t parent(std::size_t si) {
    const std::vector<std::uint32_t>& members = p_.species[si].members;
    const int t = s_.multineat.tournament_size();
    if (t <= 1)
      return members[rng_.below(parents_[si])];
    if (members.size() <= 2)
      return members[members.size() == 1 ? 0 : rng_.below(2)];
    drawn_.clear();
    for (int d = 0; d < t; ++d)
      drawn_.push_back(rng_.below(members.size()));
    std::sort(drawn_.begin(), drawn_.end());  // members are best first: rank order
    return members[drawn_[rank_roulette(drawn_.size())]];
  }

  // Rank i of n with weight n - i: one draw of an integer below
  // n (n + 1) / 2.
  std::size_t rank_roulette(std::size_t n) {
    std::size_t marble = rng_.below(n * (n + 1) / 2);
    std::size_t i = 0;
    for (; marble >= n - i; ++i)
      marble -= n - i;
    return i;
  }

  // A uniformly drawn species other than `si` (one draw); there must be one.
  std::size_t other_species(std::size_t si) {
    std::size_t o = rng_.below(p_.species.size() - 1);
    return o >= si ? o + 1 : o;
  }

  // A parent: a genome of the generation being bred, or (Stanley, with
  // joined_babies_breed) a baby of this epoch, unevaluated, so of fitness 0
  // as in NEAT 1.2.1; in the lineage a baby stands in by its first parent.
  struct Parent {
    std::uint32_t index = 0;
    bool baby = false;
    bool operator==(const Parent&) const = default;
  };
  const Genome& genome(Parent p) const { return p.baby ? next_[p.index] : p_.genomes[p.index]; }
  double fitness(Parent p) const { return p.baby ? 0.0 : f_[p.index]; }
  std::uint32_t lineage_index(Parent p) const { return p.baby ? stand_in_[p.index] : p.index; }

  // Stanley: uniform among the species' parents and the babies that joined
  // it before it bred (one draw).
  Parent stanley_parent(std::size_t si) {
    const std::size_t k = parents_[si];
    const std::size_t joined = joined_.empty() ? 0 : joined_[si].size();
    const std::size_t r = rng_.below(k + joined);
    if (r < k)
      return {p_.species[si].members[r], false};
    return {joined_[si][r - k], true};
  }

  Genome mate(std::uint32_t mom, std::uint32_t dad, bool take_all) {
    return mate(Parent{mom, false}, Parent{dad, false}, take_all);
  }

  Genome mate(Parent mom, Parent dad, bool take_all) {
    const bool average = !rng_.chance(s_.multipoint_prob);
    const double disable_rate = s_.stanley_rules() ? kStanleyDisableRate : 0.0;
    return crossover(genome(mom), fitness(mom), genome(dad), fitness(dad),
                     {average, take_all, disable_rate,
                      s_.stanley_rules() && s_.stanley.multipoint_keeps_disabled(),
                      !s_.shared.innovations_forever()},
                     rng_);
  }

  // MultiNEAT: mated with crossover_rate (never in a species of one; the
  // second parent is another parent of the species, or with
  // interspecies_mating_rate a parent of another species, taking all
  // genes), else a clone; a clone is always mutated, a mated baby with
  // overall_mutation_rate. A species whose parents are one genome clones it.
  Genome multineat_baby(std::size_t si) {
    const auto& mn = s_.multineat;
    const Species& s = p_.species[si];
    const std::size_t k = parents_[si];
    const std::uint32_t mom = parent(si);
    Genome baby;
    bool mated = false;
    if (s.members.size() > 1 && rng_.chance(mn.crossover_rate())) {
      if (p_.species.size() > 1 && rng_.chance(s_.shared.interspecies_mating_rate())) {
        const std::uint32_t dad = parent(other_species(si));
        baby = mate(mom, dad, true);
        last_ = {mom, dad, false};
        mated = true;
      } else if (k > 1 || mn.tournament_size() > 1) {  // a tournament draws from all members
        std::uint32_t dad = parent(si);
        for (int tries = 0; dad == mom && tries < 32; ++tries)
          dad = parent(si);
        if (dad != mom) {
          baby = mate(mom, dad, false);
          last_ = {mom, dad, false};
          mated = true;
        }
      }
    }
    if (!mated) {
      baby = p_.genomes[mom];
      last_ = {mom, mom, false};
    }
    if (!mated || rng_.chance(mn.overall_mutation_rate()))
      mutate(baby, p_.innovations, s_, rng_);
    return baby;
  }

  // Stanley (NEAT 1.2.1): a mutated clone with mutate_only_prob (always in
  // a species of one), else mated with a parent of the species (possibly
  // the same genome) or, with interspecies_mating_rate, the champion of
  // another species; a mated baby is not mutated with mate_only_prob unless
  // its parents are the same genome or at distance 0.
  Genome stanley_baby(std::size_t si) {
    const Species& s = p_.species[si];
    const Parent mom = stanley_parent(si);
    const bool alone = s.members.size() == 1 && (joined_.empty() || joined_[si].empty());
    if (alone || rng_.chance(s_.stanley.mutate_only_prob())) {
      Genome baby = genome(mom);
      last_ = {lineage_index(mom), lineage_index(mom), false};
      mutate(baby, p_.innovations, s_, rng_);
      return baby;
    }
    Parent dad;
    if (p_.species.size() > 1 && rng_.chance(s_.shared.interspecies_mating_rate())) {
      dad = {p_.species[other_species(si)].members.front(), false};
    } else {
      dad = stanley_parent(si);
    }
    Genome baby = mate(mom, dad, false);
    last_ = {lineage_index(mom), lineage_index(dad), false};
    const bool unmutated = rng_.chance(s_.stanley.mate_only_prob());
    if (!unmutated || mom == dad ||
        compatibility_distance(genome(mom), genome(dad), coefficients_) == 0.0) {
      mutate(baby, p_.innovations, s_, rng_);
    }
    return baby;
  }

  // NEAT 1.2.1's super-champion offspring, under delta coding: a copy of
  // the species' champion with its weights mutated, or with 20% (if links
  // may be added) a link added; the champion itself is the species' first
  // baby.
  Genome super_champion_baby(std::size_t si) {
    const std::uint32_t champion = p_.species[si].members.front();
    Genome baby = p_.genomes[champion];
    last_ = {champion, champion, false};
    if (rng_.chance(kStanleySuperChampWeightsProb) || s_.stanley.mutate_add_link_prob() == 0.0) {
      mutate_weights_stanley(baby, s_, rng_);
    } else {
      add_link(baby, p_.innovations, s_, rng_);
    }
    return baby;
  }

  const Settings& s_;
  Population& p_;
  Rng& rng_;
  std::vector<Parents>* lineage_;
  Parents last_;  // of the baby being made
  DistanceCoefficients coefficients_;
  std::vector<double> f_;              // usable fitness, per genome
  std::vector<double> share_;          // per species
  std::vector<std::uint32_t> counts_;  // offspring per species
  bool delta_coding_ = false;          // Stanley: only the best two species breed, from champions
  std::vector<std::size_t> parents_;   // parent count per species
  std::vector<std::size_t> drawn_;     // a tournament's draws
  std::vector<Genome> next_;           // the next generation
  std::vector<Species> next_species_;
  // Stanley, joined_babies_breed: per species of this generation, the babies
  // (in next_) that joined it before it bred; per baby, its first parent.
  std::vector<std::vector<std::uint32_t>> joined_;
  std::vector<std::uint32_t> stand_in_;
};

}  // namespace

std::vector<std::uint32_t> Population::species_of() const {
  std::vector<std::uint32_t> of(genomes.size(), 0);
  for (std::size_t s = 0; s < species.size(); ++s) {
    for (std::uint32_t m : species[s].members)
      of[m] = static_cast<std::uint32_t>(s);
  }
  return of;
}

Neat::Neat(const v1::NeatConfig& config, std::uint32_t inputs, std::uint32_t outputs)
    : settings_(resolve(config)), inputs_(inputs), outputs_(outputs) {
  if (outputs_ < 1)
    throw ConfigError("neat: the network needs at least one output");
}

Population Neat::initial_population(Rng& rng) const {
  Population p;
  p.compatibility_threshold = settings_.shared.compatibility_threshold();
  const Genome seed = seed_genome(inputs_, outputs_, settings_.shared.output_activation());
  p.innovations = InnovationHistory(seed);
  const double range = settings_.shared.initial_weight_range();
  const auto size = static_cast<std::uint32_t>(settings_.shared.population());
  p.genomes.reserve(size);
  for (std::uint32_t i = 0; i < size; ++i) {
    Genome g = seed;
    g.id = p.next_genome_id++;
    for (LinkGene& l : g.links)
      l.weight = rng.uniform(-range, range);
    p.genomes.push_back(std::move(g));
  }
  const DistanceCoefficients c = coefficients(settings_);
  for (std::uint32_t i = 0; i < size; ++i)
    speciate(p.species, p.genomes[i], i, c, p.compatibility_threshold, p.next_species_id);
  return p;
}

void Neat::epoch(Population& population, std::span<const double> fitness, Rng& rng,
                 std::vector<Parents>* lineage) const {
  if (fitness.size() != population.genomes.size() || fitness.empty()) {
    throw Error("NEAT epoch: " + std::to_string(fitness.size()) + " fitness values for " +
                std::to_string(population.genomes.size()) + " genomes");
  }
  if (lineage != nullptr)
    lineage->clear();
  if (!settings_.shared.innovations_forever())
    population.innovations.forget();  // NEAT 1.2.1 empties its list after each generation
  Epoch e(settings_, population, fitness, rng, lineage);
  e.rank();
  e.update_species();
  e.obliterate();
  e.share_fitness();
  e.allocate_offspring();
  e.steer_threshold();
  e.reproduce();
}

}  // namespace sinew::neat
