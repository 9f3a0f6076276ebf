#include "sim/NetworkController.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <numbers>

namespace sinew::worker {
namespace {

std::string lower(std::string s) {
  for (char& ch : s)
    ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

}  // namespace

double output_to_command(neat::Activation activation, double y) {
  switch (activation) {
    case v1::NeatNeuronGene::SIGMOID_STEEPENED:
    case v1::NeatNeuronGene::SIGMOID:
    case v1::NeatNeuronGene::GAUSSIAN:
    case v1::NeatNeuronGene::STEP:
      return 2.0 * y - 1.0;
    default:
      return std::clamp(y, -1.0, 1.0);
  }
}

bool NetworkController::load(const CompiledScenario& model, const v1::Genome& genome,
                             std::string& error) {
  model_ = &model;
  const NetworkModel& net = model.network;
  const std::string what =
      "the " + lower(v1::NetworkControllerConfig::Mapping_Name(net.mapping)) + " controller";
  neat::Genome decoded;
  if (!decode_network(genome, net.shape, what, decoded, error))
    return false;
  if (net.mapping == v1::NetworkControllerConfig::ANN) {
    if (genome.genes_size() != 0) {
      error = "the genome has " + std::to_string(genome.genes_size()) + " real-valued genes; " +
              what + " takes none (only genome.neat)";
      return false;
    }
  } else if (!groups_.load(model, genome, error)) {
    return false;
  }
  network_ = neat::Network(decoded, net.options);
  inputs_.assign(static_cast<std::size_t>(net.shape.inputs), 0.0);
  commands_.assign(static_cast<std::size_t>(net.shape.outputs), 0.0);
  kinds_.clear();
  for (std::uint32_t o = 0; o < decoded.outputs; ++o)
    kinds_.push_back(decoded.neurons[decoded.first_output_id() + o].activation);
  return true;
}

void NetworkController::update(double t, const double* angles, const std::uint8_t* touch,
                               const Vec3& position, double* out) {
  sense(t, angles, touch, position);
  think();
  act(t, out);
}

void NetworkController::sense(double t, const double* angles, const std::uint8_t* touch,
                              const Vec3& position) {
  const NetworkShape& shape = model_->network.shape;
  double* in = inputs_.data();
  if (shape.sinusoid_inputs > 0)
    *in++ = std::sin(2.0 * std::numbers::pi * model_->control.signal_frequency * t);
  for (int i = 0; i < shape.touch_inputs; ++i)
    *in++ = touch[i] != 0 ? 1.0 : 0.0;
  if (shape.angle_inputs > 0) {
    for (const JointModel& j : model_->joints) {
      for (int a = 0; a < j.axes; ++a) {
        const double angle = angles[j.first_axis + a];
        // A continuous joint's angle wraps at +-pi; a servo's spans its range.
        *in++ = j.velocity ? angle / std::numbers::pi
                           : 2.0 * (angle - j.lo[a]) / (j.hi[a] - j.lo[a]) - 1.0;
      }
    }
  }
  // The commands of the last update (0 before the first).
  for (int i = 0; i < shape.previous_output_inputs; ++i)
    *in++ = commands_[static_cast<std::size_t>(i)];
  const double range = model_->network.position_range;
  if (shape.position_inputs > 0) {
    for (double x : position)
      *in++ = std::clamp(x / range, -1.0, 1.0);
  }
  if (shape.station_inputs > 0) {
    const Vec3& station = model_->station.station;
    for (std::size_t c = 0; c < 3; ++c)
      *in++ = std::clamp((station[c] - position[c]) / range, -1.0, 1.0);
  }
}

void NetworkController::think() {
  network_.activate(inputs_.data());
  const auto y = network_.outputs();
  for (std::size_t o = 0; o < commands_.size(); ++o)
    commands_[o] = output_to_command(kinds_[o], y[o]);
}

double servo_target(v1::NetworkControllerConfig::ServoOutput mapping, double command, double lo,
                    double hi, double phase) {
  const double target = command_to_target(command, lo, hi);
  const double middle = (lo + hi) / 2;
  switch (mapping) {
    case v1::NetworkControllerConfig::AMPLITUDE:
      return middle + (target - lo) / 2 * std::sin(phase);
    case v1::NetworkControllerConfig::SWING:
      return middle + (target - middle) * (1 - std::cos(phase)) / 2;
    case v1::NetworkControllerConfig::TARGET:
      break;
  }
  return target;
}

void NetworkController::act(double t, double* out) const {
  const double* c = commands_.data();
  const NetworkModel& net = model_->network;
  switch (net.mapping) {
    case v1::NetworkControllerConfig::ANN: {
      const double phase = 2.0 * std::numbers::pi * net.servo_frequency * t;
      for (const JointModel& j : model_->joints) {
        for (int a = 0; a < j.axes; ++a) {
          const double command = c[j.first_axis + a];
          // A velocity drive's "target" is its speed: never an oscillation.
          out[j.first_axis + a] =
              j.velocity ? command_to_target(command, j.lo[a], j.hi[a])
                         : servo_target(net.servo_output, command, j.lo[a], j.hi[a], phase);
        }
      }
      break;
    }
    case v1::NetworkControllerConfig::SC:
      groups_.targets(c, 1, 0, out);
      break;
    case v1::NetworkControllerConfig::IC:
      groups_.targets(c, static_cast<std::size_t>(model_->control.nodes_per_group), 1, out);
      break;
  }
}

}  // namespace sinew::worker
