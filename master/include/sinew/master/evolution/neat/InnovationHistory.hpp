#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "sinew/common/neat/Genome.hpp"
#include "sinew/v1/neat.pb.h"

namespace sinew::neat {

// Every structural innovation of a run, kept for the whole run (MultiNEAT's
// InnovationsForever) and checkpointed: the link (from, to) has one
// innovation number in every genome and every generation, and splitting the
// link (from, to) gives the same neuron and link numbers, so the same
// mutation made twice, in one generation or in two, lines up in crossover
// and in the compatibility distance. Lookups are hash-map look-ups (not
// MultiNEAT's linear scan); nothing iterates the maps except saving, which
// sorts, so behaviour never depends on hash order.
class InnovationHistory {
 public:
  struct Split {
    std::uint32_t neuron = 0;
    std::uint32_t in_link = 0;   // innovation of (from, neuron)
    std::uint32_t out_link = 0;  // innovation of (neuron, to)
  };

  InnovationHistory() = default;
  // The history of a run whose genomes descend from `seed`: its links are
  // the first innovations, new neurons are numbered after its neurons.
  explicit InnovationHistory(const Genome& seed);

  // The innovation of the link (from, to), new if it never existed.
  std::uint32_t link(std::uint32_t from, std::uint32_t to);
  // The split of the link (from, to) into (from, n) and (n, to): the oldest
  // recorded split whose neuron `genome` does not have yet (a genome that
  // split (from, to) before, and grew the link again, needs another), else
  // a new neuron with two new links.
  Split split(std::uint32_t from, std::uint32_t to, const Genome& genome);

  // NEAT 1.2.1's list, emptied after each generation: forgets every link
  // and split recorded, keeping the counters, so what is made again gets
  // new numbers.
  void forget();

  std::uint32_t next_neuron() const { return next_neuron_; }
  std::uint32_t next_innovation() const { return next_innovation_; }
  std::size_t link_count() const { return links_.size(); }
  std::size_t split_count() const;

  // Exact; entries sorted by (from, to), so equal histories give equal
  // bytes. from_proto throws sinew::Error on duplicate or inconsistent
  // entries.
  v1::NeatInnovationHistory to_proto() const;
  static InnovationHistory from_proto(const v1::NeatInnovationHistory& message);

 private:
  static std::uint64_t key(std::uint32_t from, std::uint32_t to) {
    return (static_cast<std::uint64_t>(from) << 32) | to;
  }

  std::unordered_map<std::uint64_t, std::uint32_t> links_;
  std::unordered_map<std::uint64_t, std::vector<Split>> splits_;  // in creation order
  std::uint32_t next_neuron_ = 0;
  std::uint32_t next_innovation_ = 0;
};

}  // namespace sinew::neat
