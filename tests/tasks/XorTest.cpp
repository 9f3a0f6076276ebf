#include <gtest/gtest.h>

#include "sinew/common/Error.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/common/neat/Network.hpp"
#include "sinew/tasks/Xor.hpp"

namespace sinew::tasks {
namespace {

using neat::Genome;
using neat::Network;

const Network::Options kFeedForward{v1::NeatNetworkConfig::FEED_FORWARD, 1.0};

// out = sig(w (a + b - 2 h - 0.5)), h = sig(w (a + b - 1.5)): XOR by hand.
Genome hand_built_xor(double w) {
  Genome g = neat::seed_genome(2, 1, v1::NeatNeuronGene::SIGMOID_STEEPENED);
  g.neurons.push_back({4, v1::NeatNeuronGene::HIDDEN, v1::NeatNeuronGene::SIGMOID_STEEPENED});
  g.links = {{0, 0, 3, w, false},       {1, 1, 3, w, false}, {2, 2, 3, -0.5 * w, false},
             {3, 0, 4, w, false},       {4, 1, 4, w, false}, {5, 2, 4, -1.5 * w, false},
             {6, 4, 3, -2.0 * w, false}};
  return g;
}

TEST(Xor, HandBuiltNetworkSolvesIt) {
  Network net(hand_built_xor(10.0), kFeedForward);
  const XorResult r = evaluate_xor(net);
  EXPECT_TRUE(r.solved);
  EXPECT_LT(r.outputs[0], 0.01);
  EXPECT_GT(r.outputs[1], 0.99);
  EXPECT_GT(r.outputs[2], 0.99);
  EXPECT_LT(r.outputs[3], 0.01);
  EXPECT_GT(r.fitness, 15.8);
  EXPECT_DOUBLE_EQ(r.fitness, (4.0 - r.error) * (4.0 - r.error));
  // Synchronous mode needs the depth (2) in activations.
  Network sync(hand_built_xor(10.0), {v1::NeatNetworkConfig::SYNCHRONOUS, 1.0});
  EXPECT_FALSE(evaluate_xor(sync, 1).solved);
  EXPECT_TRUE(evaluate_xor(sync, 2).solved);
}

TEST(Xor, SolveFitnessReplacesTheOutputRule) {
  Network net(hand_built_xor(10.0), kFeedForward);
  const XorResult r = evaluate_xor(net);
  ASSERT_TRUE(r.solved);
  EXPECT_TRUE(evaluate_xor(net, 1, r.fitness - 1e-9).solved);
  EXPECT_FALSE(evaluate_xor(net, 1, r.fitness).solved);  // must exceed it
  // Outputs on the wrong side never pass, whatever the outputs rule says:
  // weights of 1 leave the fitness far below 15.
  Network weak(hand_built_xor(1.0), kFeedForward);
  EXPECT_FALSE(evaluate_xor(weak, 1, 15.0).solved);
}

TEST(Xor, ActivationsFollowTheModeUnlessGiven) {
  EXPECT_EQ(xor_activations(0, v1::NeatNetworkConfig::FEED_FORWARD, 7), 1);
  EXPECT_EQ(xor_activations(0, v1::NeatNetworkConfig::SYNCHRONOUS, 0), 1);
  EXPECT_EQ(xor_activations(0, v1::NeatNetworkConfig::SYNCHRONOUS, 3), 4);
  EXPECT_EQ(xor_activations(2, v1::NeatNetworkConfig::SYNCHRONOUS, 3), 2);
  EXPECT_EQ(xor_activations(5, v1::NeatNetworkConfig::FEED_FORWARD, 3), 5);
}

TEST(Xor, UndecidedOutputsAreNotASolution) {
  // Every weight 0: every output 0.5, counted as 1, so (0,0) is wrong.
  Network net(neat::seed_genome(2, 1, v1::NeatNeuronGene::SIGMOID_STEEPENED), kFeedForward);
  const XorResult r = evaluate_xor(net);
  EXPECT_FALSE(r.solved);
  EXPECT_DOUBLE_EQ(r.error, 2.0);
  EXPECT_DOUBLE_EQ(r.fitness, 4.0);
}

TEST(Xor, NoPerceptronSolvesIt) {
  Genome g = neat::seed_genome(2, 1, v1::NeatNeuronGene::SIGMOID_STEEPENED);
  for (double wa : {-8.0, -1.0, 1.0, 8.0}) {
    for (double wb : {-8.0, -1.0, 1.0, 8.0}) {
      for (double wc : {-8.0, -0.5, 0.5, 8.0}) {
        g.links[0].weight = wa;
        g.links[1].weight = wb;
        g.links[2].weight = wc;
        Network net(g, kFeedForward);
        EXPECT_FALSE(evaluate_xor(net).solved);
      }
    }
  }
}

TEST(Xor, WrongShapeIsAnError) {
  Network net(neat::seed_genome(3, 1, v1::NeatNeuronGene::SIGMOID_STEEPENED), kFeedForward);
  EXPECT_THROW(evaluate_xor(net), Error);
}

}  // namespace
}  // namespace sinew::tasks
