#pragma once

// The chapter 6 controller: one muscle group per universal joint, all driven
// by one sinusoid x(t) = sin(2 pi f t). Its commands become servo targets.
// MuscleGroups is the DMM half shared with the network hybrids (sc, ic),
// which drive the same groups from network outputs instead.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "sim/Model.hpp"
#include "sinew/common/Dmm.hpp"

namespace sinew::worker {

// Where a command in [-1, 1] puts an axis: -1 at the lower stop, +1 at the
// upper, 0 in the middle. Commands beyond +-1 saturate at the stops.
double command_to_target(double command, double lo, double hi);

// A scenario's muscle groups (model.control.muscle_groups x nodes_per_group
// nodes), decoded from the real-valued genes.
class MuscleGroups {
 public:
  // Decodes genome.genes. Returns false with `error` set if they do not fit
  // the scenario (wrong length, non-finite, sigma2 <= 0, alpha < 0).
  bool load(const CompiledScenario& model, const v1::Genome& genome, std::string& error);

  // Group g's command when node i sees input x[i * node_stride]
  // (node_stride 0: every node sees x[0]): sum_i a_i(x_i) (cos, sin) theta_i,
  // as muscle_group_command computes it, bit for bit.
  AxisCommand command(int group, const double* x, std::size_t node_stride) const;

  // Servo targets (rad, one per motor axis) when node i of group g sees
  // x[g * group_stride + i * node_stride]. Hinges and other joints without
  // a muscle group hold the middle of their range.
  void targets(const double* x, std::size_t group_stride, std::size_t node_stride,
               double* out) const;

 private:
  const CompiledScenario* model_ = nullptr;
  std::vector<MuscleNode> nodes_;  // muscle_groups x nodes_per_group
  // (cos theta, sin theta) per node, computed once: the same values
  // muscle_group_command would compute at every update.
  std::vector<std::array<double, 2>> directions_;
};

class DmmController {
 public:
  // Decodes the genome's muscle groups (MuscleGroups::load).
  bool load(const CompiledScenario& model, const v1::Genome& genome, std::string& error);

  // Servo targets (rad, one per motor axis) for input time t (s). Hinges
  // and other joints without a muscle group hold the middle of their range.
  void targets(double t, double* out) const;

 private:
  const CompiledScenario* model_ = nullptr;
  MuscleGroups groups_;
};

// Targets of EvaluationOptions::physics_only: 0 rad, clamped into the limits.
void fixed_targets(const CompiledScenario& model, double* out);

}  // namespace sinew::worker
