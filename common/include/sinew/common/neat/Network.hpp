#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sinew/common/neat/Genome.hpp"
#include "sinew/v1/neat.pb.h"

namespace sinew::neat {

// e^x, within 1 ulp of the exact value, computed here (a table of 64
// powers of 2 and a degree-5 polynomial) so that it gives the same bits on
// every machine, unlike libm's, which may take an FMA path on some CPUs;
// and about twice as fast. +inf above 709, 0 below -708 (where e^x is
// subnormal), NaN for NaN.
double exp(double x);

// f(x) of one neuron (v1::NeatNeuronGene::Activation documents each); the
// sigmoids and the Gaussian use neat::exp, tanh and sine libm's.
double transfer(Activation activation, double x);

// The network a NEAT genome decodes to, in flat arrays: the incoming links
// of each computed neuron are one contiguous row of (source slot, weight),
// rows in evaluation order (CSR). Activation allocates nothing.
//
// Disabled links are left out. Each activation first writes the inputs and the bias into the neuron
// values, then snapshots every value as "previous", then computes each
// output and hidden neuron, in evaluation order, as f(sum of w * source),
// where a link reads its source's current value or its previous one:
//   - synchronous mode: every link reads the previous value (inputs and the
//     bias are already the current ones), so one activation is one step of
//     the whole network and a signal crosses one link per activation;
//   - feed-forward mode: neurons are computed in a topological order of the
//     links not flagged recurrent (depth first from each output and hidden
//     neuron in neuron order, each neuron after the sources of its links in
//     link order); such a link reads its source's current value, a
//     recurrent link or a self-loop the previous one. Should the unflagged
//     links hold a cycle (the engine never makes one, but a genome from
//     elsewhere may), the link by which the depth-first walk closes it reads
//     the previous value too.
// Neurons are computed level by level (all at once in synchronous mode; by
// depth over the current-value links in feed-forward mode, which computes
// the same values as any other topological order): each level's sums
// first, then its transfer functions, so independent neurons overlap.
// Sums over a row use four partial sums (links k, k+4, ... in each), added
// as (s0 + s1) + (s2 + s3): the same bits on every machine.
//
// A network is a value; copy it to run several at once. Not thread-safe.
class Network {
 public:
  using Mode = v1::NeatNetworkConfig::Mode;
  struct Options {
    Mode mode = v1::NeatNetworkConfig::SYNCHRONOUS;
    double bias = 1.0;  // the bias neuron's value
  };

  Network() = default;
  // Throws sinew::Error naming the problem if validate(genome) fails.
  explicit Network(const Genome& genome, Options options);
  Network(const Genome& genome) : Network(genome, Options{}) {}

  std::size_t input_count() const { return inputs_; }
  std::size_t output_count() const { return outputs_; }
  std::size_t neuron_count() const { return neurons_; }
  std::size_t link_count() const { return links_; }  // enabled links
  Mode mode() const { return options_.mode; }

  // Every neuron's value (current and previous) back to 0, the state a new
  // network starts in.
  void reset();
  // One activation with inputs[0 .. input_count()). The caller guarantees
  // the size; nothing is checked here.
  void activate(const double* inputs);
  void activate(std::span<const double> inputs) { activate(inputs.data()); }

  // The outputs of the last activation (0 before the first).
  std::span<const double> outputs() const { return {values_.data() + inputs_ + 1, outputs_}; }
  // Every neuron's current value, in the genome's neuron order.
  std::span<const double> values() const { return {values_.data(), neurons_}; }

 private:
  Options options_;
  std::size_t inputs_ = 0;
  std::size_t outputs_ = 0;
  std::size_t neurons_ = 0;
  // A run of rows of one level with one transfer function.
  struct Group {
    std::uint32_t begin = 0;  // rows [begin, end) of order_
    std::uint32_t end = 0;
    Activation function = v1::NeatNeuronGene::SIGMOID_STEEPENED;
  };

  std::vector<std::uint32_t> order_;        // computed neurons, evaluation order
  std::vector<Group> groups_;               // order_ cut into runs
  std::vector<std::uint32_t> level_begin_;  // levels as offsets into groups_, plus the end
  std::vector<double> sums_;                // per row: the weighted sum of this activation
  std::size_t links_ = 0;                   // enabled links
  std::vector<std::uint32_t> row_begin_;    // order_.size() + 1 offsets, multiples of 4
  std::vector<std::uint32_t> source_;       // slot in values_: i current, neurons_ + i previous
  std::vector<double> weight_;              // per slot; padding 0 from the zero slot
  std::vector<double> values_;  // current values, previous ones, then one 0 (2 neurons_ + 1)
};

}  // namespace sinew::neat
