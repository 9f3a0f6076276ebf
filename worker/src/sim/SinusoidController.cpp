#include "sim/SinusoidController.hpp"

#include <cmath>
#include <numbers>

namespace sinew::worker {

bool SinusoidController::load(const CompiledScenario& model, const std::vector<SineDrive>& drives,
                              std::string& error) {
  model_ = &model;
  if (drives.size() != model.joints.size()) {
    error = "the sinusoid controller has " + std::to_string(drives.size()) + " drives for " +
            std::to_string(model.joints.size()) + " joints";
    return false;
  }
  waves_.clear();
  for (std::size_t i = 0; i < drives.size(); ++i) {
    const SineDrive& d = drives[i];
    const JointModel& j = model.joints[i];
    // Axis 1 sweeps the drive's range, or the joint's whole range.
    const double lo = std::isnan(d.low) ? j.lo[0] : d.low;
    const double hi = std::isnan(d.high) ? j.hi[0] : d.high;
    waves_.push_back(
        {2.0 * std::numbers::pi * d.frequency, d.phase, 0.5 * (lo + hi), 0.5 * (hi - lo)});
  }
  return true;
}

void SinusoidController::targets(double t, double* out) const {
  for (std::size_t i = 0; i < waves_.size(); ++i) {
    const JointModel& j = model_->joints[i];
    double* target = out + j.first_axis;
    if (j.axes == 0)
      continue;
    target[0] = waves_[i].middle + waves_[i].half * std::sin(waves_[i].omega * t + waves_[i].phase);
    if (j.axes == 2)
      target[1] = 0.5 * (j.lo[1] + j.hi[1]);
  }
}

}  // namespace sinew::worker
