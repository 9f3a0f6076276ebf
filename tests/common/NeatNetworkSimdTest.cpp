// Network's scalar, SSE2 and AVX2 kernels against a plain reference of the
// documented semantics (docs/neat.md, "Network"), bit for bit, on random
// genomes of many sizes and in both modes.

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <span>
#include <utility>
#include <vector>

#include "sinew/common/neat/Genome.hpp"
#include "sinew/common/neat/Network.hpp"

namespace sinew::neat {
namespace {

using Simd = Network::Simd;

constexpr Activation kFunctions[] = {
    v1::NeatNeuronGene::SIGMOID_STEEPENED,
    v1::NeatNeuronGene::SIGMOID,
    v1::NeatNeuronGene::SIGNED_SIGMOID,
    v1::NeatNeuronGene::TANH,
    v1::NeatNeuronGene::GAUSSIAN,
    v1::NeatNeuronGene::LINEAR,
    v1::NeatNeuronGene::STEP,
    v1::NeatNeuronGene::RELU,
    v1::NeatNeuronGene::SINE,
    v1::NeatNeuronGene::ABS,
};

struct Shape {
  std::uint32_t inputs = 22;
  std::uint32_t outputs = 16;
  std::uint32_t hidden = 0;
  std::size_t links = 0;          // at least the seed's and two per hidden neuron
  bool mixed_functions = false;   // else every neuron is SIGMOID_STEEPENED
  bool unflagged_cycles = false;  // some backward links not flagged recurrent
};

// A genome validate() accepts: the seed's links (some disabled), each hidden
// neuron fed from below and feeding above in a random order, then random
// links anywhere, flagged recurrent when they go backwards in that order
// (or, with unflagged_cycles, sometimes not). Weights mostly moderate, some
// large enough to push the sigmoids' exp out of range.
Genome random_genome(const Shape& s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto pick = [&](std::size_t n) {
    return static_cast<std::size_t>(rng() % static_cast<std::uint64_t>(n));
  };
  const auto weight = [&] {
    return unit(rng) < 0.05 ? (unit(rng) - 0.5) * 600.0 : (unit(rng) - 0.5) * 8.0;
  };
  const auto function = [&] {
    return s.mixed_functions ? kFunctions[pick(std::size(kFunctions))]
                             : v1::NeatNeuronGene::SIGMOID_STEEPENED;
  };
  Genome g = seed_genome(s.inputs, s.outputs, v1::NeatNeuronGene::SIGMOID_STEEPENED);
  for (std::size_t i = s.inputs + 1; i < g.neurons.size(); ++i)
    g.neurons[i].activation = function();
  const std::uint32_t fixed = g.fixed_count();
  for (std::uint32_t h = 0; h < s.hidden; ++h)
    g.neurons.push_back({fixed + h, v1::NeatNeuronGene::HIDDEN, function()});
  const std::size_t n = g.neurons.size();  // ids equal indices here

  // rank: inputs and bias 0, hidden 1 .. hidden in random order, outputs last.
  std::vector<std::uint32_t> hidden_order(s.hidden);
  std::iota(hidden_order.begin(), hidden_order.end(), fixed);
  std::shuffle(hidden_order.begin(), hidden_order.end(), rng);
  std::vector<std::uint32_t> rank(n, 0);
  for (std::uint32_t i = s.inputs + 1; i < fixed; ++i)
    rank[i] = s.hidden + 1;
  for (std::uint32_t k = 0; k < s.hidden; ++k)
    rank[hidden_order[k]] = k + 1;

  std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (LinkGene& l : g.links) {
    l.weight = weight();
    l.enabled = unit(rng) >= 0.1;
    pairs.insert({l.from, l.to});
  }
  const auto add = [&](std::uint32_t from, std::uint32_t to) {
    if (!pairs.insert({from, to}).second)
      return false;
    bool recurrent = rank[from] >= rank[to];
    if (recurrent && from != to && s.unflagged_cycles && unit(rng) < 0.3)
      recurrent = false;
    g.links.push_back({0, from, to, weight(), recurrent, unit(rng) >= 0.03});
    return true;
  };
  for (std::uint32_t k = 0; k < s.hidden; ++k) {
    const std::uint32_t h = hidden_order[k];
    // From an input, the bias or an earlier hidden neuron.
    while (true) {
      const std::size_t below = s.inputs + 1 + k;
      const std::size_t i = pick(below);
      const std::uint32_t from =
          i <= s.inputs ? static_cast<std::uint32_t>(i) : hidden_order[i - (s.inputs + 1)];
      if (add(from, h))
        break;
    }
    // To a later hidden neuron or an output.
    while (true) {
      const std::size_t above = (s.hidden - 1 - k) + s.outputs;
      const std::size_t i = pick(above);
      const std::uint32_t to = i < s.outputs ? static_cast<std::uint32_t>(s.inputs + 1 + i)
                                             : hidden_order[k + 1 + (i - s.outputs)];
      if (add(h, to))
        break;
    }
  }
  for (std::size_t tries = 0; g.links.size() < s.links && tries < 100 * s.links; ++tries) {
    const auto from = static_cast<std::uint32_t>(pick(n));
    const auto to = static_cast<std::uint32_t>(s.inputs + 1 + pick(n - s.inputs - 1));
    add(from, to);
  }
  for (std::size_t k = 0; k < g.links.size(); ++k)
    g.links[k].innovation = static_cast<std::uint32_t>(k);
  return g;
}

// The documented semantics, one neuron at a time: inputs and bias, then
// "previous" = every value; a computed neuron is f(sum), the sum over its
// enabled links in innovation order, link k into partial sum k mod 4,
// (s0 + s1) + (s2 + s3). Synchronous: every link reads the previous value.
// Feed-forward (genomes whose unflagged links hold no cycle): a recurrent
// link or self-loop reads the previous value, any other the current one,
// computed first.
class Reference {
 public:
  Reference(const Genome& g, Network::Mode mode, double bias)
      : g_(g), mode_(mode), bias_(bias), current_(g.neurons.size(), 0.0) {}

  void activate(const double* inputs) {
    for (std::size_t i = 0; i < g_.inputs; ++i)
      current_[i] = inputs[i];
    current_[g_.inputs] = bias_;
    previous_ = current_;
    done_.assign(current_.size(), false);
    for (std::uint32_t i = g_.inputs + 1; i < current_.size(); ++i)
      compute(i);
  }
  const std::vector<double>& values() const { return current_; }

 private:
  double compute(std::uint32_t i) {
    if (i <= g_.inputs || done_[i])
      return current_[i];
    double s[4] = {0.0, 0.0, 0.0, 0.0};
    std::size_t k = 0;
    for (const LinkGene& l : g_.links) {
      if (!l.enabled || l.to != i)
        continue;
      const bool previous =
          mode_ == v1::NeatNetworkConfig::SYNCHRONOUS || l.recurrent || l.from == l.to;
      const double x = previous ? previous_[l.from] : compute(l.from);
      s[k++ & 3] += l.weight * x;
    }
    current_[i] = transfer(g_.neurons[i].activation, (s[0] + s[1]) + (s[2] + s[3]));
    done_[i] = true;
    return current_[i];
  }

  const Genome& g_;
  Network::Mode mode_;
  double bias_;
  std::vector<double> current_;
  std::vector<double> previous_;
  std::vector<bool> done_;
};

std::vector<Simd> available() {
  std::vector<Simd> all{Simd::kScalar};
#if defined(__SSE2__)
  all.push_back(Simd::kSse2);
#endif
  if (Network::best_simd() == Simd::kAvx2)
    all.push_back(Simd::kAvx2);
  return all;
}

const char* name(Simd simd) {
  switch (simd) {
    case Simd::kScalar:
      return "scalar";
    case Simd::kSse2:
      return "sse2";
    case Simd::kAvx2:
      return "avx2";
  }
  return "?";
}

// Inputs mostly in [-2, 2]; with `extreme`, some huge, infinite or NaN.
std::vector<double> random_inputs(std::size_t n, std::mt19937_64& rng, bool extreme) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> in(n);
  for (double& x : in) {
    x = (unit(rng) - 0.5) * 4.0;
    if (extreme) {
      const double u = unit(rng);
      if (u < 0.05)
        x = std::numeric_limits<double>::quiet_NaN();
      else if (u < 0.1)
        x = std::numeric_limits<double>::infinity();
      else if (u < 0.2)
        x = (unit(rng) - 0.5) * 2e300;
    }
  }
  return in;
}

// The same bits, except that any NaN equals any NaN: the reference's NaNs
// come from transfer() and its own adds, where which of two NaN operands
// x86 returns depends on the operand order the compiler picked. Between
// the network's paths the bits must be equal NaNs included (identical()).
::testing::AssertionResult same_bits(std::span<const double> got, const std::vector<double>& want) {
  if (got.size() != want.size())
    return ::testing::AssertionFailure() << "size " << got.size() << " != " << want.size();
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (std::isnan(got[i]) && std::isnan(want[i]))
      continue;
    if (std::bit_cast<std::uint64_t>(got[i]) != std::bit_cast<std::uint64_t>(want[i]))
      return ::testing::AssertionFailure()
             << "neuron " << i << ": " << got[i] << " != " << want[i] << " (bits "
             << std::bit_cast<std::uint64_t>(got[i]) << " vs "
             << std::bit_cast<std::uint64_t>(want[i]) << ")";
  }
  return ::testing::AssertionSuccess();
}

// Bit for bit, NaNs included, and every NaN the positive quiet one.
::testing::AssertionResult identical(std::span<const double> got, std::span<const double> want) {
  if (got.size() != want.size())
    return ::testing::AssertionFailure() << "size " << got.size() << " != " << want.size();
  const auto nan = std::bit_cast<std::uint64_t>(std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto a = std::bit_cast<std::uint64_t>(got[i]);
    if (a != std::bit_cast<std::uint64_t>(want[i]))
      return ::testing::AssertionFailure() << "neuron " << i << ": " << got[i] << " != " << want[i];
    if (std::isnan(got[i]) && a != nan)
      return ::testing::AssertionFailure() << "neuron " << i << ": not the canonical NaN";
  }
  return ::testing::AssertionSuccess();
}

const Shape kShapes[] = {
    {1, 1, 0, 0, false, false},       {2, 1, 1, 6, true, false},
    {3, 2, 5, 20, false, false},      {22, 16, 0, 368, false, false},
    {22, 16, 3, 380, true, false},    {22, 16, 20, 420, false, false},
    {22, 16, 50, 1000, false, false}, {22, 16, 120, 1000, false, false},
    {22, 16, 120, 1000, true, false}, {22, 16, 300, 1000, false, false},
    {22, 16, 300, 1000, true, false}, {22, 16, 400, 1500, false, false},
    {7, 5, 333, 1400, true, false},
};

TEST(NeatNetworkSimd, EveryPathEqualsTheReferenceBitForBit) {
  for (std::size_t shape = 0; shape < std::size(kShapes); ++shape) {
    const Shape& s = kShapes[shape];
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Genome g = random_genome(s, 1000 * shape + seed);
      ASSERT_EQ(validate(g), "") << "shape " << shape;
      for (const auto mode :
           {v1::NeatNetworkConfig::SYNCHRONOUS, v1::NeatNetworkConfig::FEED_FORWARD}) {
        for (const bool extreme : {false, true}) {
          Reference reference(g, mode, 1.0);
          std::vector<Network> nets;
          for (const Simd simd : available()) {
            nets.emplace_back(g, Network::Options{mode, 1.0});
            nets.back().set_simd(simd);
            ASSERT_EQ(nets.back().simd(), simd);
          }
          std::mt19937_64 rng(seed);
          for (int t = 0; t < 7; ++t) {
            const std::vector<double> in = random_inputs(s.inputs, rng, extreme);
            reference.activate(in.data());
            for (Network& net : nets) {
              net.activate(in.data());
              ASSERT_TRUE(same_bits(net.values(), reference.values()))
                  << name(net.simd()) << " shape " << shape << " hidden " << s.hidden << " seed "
                  << seed << " mode " << mode << " extreme " << extreme << " step " << t;
              ASSERT_EQ(net.outputs().data(), net.values().data() + s.inputs + 1);
            }
            for (std::size_t i = 1; i < nets.size(); ++i) {
              // Computed neurons only: the inputs are the caller's NaNs.
              ASSERT_TRUE(identical(nets[i].values().subspan(s.inputs + 1),
                                    nets[0].values().subspan(s.inputs + 1)))
                  << name(nets[i].simd()) << " shape " << shape << " seed " << seed << " step "
                  << t;
            }
          }
        }
      }
    }
  }
}

// With unflagged cycles feed-forward mode breaks them by its depth-first
// order, which the reference does not model: the paths must still agree
// with each other (and synchronous mode, which ignores the flags, with the
// reference).
TEST(NeatNetworkSimd, PathsAgreeOnUnflaggedCycles) {
  for (const std::uint32_t hidden : {4u, 40u, 300u}) {
    const Shape s{22, 16, hidden, 368 + 4 * std::size_t{hidden}, true, true};
    const Genome g = random_genome(s, 77 + hidden);
    ASSERT_EQ(validate(g), "");
    for (const auto mode :
         {v1::NeatNetworkConfig::SYNCHRONOUS, v1::NeatNetworkConfig::FEED_FORWARD}) {
      Reference reference(g, mode, 0.5);
      std::vector<Network> nets;
      for (const Simd simd : available()) {
        nets.emplace_back(g, Network::Options{mode, 0.5});
        nets.back().set_simd(simd);
      }
      std::mt19937_64 rng(hidden);
      for (int t = 0; t < 7; ++t) {
        const std::vector<double> in = random_inputs(s.inputs, rng, false);
        if (mode == v1::NeatNetworkConfig::SYNCHRONOUS)
          reference.activate(in.data());  // feed-forward: it would recurse for ever
        for (Network& net : nets) {
          net.activate(in.data());
          const std::vector<double> first(nets.front().values().begin(),
                                          nets.front().values().end());
          EXPECT_TRUE(same_bits(net.values(), first)) << name(net.simd()) << " step " << t;
          if (mode == v1::NeatNetworkConfig::SYNCHRONOUS) {
            EXPECT_TRUE(same_bits(net.values(), reference.values())) << name(net.simd());
          }
        }
      }
    }
  }
}

// Synchronous mode alternates two buffers: a copy, a reset and an odd or
// even number of activations must not show.
TEST(NeatNetworkSimd, CopyAndResetKeepTheState) {
  const Genome g = random_genome({22, 16, 120, 1000, false, false}, 5);
  for (const auto mode :
       {v1::NeatNetworkConfig::SYNCHRONOUS, v1::NeatNetworkConfig::FEED_FORWARD}) {
    for (const Simd simd : available()) {
      Network net(g, {mode, 1.0});
      net.set_simd(simd);
      Reference reference(g, mode, 1.0);
      std::mt19937_64 rng(3);
      std::vector<std::vector<double>> inputs;
      for (int t = 0; t < 5; ++t)
        inputs.push_back(random_inputs(22, rng, false));
      for (int t = 0; t < 3; ++t) {
        net.activate(inputs[static_cast<std::size_t>(t)].data());
        reference.activate(inputs[static_cast<std::size_t>(t)].data());
      }
      Network copy = net;
      Reference copied = reference;
      for (int t = 3; t < 5; ++t) {
        copy.activate(inputs[static_cast<std::size_t>(t)].data());
        copied.activate(inputs[static_cast<std::size_t>(t)].data());
        ASSERT_TRUE(same_bits(copy.values(), copied.values())) << name(simd);
      }
      net.reset();
      Reference fresh(g, mode, 1.0);
      ASSERT_TRUE(same_bits(net.values(), std::vector<double>(g.neurons.size(), 0.0)));
      for (int t = 0; t < 4; ++t) {
        net.activate(inputs[static_cast<std::size_t>(t)].data());
        fresh.activate(inputs[static_cast<std::size_t>(t)].data());
        ASSERT_TRUE(same_bits(net.values(), fresh.values())) << name(simd) << " step " << t;
      }
    }
  }
}

// The AVX2 sums take an unrolled copy for quads of 0 to 8 steps and a loop
// beyond, and the sigmoids recompute out-of-range neurons after their
// loop and store a level's last, partial quad lane by lane: outputs whose
// link counts make quads of every size from 0 to 12 steps, with sums out
// of exp's range in some lanes (first, middle, last) of some quads and
// groups of two functions ending mid-quad, against the reference.
TEST(NeatNetworkSimd, EveryQuadSizeAndOutOfRangeLaneEqualsTheReference) {
  constexpr std::uint32_t kInputs = 12;
  constexpr std::uint32_t kOutputs = 4 * 13 + 2;  // quads of 0 .. 12 steps and a partial one
  for (const bool mixed : {false, true}) {
    Genome g = seed_genome(kInputs, kOutputs, v1::NeatNeuronGene::SIGMOID_STEEPENED);
    g.links.clear();
    std::uint32_t innovation = 0;
    for (std::uint32_t o = 0; o < kOutputs; ++o) {
      const std::uint32_t to = kInputs + 1 + o;
      if (mixed && o % 7 == 3)
        g.neurons[to].activation = v1::NeatNeuronGene::TANH;
      const std::uint32_t links = std::min(o / 4, kInputs + 1);  // quad q: rows of q links
      for (std::uint32_t k = 0; k < links; ++k) {
        // Rows 1, 6 and 11 of every few quads are pushed out of range.
        const bool extreme = (o % 5 == 1 || o % 9 == 6 || o == 4 * 11 + 3) && k == 0;
        const double w = extreme ? (o % 2 == 0 ? 400.0 : -400.0) : 0.3 * (k % 3) - 0.4;
        g.links.push_back({innovation++, k, to, w, false, true});
      }
    }
    ASSERT_EQ(validate(g), "");
    for (const auto mode :
         {v1::NeatNetworkConfig::SYNCHRONOUS, v1::NeatNetworkConfig::FEED_FORWARD}) {
      Reference reference(g, mode, 1.0);
      std::vector<Network> nets;
      for (const Simd simd : available()) {
        nets.emplace_back(g, Network::Options{mode, 1.0});
        nets.back().set_simd(simd);
      }
      std::mt19937_64 rng(11);
      for (int t = 0; t < 5; ++t) {
        std::vector<double> in = random_inputs(kInputs, rng, false);
        in[0] = t % 2 == 0 ? 1.0 : -1.0;  // the extreme links' source: beyond 708 / 4.9
        reference.activate(in.data());
        for (Network& net : nets) {
          net.activate(in.data());
          ASSERT_TRUE(same_bits(net.values(), reference.values()))
              << name(net.simd()) << " mixed " << mixed << " mode " << mode << " step " << t;
        }
      }
    }
  }
}

// The vector sigmoids scale exp's table entry by adding to its exponent
// and evaluate exp in two passes over a level: every argument of exp's
// range, densely and at both ends and their neighbours (where the result
// is smallest and largest, and where a lane goes the scalar way), equals
// the reference. Output o sums one link of weight w_o from an input of 1,
// so its sum is w_o exactly.
TEST(NeatNetworkSimd, TheSigmoidEqualsTheReferenceOverExpsWholeRange) {
  std::vector<double> sums;
  for (const double edge : {708.0 / 4.9, -709.0 / 4.9}) {
    double below = edge;
    double above = edge;
    for (int k = 0; k < 8; ++k) {
      sums.push_back(below);
      sums.push_back(above);
      below = std::nextafter(below, -1e9);
      above = std::nextafter(above, 1e9);
    }
  }
  for (int i = 0; i <= 2000; ++i)
    sums.push_back(-144.7 + 289.4 * i / 2000.0);  // x = -4.9 s over [-709, 709]
  sums.push_back(0.0);
  sums.push_back(-0.0);
  sums.push_back(1e-300);
  sums.push_back(-1e-300);
  sums.push_back(1.0);
  ASSERT_NE(sums.size() % 4, 0U);  // a last, partial quad
  const auto outputs = static_cast<std::uint32_t>(sums.size());
  Genome g = seed_genome(1, outputs, v1::NeatNeuronGene::SIGMOID_STEEPENED);
  g.links.clear();
  for (std::uint32_t o = 0; o < outputs; ++o)
    g.links.push_back({o, 0, 2 + o, sums[o], false, true});
  ASSERT_EQ(validate(g), "");
  const double in = 1.0;
  for (const auto mode :
       {v1::NeatNetworkConfig::SYNCHRONOUS, v1::NeatNetworkConfig::FEED_FORWARD}) {
    Reference reference(g, mode, 1.0);
    reference.activate(&in);
    for (const Simd simd : available()) {
      Network net(g, {mode, 1.0});
      net.set_simd(simd);
      net.activate(&in);
      ASSERT_TRUE(same_bits(net.values(), reference.values())) << name(simd) << " mode " << mode;
    }
  }
}

TEST(NeatNetworkSimd, DispatchFollowsTheCpu) {
#if defined(__x86_64__)
  __builtin_cpu_init();
  EXPECT_EQ(Network::best_simd() == Simd::kAvx2, __builtin_cpu_supports("avx2") != 0);
  if (Network::best_simd() != Simd::kAvx2) {
    EXPECT_EQ(Network::best_simd(), Simd::kSse2);
  }
#endif
  const Genome g = seed_genome(2, 1, v1::NeatNeuronGene::SIGMOID_STEEPENED);
  Network net(g);
  EXPECT_EQ(net.simd(), Network::best_simd());
  net.set_simd(Simd::kScalar);
  EXPECT_EQ(net.simd(), Simd::kScalar);
  net.set_simd(Simd::kAvx2);  // or the best there is
  EXPECT_EQ(net.simd(), Network::best_simd());
}

}  // namespace
}  // namespace sinew::neat
