#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sinew/v1/neat.pb.h"

namespace sinew::neat {

using NeuronType = v1::NeatNeuronGene::Type;
using Activation = v1::NeatNeuronGene::Activation;

struct NeuronGene {
  std::uint32_t id = 0;
  NeuronType type = v1::NeatNeuronGene::HIDDEN;
  Activation activation = v1::NeatNeuronGene::SIGMOID_STEEPENED;

  bool operator==(const NeuronGene&) const = default;
};

struct LinkGene {
  std::uint32_t innovation = 0;
  std::uint32_t from = 0;  // neuron id
  std::uint32_t to = 0;    // neuron id
  double weight = 0.0;
  bool recurrent = false;  // closed a cycle (or is a self-loop) when added
  bool enabled = true;     // false: kept for crossover and distance, not in the network

  bool operator==(const LinkGene&) const = default;
};

// A NEAT genome (v1::NeatGenome in memory). Neuron ids: inputs
// 0 .. inputs-1, the bias `inputs`, outputs inputs+1 .. inputs+outputs,
// hidden neurons above; `neurons` is sorted by id (so the first
// inputs+1+outputs entries are the fixed ones, at their id) and `links` by
// innovation. validate() states the full contract; the engine keeps it.
struct Genome {
  std::uint64_t id = 0;
  std::uint32_t inputs = 0;  // sensors, not counting the bias
  std::uint32_t outputs = 0;
  std::vector<NeuronGene> neurons;
  std::vector<LinkGene> links;

  std::uint32_t bias_id() const { return inputs; }
  std::uint32_t first_output_id() const { return inputs + 1; }
  // Neurons that are not hidden: the inputs, the bias and the outputs.
  std::uint32_t fixed_count() const { return inputs + 1 + outputs; }
  std::size_t hidden_count() const { return neurons.size() - fixed_count(); }

  // Index into `neurons` of the neuron with this id, or -1. O(log n).
  std::ptrdiff_t neuron_index(std::uint32_t neuron_id) const;
  // The neuron indices of every link's ends (links must join existing
  // neurons). O(links + neurons) with a per-thread id table.
  void link_positions(std::vector<std::uint32_t>& from, std::vector<std::uint32_t>& to) const;

  // Genes equal, id ignored.
  bool same_genes(const Genome& other) const {
    return inputs == other.inputs && outputs == other.outputs && neurons == other.neurons &&
           links == other.links;
  }
  bool operator==(const Genome&) const = default;
};

// The genome with `inputs` sensors, a bias and `outputs` outputs, and every
// input and the bias linked to every output, innovations 0, 1, ... in output
// order then input order (bias last), weights 0. Link innovations of the
// seed are the numbers every genome of a run starts from.
Genome seed_genome(std::uint32_t inputs, std::uint32_t outputs, Activation output_activation);

// Why `genome` breaks the contract, or "" if it keeps it:
//   - outputs >= 1; neurons sorted by strictly increasing id; the first
//     inputs + 1 + outputs are the inputs, the bias and the outputs at their
//     ids and types; every other neuron is HIDDEN;
//   - links sorted by strictly increasing innovation; each joins existing
//     neurons, ends on an output or hidden neuron, and no two join the same
//     (from, to); weights are finite;
//   - every hidden neuron has a link in from another neuron and a link out
//     to another neuron (no dead ends).
std::string validate(const Genome& genome);

// Exact conversions (doubles bit for bit). from_proto throws sinew::Error
// naming the problem if the genome is not valid().
v1::NeatGenome to_proto(const Genome& genome);
Genome from_proto(const v1::NeatGenome& message);

}  // namespace sinew::neat
