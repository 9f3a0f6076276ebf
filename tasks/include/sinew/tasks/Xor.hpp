#pragma once

#include <array>
#include <cstddef>

#include "sinew/common/neat/Network.hpp"

namespace sinew::tasks {

// XOR as Stanley and Miikkulainen (2002) define it: inputs a and b and a
// bias, one output. Each of the four patterns (0,0) (0,1) (1,0) (1,1)
// starts from a reset network, held for `activations` activations (one
// suffices in feed-forward mode); the output after the last is the answer.
struct XorResult {
  std::array<double, 4> outputs{};  // per pattern, in the order above
  double error = 0.0;               // sum of |target - output|
  double fitness = 0.0;             // (4 - error)^2
  // Every output on the right side of 0.5 (>= 0.5 means 1), or with a
  // solve_fitness above 0, fitness > solve_fitness (MultiNEAT's example: 15).
  bool solved = false;
};

// The network must have 2 inputs and 1 output (checked; throws sinew::Error).
XorResult evaluate_xor(neat::Network& network, int activations = 1, double solve_fitness = 0.0);

// The activations per pattern a task config asks for: `configured` if
// above 0, else 1 in feed-forward mode and hidden + 1 in synchronous mode
// (a signal crosses one link per activation, so every acyclic path has
// arrived).
int xor_activations(int configured, v1::NeatNetworkConfig::Mode mode, std::size_t hidden);

}  // namespace sinew::tasks
