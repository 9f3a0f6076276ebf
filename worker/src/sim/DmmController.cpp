#include "sim/DmmController.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <string>

namespace sinew::worker {

double command_to_target(double command, double lo, double hi) {
  const double c = std::clamp(command, -1.0, 1.0);
  return lo + (c + 1.0) * 0.5 * (hi - lo);
}

bool MuscleGroups::load(const CompiledScenario& model, const v1::Genome& genome,
                        std::string& error) {
  model_ = &model;
  const auto& c = model.control;
  const std::span<const double> genes(genome.genes().data(),
                                      static_cast<std::size_t>(genome.genes_size()));
  if (genome.genes_size() != c.genes) {
    error = "the genome has " + std::to_string(genome.genes_size()) +
            " genes; the scenario needs " + std::to_string(c.genes);
    return false;
  }
  if (!decode_dmm(genes, c.muscle_groups, c.nodes_per_group, nodes_)) {
    for (int i = 0; i < genome.genes_size(); ++i) {
      const double g = genome.genes(i);
      const int k = i % kDmmGenesPerNode;
      if (!std::isfinite(g) || (k == 1 && g <= 0) || (k == 2 && g < 0)) {
        static const char* const kNames[] = {"mu", "sigma2", "alpha", "theta"};
        error = "gene " + std::to_string(i) + " (" + kNames[k] + " of node " +
                std::to_string(i / kDmmGenesPerNode % c.nodes_per_group) + " of muscle group " +
                std::to_string(i / kDmmGenesPerNode / c.nodes_per_group) + ") is " +
                std::to_string(g) + ", which the muscle model does not accept";
        return false;
      }
    }
    error = "the genome does not decode into muscle groups";
    return false;
  }
  directions_.resize(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    directions_[i] = {std::cos(nodes_[i].theta), std::sin(nodes_[i].theta)};
  }
  return true;
}

AxisCommand MuscleGroups::command(int group, const double* x, std::size_t node_stride) const {
  const auto n = static_cast<std::size_t>(model_->control.nodes_per_group);
  const std::size_t first = static_cast<std::size_t>(group) * n;
  // muscle_group_command(), with the node directions precomputed: the same
  // operations in the same order, so the same bits.
  const DmmActivation f = model_->control.activation;
  AxisCommand cmd;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = muscle_activation(nodes_[first + i], x[i * node_stride], f);
    cmd.axis1 += a * directions_[first + i][0];
    cmd.axis2 += a * directions_[first + i][1];
  }
  return cmd;
}

void MuscleGroups::targets(const double* x, std::size_t group_stride, std::size_t node_stride,
                           double* out) const {
  for (const JointModel& j : model_->joints) {
    double* target = out + j.first_axis;
    if (j.muscle_group < 0) {
      for (int a = 0; a < j.axes; ++a)
        target[a] = command_to_target(0.0, j.lo[a], j.hi[a]);
      continue;
    }
    const AxisCommand cmd = command(
        j.muscle_group, x + static_cast<std::size_t>(j.muscle_group) * group_stride, node_stride);
    target[0] = command_to_target(cmd.axis1, j.lo[0], j.hi[0]);
    target[1] = command_to_target(cmd.axis2, j.lo[1], j.hi[1]);
  }
}

bool DmmController::load(const CompiledScenario& model, const v1::Genome& genome,
                         std::string& error) {
  model_ = &model;
  return groups_.load(model, genome, error);
}

void DmmController::targets(double t, double* out) const {
  const double x = std::sin(2.0 * std::numbers::pi * model_->control.signal_frequency * t);
  groups_.targets(&x, 0, 0, out);
}

void fixed_targets(const CompiledScenario& model, double* out) {
  for (const JointModel& j : model.joints) {
    for (int a = 0; a < j.axes; ++a)
      out[j.first_axis + a] = std::clamp(0.0, j.lo[a], j.hi[a]);
  }
}

}  // namespace sinew::worker
