// A population to and from its checkpoint message (v1::NeatState), checked
// on the way in: every genome in exactly one species.

#include <string>
#include <utility>
#include <vector>

#include "sinew/common/Error.hpp"
#include "sinew/master/evolution/neat/Neat.hpp"

namespace sinew::neat {

v1::NeatState to_proto(const Population& p) {
  v1::NeatState m;
  m.set_generation(p.generation);
  m.mutable_population()->Reserve(static_cast<int>(p.genomes.size()));
  for (const Genome& g : p.genomes)
    *m.add_population() = to_proto(g);
  for (const Species& s : p.species) {
    auto* out = m.add_species();
    out->set_id(s.id);
    out->set_age(s.age);
    out->set_gens_no_improvement(s.gens_no_improvement);
    out->set_best_fitness(s.best_fitness);
    if (s.obliterated)
      out->set_obliterated(true);
    if (s.checked)
      out->set_checked(true);
    *out->mutable_representative() = to_proto(s.representative);
    out->mutable_members()->Add(s.members.begin(), s.members.end());
  }
  *m.mutable_innovations() = p.innovations.to_proto();
  m.set_compatibility_threshold(p.compatibility_threshold);
  m.set_best_fitness_ever(p.best_fitness_ever);
  m.set_gens_no_improvement(p.gens_no_improvement);
  m.set_next_genome_id(p.next_genome_id);
  m.set_next_species_id(p.next_species_id);
  m.set_best_species_id(p.best_species_id);
  return m;
}

Population from_proto(const v1::NeatState& m) {
  Population p;
  p.generation = m.generation();
  p.genomes.reserve(static_cast<std::size_t>(m.population_size()));
  for (const auto& g : m.population())
    p.genomes.push_back(from_proto(g));
  std::vector<int> seen(p.genomes.size(), 0);
  for (const auto& s : m.species()) {
    Species out;
    out.id = s.id();
    out.age = s.age();
    out.gens_no_improvement = s.gens_no_improvement();
    out.best_fitness = s.best_fitness();
    out.obliterated = s.obliterated();
    out.checked = s.checked();
    out.representative = from_proto(s.representative());
    out.members.assign(s.members().begin(), s.members().end());
    if (out.members.empty())
      throw Error("NEAT state: species " + std::to_string(out.id) + " has no members");
    for (std::uint32_t i : out.members) {
      if (i >= p.genomes.size()) {
        throw Error("NEAT state: species " + std::to_string(out.id) + " has member " +
                    std::to_string(i) + " of " + std::to_string(p.genomes.size()));
      }
      ++seen[i];
    }
    p.species.push_back(std::move(out));
  }
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (seen[i] != 1) {
      throw Error("NEAT state: genome " + std::to_string(i) + " is in " + std::to_string(seen[i]) +
                  " species");
    }
  }
  p.innovations = InnovationHistory::from_proto(m.innovations());
  p.compatibility_threshold = m.compatibility_threshold();
  p.best_fitness_ever = m.best_fitness_ever();
  p.gens_no_improvement = m.gens_no_improvement();
  p.next_genome_id = m.next_genome_id();
  p.next_species_id = m.next_species_id();
  p.best_species_id = m.best_species_id();
  return p;
}

}  // namespace sinew::neat
