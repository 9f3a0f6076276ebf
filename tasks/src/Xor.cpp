#include "sinew/tasks/Xor.hpp"

#include <cmath>

#include "sinew/common/Error.hpp"

namespace sinew::tasks {

XorResult evaluate_xor(neat::Network& network, int activations, double solve_fitness) {
  if (network.input_count() != 2 || network.output_count() != 1) {
    throw Error("XOR needs a network with 2 inputs and 1 output, not " +
                std::to_string(network.input_count()) + " and " +
                std::to_string(network.output_count()));
  }
  static constexpr double kPatterns[4][3] = {{0, 0, 0}, {0, 1, 1}, {1, 0, 1}, {1, 1, 0}};
  XorResult r;
  r.solved = true;
  for (int p = 0; p < 4; ++p) {
    network.reset();
    for (int a = 0; a < activations; ++a)
      network.activate(kPatterns[p]);
    const double out = network.outputs()[0];
    const double target = kPatterns[p][2];
    r.outputs[static_cast<std::size_t>(p)] = out;
    r.error += std::fabs(target - out);
    if ((target > 0.5) != (out >= 0.5))
      r.solved = false;
  }
  r.fitness = (4.0 - r.error) * (4.0 - r.error);
  if (solve_fitness > 0.0)
    r.solved = r.fitness > solve_fitness;
  return r;
}

int xor_activations(int configured, v1::NeatNetworkConfig::Mode mode, std::size_t hidden) {
  if (configured > 0)
    return configured;
  return mode == v1::NeatNetworkConfig::FEED_FORWARD ? 1 : static_cast<int>(hidden) + 1;
}

}  // namespace sinew::tasks
