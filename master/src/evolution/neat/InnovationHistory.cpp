#include "sinew/master/evolution/neat/InnovationHistory.hpp"

#include <algorithm>
#include <string>

#include "sinew/common/Error.hpp"

namespace sinew::neat {

InnovationHistory::InnovationHistory(const Genome& seed) {
  for (const NeuronGene& n : seed.neurons)
    next_neuron_ = std::max(next_neuron_, n.id + 1);
  for (const LinkGene& l : seed.links) {
    links_.emplace(key(l.from, l.to), l.innovation);
    next_innovation_ = std::max(next_innovation_, l.innovation + 1);
  }
}

std::uint32_t InnovationHistory::link(std::uint32_t from, std::uint32_t to) {
  const auto [it, added] = links_.try_emplace(key(from, to), next_innovation_);
  if (added)
    ++next_innovation_;
  return it->second;
}

InnovationHistory::Split InnovationHistory::split(std::uint32_t from, std::uint32_t to,
                                                  const Genome& genome) {
  std::vector<Split>& known = splits_[key(from, to)];
  for (const Split& s : known) {
    if (genome.neuron_index(s.neuron) < 0)
      return s;
  }
  Split s;
  s.neuron = next_neuron_++;
  s.in_link = link(from, s.neuron);
  s.out_link = link(s.neuron, to);
  known.push_back(s);
  return s;
}

void InnovationHistory::forget() {
  links_.clear();
  splits_.clear();
}

std::size_t InnovationHistory::split_count() const {
  std::size_t n = 0;
  for (const auto& [k, v] : splits_)
    n += v.size();
  return n;
}

v1::NeatInnovationHistory InnovationHistory::to_proto() const {
  v1::NeatInnovationHistory m;
  m.set_next_neuron(next_neuron_);
  m.set_next_innovation(next_innovation_);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> links(links_.begin(), links_.end());
  std::sort(links.begin(), links.end());
  m.mutable_links()->Reserve(static_cast<int>(links.size()));
  for (const auto& [k, innovation] : links) {
    auto* e = m.add_links();
    e->set_from(static_cast<std::uint32_t>(k >> 32));
    e->set_to(static_cast<std::uint32_t>(k));
    e->set_innovation(innovation);
  }
  std::vector<std::uint64_t> keys;
  keys.reserve(splits_.size());
  for (const auto& [k, v] : splits_) {
    if (!v.empty())
      keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end());
  for (std::uint64_t k : keys) {
    for (const Split& s : splits_.at(k)) {
      auto* e = m.add_splits();
      e->set_from(static_cast<std::uint32_t>(k >> 32));
      e->set_to(static_cast<std::uint32_t>(k));
      e->set_neuron(s.neuron);
      e->set_innovation(s.in_link);
      e->set_out_innovation(s.out_link);
    }
  }
  return m;
}

InnovationHistory InnovationHistory::from_proto(const v1::NeatInnovationHistory& m) {
  InnovationHistory h;
  h.next_neuron_ = m.next_neuron();
  h.next_innovation_ = m.next_innovation();
  for (const auto& e : m.links()) {
    if (e.innovation() >= h.next_innovation_) {
      throw Error("innovation history: link " + std::to_string(e.from()) + " -> " +
                  std::to_string(e.to()) + " has innovation " + std::to_string(e.innovation()) +
                  ", not below next_innovation " + std::to_string(h.next_innovation_));
    }
    if (!h.links_.emplace(key(e.from(), e.to()), e.innovation()).second) {
      throw Error("innovation history: link " + std::to_string(e.from()) + " -> " +
                  std::to_string(e.to()) + " recorded twice");
    }
  }
  for (const auto& e : m.splits()) {
    if (e.neuron() >= h.next_neuron_) {
      throw Error("innovation history: split neuron " + std::to_string(e.neuron()) +
                  " is not below next_neuron " + std::to_string(h.next_neuron_));
    }
    h.splits_[key(e.from(), e.to())].push_back({e.neuron(), e.innovation(), e.out_innovation()});
  }
  return h;
}

}  // namespace sinew::neat
