#pragma once

// The chapter 6 controller: one muscle group per universal joint, all driven
// by one sinusoid x(t) = sin(2 pi f t). Its commands become servo targets.

#include <array>
#include <string>
#include <vector>

#include "sim/Model.hpp"
#include "sinew/common/Dmm.hpp"

namespace sinew::worker {

// Where a command in [-1, 1] puts an axis: -1 at the lower stop, +1 at the
// upper, 0 in the middle. Commands beyond +-1 saturate at the stops.
double command_to_target(double command, double lo, double hi);

class DmmController {
 public:
  // Decodes the genome's muscle groups. Returns false with `error` set if it
  // does not fit the scenario (wrong length, non-finite, sigma2 <= 0, alpha < 0).
  bool load(const CompiledScenario& model, const v1::Genome& genome, std::string& error);

  // Servo targets (rad, one per motor axis) for input time t (s). Hinges
  // and other joints without a muscle group hold the middle of their range.
  void targets(double t, double* out) const;

 private:
  const CompiledScenario* model_ = nullptr;
  std::vector<MuscleNode> nodes_;  // muscle_groups x nodes_per_group
  // (cos theta, sin theta) per node, computed once: the same values
  // muscle_group_command would compute at every update.
  std::vector<std::array<double, 2>> directions_;
};

// Targets of EvaluationOptions::physics_only: 0 rad, clamped into the limits.
void fixed_targets(const CompiledScenario& model, double* out);

}  // namespace sinew::worker
