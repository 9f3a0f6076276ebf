#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sinew/common/Error.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/common/neat/Network.hpp"

namespace sinew::neat {
namespace {

constexpr auto kLinear = v1::NeatNeuronGene::LINEAR;
constexpr auto kSigmoid = v1::NeatNeuronGene::SIGMOID_STEEPENED;
constexpr auto kHidden = v1::NeatNeuronGene::HIDDEN;
const Network::Options kFeedForward{v1::NeatNetworkConfig::FEED_FORWARD, 1.0};
const Network::Options kSynchronous{v1::NeatNetworkConfig::SYNCHRONOUS, 1.0};

double sig(double x) {
  return 1.0 / (1.0 + std::exp(-4.9 * x));
}

// inputs a (0), b (1), bias (2), output (3), hidden 4; links given.
Genome two_input_genome(Activation output, std::vector<LinkGene> links,
                        std::vector<NeuronGene> hidden = {}) {
  Genome g = seed_genome(2, 1, output);
  g.links = std::move(links);
  for (const NeuronGene& n : hidden)
    g.neurons.push_back(n);
  return g;
}

TEST(NeatTransfer, KnownValues) {
  EXPECT_DOUBLE_EQ(transfer(kSigmoid, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(transfer(kSigmoid, 1.0), 1.0 / (1.0 + std::exp(-4.9)));
  EXPECT_DOUBLE_EQ(transfer(v1::NeatNeuronGene::SIGMOID, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(transfer(v1::NeatNeuronGene::SIGNED_SIGMOID, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(transfer(v1::NeatNeuronGene::TANH, 0.5), std::tanh(0.5));
  EXPECT_DOUBLE_EQ(transfer(v1::NeatNeuronGene::GAUSSIAN, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(transfer(v1::NeatNeuronGene::GAUSSIAN, 2.0), std::exp(-4.0));
  EXPECT_DOUBLE_EQ(transfer(kLinear, -3.25), -3.25);
  EXPECT_EQ(transfer(v1::NeatNeuronGene::STEP, 0.0), 0.0);
  EXPECT_EQ(transfer(v1::NeatNeuronGene::STEP, 1e-9), 1.0);
  EXPECT_EQ(transfer(v1::NeatNeuronGene::RELU, -2.0), 0.0);
  EXPECT_EQ(transfer(v1::NeatNeuronGene::ABS, -2.0), 2.0);
  EXPECT_DOUBLE_EQ(transfer(v1::NeatNeuronGene::SINE, 1.0), std::sin(1.0));
  // Saturates without NaN far out.
  EXPECT_EQ(transfer(kSigmoid, -1e6), 0.0);
  EXPECT_EQ(transfer(kSigmoid, 1e6), 1.0);
}

TEST(NeatTransfer, OwnExpIsWithinTwoUlpOfLibm) {
  for (double x = -707.9; x < 708.9; x += 0.0137) {
    const double ours = exp(x);
    const double libm = std::exp(x);
    const double ulp = std::nextafter(libm, INFINITY) - libm;
    ASSERT_LE(std::fabs(ours - libm), 2.0 * ulp) << x;
  }
  EXPECT_EQ(exp(0.0), 1.0);
  EXPECT_EQ(exp(710.0), INFINITY);
  EXPECT_EQ(exp(-709.0), 0.0);
  EXPECT_TRUE(std::isnan(exp(NAN)));
}

// The network computes steepened sigmoids two (SSE2) or four (AVX2) at a
// time; each must equal transfer() bit for bit, in range and out of it, on
// every path.
TEST(NeatTransfer, BatchedSigmoidsEqualTheScalarOnes) {
  Genome g = seed_genome(1, 9, kSigmoid);
  const double w[9] = {0.0, 1e-3, -0.7, 3.3, -12.0, 150.0, -150.0, 0.31, 144.5};
  for (std::size_t o = 0; o < 9; ++o) {
    g.links[2 * o].weight = w[o];       // input -> output o
    g.links[2 * o + 1].weight = 0.125;  // bias -> output o
  }
  for (const auto& options : {kFeedForward, kSynchronous}) {
    for (const auto simd : {Network::Simd::kScalar, Network::Simd::kSse2, Network::Simd::kAvx2}) {
      Network net(g, options);
      net.set_simd(simd);  // falls back to the best there is
      for (double x : {-3.0, -1.0, 0.0, 0.5, 2.0, 1e3}) {
        net.activate(&x);
        for (std::size_t o = 0; o < 9; ++o)
          EXPECT_EQ(net.outputs()[o], transfer(kSigmoid, w[o] * x + 0.125)) << o << " " << x;
      }
    }
  }
}

TEST(NeatGenome, SeedShapeAndIds) {
  const Genome g = seed_genome(3, 2, kSigmoid);
  EXPECT_EQ(validate(g), "");
  ASSERT_EQ(g.neurons.size(), 6u);
  EXPECT_EQ(g.neurons[3].type, v1::NeatNeuronGene::BIAS);
  EXPECT_EQ(g.neurons[4].type, v1::NeatNeuronGene::OUTPUT);
  ASSERT_EQ(g.links.size(), 8u);
  for (std::uint32_t k = 0; k < 8; ++k)
    EXPECT_EQ(g.links[k].innovation, k);
  EXPECT_EQ(g.links[4].from, 0u);
  EXPECT_EQ(g.links[4].to, 5u);
}

TEST(NeatGenome, ValidateNamesEachProblem) {
  const LinkGene a_out{0, 0, 3, 1.0, false};
  const NeuronGene h{4, kHidden, kSigmoid};
  EXPECT_EQ(validate(two_input_genome(kSigmoid, {a_out})), "");
  EXPECT_NE(validate(two_input_genome(kSigmoid, {{0, 0, 9, 1.0, false}})).find("missing neuron"),
            std::string::npos);
  EXPECT_NE(validate(two_input_genome(kSigmoid, {{0, 3, 1, 1.0, false}})).find("input or bias"),
            std::string::npos);
  EXPECT_NE(validate(two_input_genome(kSigmoid, {a_out, {1, 0, 3, 2.0, false}})).find("duplicates"),
            std::string::npos);
  EXPECT_NE(validate(two_input_genome(kSigmoid, {{1, 0, 3, 1.0, false}, {0, 1, 3, 1.0, false}}))
                .find("not strictly increasing"),
            std::string::npos);
  EXPECT_NE(validate(two_input_genome(kSigmoid, {{0, 0, 4, 1.0, false}}, {h})).find("dead end"),
            std::string::npos);
  // A self-loop does not keep a hidden neuron alive.
  EXPECT_NE(validate(two_input_genome(kSigmoid, {{0, 0, 4, 1.0, false}, {1, 4, 4, 1.0, true}}, {h}))
                .find("dead end"),
            std::string::npos);
  EXPECT_NE(validate(two_input_genome(kSigmoid, {{0, 0, 3, NAN, false}})).find("non-finite"),
            std::string::npos);
  Genome wrong_type = two_input_genome(kSigmoid, {a_out});
  wrong_type.neurons[2].type = v1::NeatNeuronGene::INPUT;
  EXPECT_NE(validate(wrong_type).find("expected BIAS"), std::string::npos);
}

TEST(NeatGenome, ProtoRoundTripIsExact) {
  Genome g = two_input_genome(
      kSigmoid,
      {{0, 0, 4, 0.1 + 0.2, false}, {1, 4, 3, -1.0 / 3.0, false}, {7, 3, 4, 1e-300, true}},
      {{4, kHidden, v1::NeatNeuronGene::TANH}});
  g.id = 77;
  ASSERT_EQ(validate(g), "");
  const Genome back = from_proto(to_proto(g));
  EXPECT_EQ(back, g);
  v1::NeatGenome broken = to_proto(g);
  broken.mutable_links(0)->set_to(99);
  EXPECT_THROW(from_proto(broken), Error);
}

// y = sig(1.5 a - 2 b + 0.25 bias + 3 h), h = sig(2 a + 2 b - 3 bias)
Genome xorish() {
  return two_input_genome(kSigmoid,
                          {{0, 0, 3, 1.5, false},
                           {1, 1, 3, -2.0, false},
                           {2, 2, 3, 0.25, false},
                           {3, 0, 4, 2.0, false},
                           {4, 1, 4, 2.0, false},
                           {5, 2, 4, -3.0, false},
                           {6, 4, 3, 3.0, false}},
                          {{4, kHidden, kSigmoid}});
}

TEST(NeatNetwork, FeedForwardComputesOnePass) {
  Network net(xorish(), kFeedForward);
  EXPECT_EQ(net.input_count(), 2u);
  EXPECT_EQ(net.output_count(), 1u);
  EXPECT_EQ(net.link_count(), 7u);
  for (double a : {0.0, 1.0}) {
    for (double b : {0.0, 1.0}) {
      net.reset();
      const double in[2] = {a, b};
      net.activate(in);
      const double h = sig(2 * a + 2 * b - 3);
      // Partial sums: the row is links 0, 1, 2, 6; link k of the row goes to sum k % 4.
      const double s = ((1.5 * a) + (-2.0 * b)) + ((0.25 * 1.0) + (3.0 * h));
      EXPECT_DOUBLE_EQ(net.outputs()[0], sig(s)) << a << " " << b;
      EXPECT_DOUBLE_EQ(net.values()[4], h);
    }
  }
}

TEST(NeatNetwork, SynchronousCrossesOneLinkPerActivation) {
  Network net(xorish(), kSynchronous);
  const double in[2] = {1.0, 0.0};
  net.activate(in);
  // Step 1: the hidden neuron was 0, so the output sees only the inputs.
  EXPECT_DOUBLE_EQ(net.outputs()[0], sig((1.5 + (-2.0 * 0.0)) + (0.25 + 3.0 * 0.0)));
  const double h1 = sig(2.0 - 3.0);
  EXPECT_DOUBLE_EQ(net.values()[4], h1);
  net.activate(in);
  EXPECT_DOUBLE_EQ(net.outputs()[0], sig((1.5 + (-2.0 * 0.0)) + (0.25 + 3.0 * h1)));
  // With the inputs held, step 2 equals the feed-forward pass on this depth-2 net.
  Network ff(xorish(), kFeedForward);
  ff.activate(in);
  EXPECT_DOUBLE_EQ(net.outputs()[0], ff.outputs()[0]);
}

TEST(NeatNetwork, SelfLoopIsADelayLine) {
  // output = a + 0.5 output(previous), linear.
  Genome g = seed_genome(1, 1, kLinear);
  g.links = {{0, 0, 2, 1.0, false}, {5, 2, 2, 0.5, true}};
  for (const auto& options : {kFeedForward, kSynchronous}) {
    Network net(g, options);
    const double one = 1.0;
    double expected = 0.0;
    for (int t = 0; t < 6; ++t) {
      net.activate(&one);
      expected = 1.0 + 0.5 * expected;
      EXPECT_DOUBLE_EQ(net.outputs()[0], expected) << "t=" << t;
    }
    net.reset();
    net.activate(&one);
    EXPECT_DOUBLE_EQ(net.outputs()[0], 1.0);
  }
}

TEST(NeatNetwork, FeedForwardRecurrentLinkReadsPreviousActivation) {
  // a -> h -> out (forward), out -> h recurrent; linear everywhere.
  Genome g = seed_genome(1, 1, kLinear);
  g.neurons.push_back({3, kHidden, kLinear});
  g.links = {{3, 0, 3, 1.0, false}, {4, 3, 2, 2.0, false}, {5, 2, 3, 0.5, true}};
  ASSERT_EQ(validate(g), "");
  Network net(g, kFeedForward);
  const double x = 1.0;
  net.activate(&x);  // h = 1 + 0.5 * 0, out = 2
  EXPECT_DOUBLE_EQ(net.outputs()[0], 2.0);
  net.activate(&x);  // h = 1 + 0.5 * 2 = 2, out = 4
  EXPECT_DOUBLE_EQ(net.outputs()[0], 4.0);
  net.activate(&x);  // h = 1 + 2 = 3, out = 6
  EXPECT_DOUBLE_EQ(net.outputs()[0], 6.0);
}

TEST(NeatNetwork, FeedForwardOrdersHiddenChains) {
  // a -> h5 -> h4 -> out: h5 has the higher id but must run first.
  Genome g = seed_genome(1, 1, kLinear);
  g.neurons.push_back({4, kHidden, kLinear});
  g.neurons.push_back({5, kHidden, kLinear});
  g.links = {{0, 0, 5, 3.0, false}, {1, 5, 4, 2.0, false}, {2, 4, 2, 0.5, false}};
  ASSERT_EQ(validate(g), "");
  Network net(g, kFeedForward);
  const double x = 1.0;
  net.activate(&x);
  EXPECT_DOUBLE_EQ(net.outputs()[0], 3.0);
}

TEST(NeatNetwork, UnflaggedCycleIsBrokenDeterministically) {
  // h3 <-> h4 both unflagged (a genome the engine would not make): decoding
  // breaks the cycle at h3, whose link from h4 then reads the previous value.
  Genome g = seed_genome(1, 1, kLinear);
  g.neurons.push_back({3, kHidden, kLinear});
  g.neurons.push_back({4, kHidden, kLinear});
  g.links = {
      {0, 0, 3, 1.0, false}, {1, 3, 4, 1.0, false}, {2, 4, 3, 1.0, false}, {3, 4, 2, 1.0, false}};
  ASSERT_EQ(validate(g), "");
  Network net(g, kFeedForward);
  const double x = 1.0;
  net.activate(&x);  // h3 = 1 + 0, h4 = 1, out = 1
  EXPECT_DOUBLE_EQ(net.outputs()[0], 1.0);
  net.activate(&x);  // h3 = 1 + 1, h4 = 2, out = 2
  EXPECT_DOUBLE_EQ(net.outputs()[0], 2.0);
}

TEST(NeatNetwork, PartialSumsAreFixed) {
  // One output with 5 linear inputs: (s0 + s1) + (s2 + s3), s0 = w0 x0 + w4 x4.
  Genome g = seed_genome(5, 1, kLinear);
  const double w[6] = {1e16, 1.0, -1e16, 1.0, 1.0, 0.0};  // bias weight 0
  for (int k = 0; k < 6; ++k)
    g.links[static_cast<std::size_t>(k)].weight = w[k];
  Network net(g, kFeedForward);
  const double x[5] = {1.0, 1.0, 1.0, 1.0, 1.0};
  net.activate(x);
  const double s0 = 1e16 * 1.0 + 1.0 * 1.0;
  const double s1 = 1.0 + 0.0;
  const double s2 = -1e16;
  const double s3 = 1.0;
  EXPECT_EQ(net.outputs()[0], (s0 + s1) + (s2 + s3));
}

TEST(NeatNetwork, BiasValueComesFromOptions) {
  Genome g = seed_genome(1, 1, kLinear);
  g.links[0].weight = 0.0;
  g.links[1].weight = 2.0;  // bias -> out
  Network net(g, {v1::NeatNetworkConfig::FEED_FORWARD, 0.5});
  const double x = 7.0;
  net.activate(&x);
  EXPECT_DOUBLE_EQ(net.outputs()[0], 1.0);
}

TEST(NeatNetwork, RejectsInvalidGenomes) {
  EXPECT_THROW(Network(two_input_genome(kSigmoid, {{0, 0, 9, 1.0, false}}), kFeedForward), Error);
}

}  // namespace
}  // namespace sinew::neat
