#include "sinew/common/neat/Genome.hpp"

#include <algorithm>
#include <cmath>

#include "sinew/common/Error.hpp"

namespace sinew::neat {

std::ptrdiff_t Genome::neuron_index(std::uint32_t neuron_id) const {
  if (neuron_id < fixed_count() && neuron_id < neurons.size()) {
    return neurons[neuron_id].id == neuron_id ? static_cast<std::ptrdiff_t>(neuron_id) : -1;
  }
  const auto it =
      std::lower_bound(neurons.begin(), neurons.end(), neuron_id,
                       [](const NeuronGene& n, std::uint32_t value) { return n.id < value; });
  if (it == neurons.end() || it->id != neuron_id)
    return -1;
  return it - neurons.begin();
}

void Genome::link_positions(std::vector<std::uint32_t>& from,
                            std::vector<std::uint32_t>& to) const {
  // Hidden neuron ids map to indices through a table kept per thread and
  // cleared after use, so no call pays for more than its own neurons.
  thread_local std::vector<std::uint32_t> index_of;
  const std::uint32_t fixed = fixed_count();
  const std::uint32_t top = neurons.empty() ? 0 : neurons.back().id + 1;
  if (index_of.size() < top)
    index_of.resize(top, 0);
  for (std::size_t i = fixed; i < neurons.size(); ++i)
    index_of[neurons[i].id] = static_cast<std::uint32_t>(i);
  from.resize(links.size());
  to.resize(links.size());
  for (std::size_t k = 0; k < links.size(); ++k) {
    from[k] = links[k].from < fixed ? links[k].from : index_of[links[k].from];
    to[k] = links[k].to < fixed ? links[k].to : index_of[links[k].to];
  }
  for (std::size_t i = fixed; i < neurons.size(); ++i)
    index_of[neurons[i].id] = 0;
}

Genome seed_genome(std::uint32_t inputs, std::uint32_t outputs, Activation output_activation) {
  Genome g;
  g.inputs = inputs;
  g.outputs = outputs;
  g.neurons.reserve(inputs + 1 + outputs);
  for (std::uint32_t i = 0; i < inputs; ++i)
    g.neurons.push_back({i, v1::NeatNeuronGene::INPUT, v1::NeatNeuronGene::LINEAR});
  g.neurons.push_back({inputs, v1::NeatNeuronGene::BIAS, v1::NeatNeuronGene::LINEAR});
  for (std::uint32_t o = 0; o < outputs; ++o)
    g.neurons.push_back({inputs + 1 + o, v1::NeatNeuronGene::OUTPUT, output_activation});
  g.links.reserve(static_cast<std::size_t>(inputs + 1) * outputs);
  std::uint32_t innovation = 0;
  for (std::uint32_t o = 0; o < outputs; ++o) {
    for (std::uint32_t i = 0; i <= inputs; ++i)
      g.links.push_back({innovation++, i, inputs + 1 + o, 0.0, false});
  }
  return g;
}

std::string validate(const Genome& g) {
  if (g.outputs < 1)
    return "no outputs";
  const std::uint32_t fixed = g.fixed_count();
  if (g.neurons.size() < fixed) {
    return "has " + std::to_string(g.neurons.size()) + " neurons, fewer than its " +
           std::to_string(fixed) + " inputs, bias and outputs";
  }
  for (std::size_t i = 0; i < g.neurons.size(); ++i) {
    const NeuronGene& n = g.neurons[i];
    if (i > 0 && n.id <= g.neurons[i - 1].id)
      return "neuron ids not strictly increasing at neuron " + std::to_string(n.id);
    NeuronType want = v1::NeatNeuronGene::HIDDEN;
    if (i < g.inputs) {
      want = v1::NeatNeuronGene::INPUT;
    } else if (i == g.inputs) {
      want = v1::NeatNeuronGene::BIAS;
    } else if (i < fixed) {
      want = v1::NeatNeuronGene::OUTPUT;
    }
    if (i < fixed && n.id != i)
      return "neuron " + std::to_string(i) + " has id " + std::to_string(n.id);
    if (n.type != want) {
      return "neuron " + std::to_string(n.id) + " is " + v1::NeatNeuronGene::Type_Name(n.type) +
             ", expected " + v1::NeatNeuronGene::Type_Name(want);
    }
    if (!v1::NeatNeuronGene::Activation_IsValid(n.activation))
      return "neuron " + std::to_string(n.id) + " has an unknown activation";
  }
  std::vector<std::uint32_t> in_degree(g.neurons.size(), 0);
  std::vector<std::uint32_t> out_degree(g.neurons.size(), 0);
  // No allocation per link: a genome is validated once per evaluation.
  std::vector<std::uint64_t> pairs(g.links.size());
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    const LinkGene& l = g.links[k];
    const auto which = [&l] { return "link " + std::to_string(l.innovation); };
    if (k > 0 && l.innovation <= g.links[k - 1].innovation)
      return "link innovations not strictly increasing at " + which();
    const std::ptrdiff_t from = g.neuron_index(l.from);
    const std::ptrdiff_t to = g.neuron_index(l.to);
    if (from < 0)
      return which() + " comes from missing neuron " + std::to_string(l.from);
    if (to < 0)
      return which() + " goes to missing neuron " + std::to_string(l.to);
    if (static_cast<std::size_t>(to) <= g.inputs)
      return which() + " ends on input or bias " + std::to_string(l.to);
    if (!std::isfinite(l.weight))
      return which() + " has a non-finite weight";
    pairs[k] = (static_cast<std::uint64_t>(l.from) << 32) | l.to;
    if (l.from != l.to) {
      ++out_degree[static_cast<std::size_t>(from)];
      ++in_degree[static_cast<std::size_t>(to)];
    }
  }
  std::sort(pairs.begin(), pairs.end());
  if (std::adjacent_find(pairs.begin(), pairs.end()) != pairs.end()) {
    // The first link (in gene order) whose pair an earlier link has.
    for (std::size_t k = 1; k < g.links.size(); ++k) {
      const LinkGene& l = g.links[k];
      for (std::size_t j = 0; j < k; ++j) {
        if (g.links[j].from == l.from && g.links[j].to == l.to) {
          return "link " + std::to_string(l.innovation) + " duplicates the link " +
                 std::to_string(l.from) + " -> " + std::to_string(l.to);
        }
      }
    }
  }
  for (std::size_t i = fixed; i < g.neurons.size(); ++i) {
    if (in_degree[i] == 0 || out_degree[i] == 0) {
      return "hidden neuron " + std::to_string(g.neurons[i].id) + " is a dead end (" +
             (in_degree[i] == 0 ? "no links in" : "no links out") + ")";
    }
  }
  return "";
}

v1::NeatGenome to_proto(const Genome& g) {
  v1::NeatGenome m;
  m.set_id(g.id);
  m.set_inputs(g.inputs);
  m.set_outputs(g.outputs);
  m.mutable_neurons()->Reserve(static_cast<int>(g.neurons.size()));
  for (const NeuronGene& n : g.neurons) {
    auto* out = m.add_neurons();
    out->set_id(n.id);
    out->set_type(n.type);
    out->set_activation(n.activation);
  }
  m.mutable_links()->Reserve(static_cast<int>(g.links.size()));
  for (const LinkGene& l : g.links) {
    auto* out = m.add_links();
    out->set_innovation(l.innovation);
    out->set_from(l.from);
    out->set_to(l.to);
    out->set_weight(l.weight);
    if (l.recurrent)
      out->set_recurrent(true);
    if (!l.enabled)
      out->set_enabled(false);
  }
  return m;
}

Genome from_proto(const v1::NeatGenome& m) {
  Genome g;
  g.id = m.id();
  g.inputs = m.inputs();
  g.outputs = m.outputs();
  g.neurons.reserve(static_cast<std::size_t>(m.neurons_size()));
  for (const auto& n : m.neurons())
    g.neurons.push_back({n.id(), n.type(), n.activation()});
  g.links.reserve(static_cast<std::size_t>(m.links_size()));
  for (const auto& l : m.links())
    g.links.push_back({l.innovation(), l.from(), l.to(), l.weight(), l.recurrent(), l.enabled()});
  const std::string problem = validate(g);
  if (!problem.empty())
    throw Error("invalid NEAT genome " + std::to_string(g.id) + ": " + problem);
  return g;
}

}  // namespace sinew::neat
