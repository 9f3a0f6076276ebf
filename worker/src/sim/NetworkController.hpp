#pragma once

// The network controllers of chapters 6-8: a NEAT network reads the robot's
// sensors and drives the joints directly (ann: one output per motor axis)
// or through the DMM's muscle groups (sc: one output per group, the input of
// all its nodes; ic: one output per node). docs/controllers.md.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sim/DmmController.hpp"
#include "sim/Model.hpp"
#include "sinew/common/neat/Decode.hpp"
#include "sinew/common/neat/Network.hpp"

namespace sinew::worker {

// Which command an output value y gives: 2y - 1 for a transfer function
// whose range is (0, 1) (sigmoid_steepened, sigmoid, gaussian, step), so the
// range's middle commands the middle of the joint; else clamp(y, -1, 1).
double output_to_command(neat::Activation activation, double y);

// A position servo's target (rad) for a command in [-1, 1] under
// network.servo_output, the oscillation at `phase` = 2 pi servo_frequency t
// (docs/controllers.md, "Servo outputs"): target, the command's angle over
// lo..hi; amplitude, the middle plus (command + 1) / 2 of the half range
// times sin(phase); swing, between the middle and the command's angle,
// (1 - cos(phase)) / 2 of the way.
double servo_target(v1::NetworkControllerConfig::ServoOutput mapping, double command, double lo,
                    double hi, double phase);

class NetworkController {
 public:
  // Decodes genome.neat (validated by neat::from_proto) and, for sc and ic,
  // the DMM genes; builds the network and sizes every buffer. Returns false
  // with a one-line `error` if the genome has no network, an invalid one,
  // one whose inputs or outputs differ from the scenario's network shape,
  // or DMM genes that do not fit.
  bool load(const CompiledScenario& model, const v1::Genome& genome, std::string& error);

  // One controller update at time t (s): sense, one network activation,
  // then servo targets (rad, one per motor axis; rad/s for velocity-driven
  // hinges) into `out`. `angles` are the joint angles (rad, one per motor
  // axis), `touch` one flag per touch sensor, `position` the robot's centre
  // of mass relative to where it started (m, world frame). Allocates nothing.
  void update(double t, const double* angles, const std::uint8_t* touch, const Vec3& position,
              double* out);

  // The input vector of the last update (network_shape order).
  std::span<const double> inputs() const { return inputs_; }

 private:
  void sense(double t, const double* angles, const std::uint8_t* touch, const Vec3& position);
  void think();
  void act(double t, double* out) const;

  const CompiledScenario* model_ = nullptr;
  neat::Network network_;
  MuscleGroups groups_;                  // sc and ic
  std::vector<double> inputs_;           // network_shape(...).inputs
  std::vector<double> commands_;         // one per output, in [-1, 1]; the last update's
  std::vector<neat::Activation> kinds_;  // each output neuron's transfer function
};

}  // namespace sinew::worker
