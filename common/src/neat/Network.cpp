#include "sinew/common/neat/Network.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "sinew/common/Error.hpp"

namespace sinew::neat {

double transfer(Activation activation, double x) {
  switch (activation) {
    case v1::NeatNeuronGene::SIGMOID_STEEPENED:
      return 1.0 / (1.0 + std::exp(-4.9 * x));
    case v1::NeatNeuronGene::SIGMOID:
      return 1.0 / (1.0 + std::exp(-x));
    case v1::NeatNeuronGene::SIGNED_SIGMOID:
      return 2.0 / (1.0 + std::exp(-4.9 * x)) - 1.0;
    case v1::NeatNeuronGene::TANH:
      return std::tanh(x);
    case v1::NeatNeuronGene::GAUSSIAN:
      return std::exp(-x * x);
    case v1::NeatNeuronGene::LINEAR:
      return x;
    case v1::NeatNeuronGene::STEP:
      return x > 0.0 ? 1.0 : 0.0;
    case v1::NeatNeuronGene::RELU:
      return x > 0.0 ? x : 0.0;
    case v1::NeatNeuronGene::SINE:
      return std::sin(x);
    case v1::NeatNeuronGene::ABS:
      return std::fabs(x);
  }
  return x;
}

namespace {

// Evaluation order of the computed neurons (positions inputs+1 .. n-1) for
// feed-forward mode: depth first from each computed neuron in neuron order,
// a neuron after the sources of its unflagged links (in link order). A
// source still on the depth-first path closes a cycle; it comes later, so
// its link reads the previous value.
std::vector<std::uint32_t> topological_order(const Genome& g,
                                             const std::vector<std::uint32_t>& from_pos,
                                             const std::vector<std::uint32_t>& to_pos) {
  const std::size_t n = g.neurons.size();
  const std::size_t first = g.inputs + 1;  // inputs and bias are never computed
  std::vector<std::uint32_t> begin(n + 1, 0);
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    if (g.links[k].enabled && !g.links[k].recurrent && from_pos[k] != to_pos[k] &&
        from_pos[k] >= first)
      ++begin[to_pos[k] + 1];
  }
  for (std::size_t i = 0; i < n; ++i)
    begin[i + 1] += begin[i];
  std::vector<std::uint32_t> sources(begin[n]);
  std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    if (g.links[k].enabled && !g.links[k].recurrent && from_pos[k] != to_pos[k] &&
        from_pos[k] >= first)
      sources[fill[to_pos[k]]++] = from_pos[k];
  }
  enum : std::uint8_t { kNew, kOnPath, kDone };
  std::vector<std::uint8_t> state(n, kNew);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> path;  // (neuron, next source index)
  std::vector<std::uint32_t> order;
  order.reserve(n - first);
  for (std::size_t root = first; root < n; ++root) {
    if (state[root] != kNew)
      continue;
    state[root] = kOnPath;
    path.emplace_back(static_cast<std::uint32_t>(root), begin[root]);
    while (!path.empty()) {
      const std::uint32_t v = path.back().first;
      const std::uint32_t k = path.back().second;
      if (k < begin[v + 1]) {
        ++path.back().second;
        const std::uint32_t u = sources[k];
        if (state[u] == kNew) {
          state[u] = kOnPath;
          path.emplace_back(u, begin[u]);
        }
      } else {
        state[v] = kDone;
        order.push_back(v);
        path.pop_back();
      }
    }
  }
  return order;
}

}  // namespace

Network::Network(const Genome& g, Options options) : options_(options) {
  const std::string problem = validate(g);
  if (!problem.empty())
    throw Error("cannot decode NEAT genome " + std::to_string(g.id) + ": " + problem);
  inputs_ = g.inputs;
  outputs_ = g.outputs;
  neurons_ = g.neurons.size();
  const std::size_t fixed = inputs_ + 1;

  std::vector<std::uint32_t> from_pos(g.links.size());
  std::vector<std::uint32_t> to_pos(g.links.size());
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    from_pos[k] = static_cast<std::uint32_t>(g.neuron_index(g.links[k].from));
    to_pos[k] = static_cast<std::uint32_t>(g.neuron_index(g.links[k].to));
  }

  if (options_.mode == v1::NeatNetworkConfig::FEED_FORWARD) {
    order_ = topological_order(g, from_pos, to_pos);
  } else {
    order_.reserve(neurons_ - fixed);
    for (std::size_t i = fixed; i < neurons_; ++i)
      order_.push_back(static_cast<std::uint32_t>(i));
  }
  std::vector<std::uint32_t> rank(neurons_, 0);  // inputs and bias rank 0, before everything
  for (std::size_t p = 0; p < order_.size(); ++p)
    rank[order_[p]] = static_cast<std::uint32_t>(p + 1);

  // Rows in evaluation order; links within a row in innovation order.
  std::vector<std::uint32_t> count(neurons_, 0);
  std::size_t enabled = 0;
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    if (g.links[k].enabled) {
      ++count[to_pos[k]];
      ++enabled;
    }
  }
  row_begin_.assign(order_.size() + 1, 0);
  std::vector<std::uint32_t> cursor(neurons_, 0);
  for (std::size_t p = 0; p < order_.size(); ++p) {
    row_begin_[p + 1] = row_begin_[p] + count[order_[p]];
    cursor[order_[p]] = row_begin_[p];
  }
  source_.assign(enabled, 0);
  weight_.assign(enabled, 0.0);
  const bool synchronous = options_.mode != v1::NeatNetworkConfig::FEED_FORWARD;
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    if (!g.links[k].enabled)
      continue;
    const std::uint32_t a = from_pos[k];
    const std::uint32_t b = to_pos[k];
    const bool current = !synchronous && !g.links[k].recurrent && rank[a] < rank[b];
    const std::uint32_t slot = cursor[b]++;
    source_[slot] = current ? a : static_cast<std::uint32_t>(neurons_) + a;
    weight_[slot] = g.links[k].weight;
  }
  function_.reserve(order_.size());
  for (std::uint32_t i : order_)
    function_.push_back(g.neurons[i].activation);
  values_.assign(2 * neurons_, 0.0);
}

void Network::reset() {
  std::fill(values_.begin(), values_.end(), 0.0);
}

void Network::activate(const double* inputs) {
  double* const current = values_.data();
  double* const previous = current + neurons_;
  if (inputs_ > 0)
    std::memcpy(current, inputs, inputs_ * sizeof(double));
  current[inputs_] = options_.bias;
  std::memcpy(previous, current, neurons_ * sizeof(double));
  const double* const values = current;
  const std::uint32_t* const source = source_.data();
  const double* const weight = weight_.data();
  const std::size_t rows = order_.size();
  for (std::size_t p = 0; p < rows; ++p) {
    std::uint32_t k = row_begin_[p];
    const std::uint32_t end = row_begin_[p + 1];
    double s0 = 0.0;
    double s1 = 0.0;
    double s2 = 0.0;
    double s3 = 0.0;
    for (; k + 4 <= end; k += 4) {
      s0 += weight[k] * values[source[k]];
      s1 += weight[k + 1] * values[source[k + 1]];
      s2 += weight[k + 2] * values[source[k + 2]];
      s3 += weight[k + 3] * values[source[k + 3]];
    }
    if (k < end)
      s0 += weight[k] * values[source[k]];
    if (k + 1 < end)
      s1 += weight[k + 1] * values[source[k + 1]];
    if (k + 2 < end)
      s2 += weight[k + 2] * values[source[k + 2]];
    current[order_[p]] = transfer(function_[p], (s0 + s1) + (s2 + s3));
  }
}

}  // namespace sinew::neat
