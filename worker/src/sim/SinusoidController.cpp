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
  for (const SineDrive& d : drives)
    waves_.push_back({2.0 * std::numbers::pi * d.frequency, d.phase});
  return true;
}

void SinusoidController::targets(double t, double* out) const {
  for (std::size_t i = 0; i < waves_.size(); ++i) {
    const JointModel& j = model_->joints[i];
    double* target = out + j.first_axis;
    for (int a = 0; a < j.axes; ++a) {
      const double middle = 0.5 * (j.lo[a] + j.hi[a]);
      const double half = 0.5 * (j.hi[a] - j.lo[a]);
      const double wave = a == 0 ? std::sin(waves_[i].omega * t + waves_[i].phase) : 0.0;
      target[a] = middle + half * wave;
    }
  }
}

}  // namespace sinew::worker
