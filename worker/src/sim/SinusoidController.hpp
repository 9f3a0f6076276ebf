#pragma once

// The chapters 4 and 5 controller: each driven joint follows its own
// sinusoid over its range (or the drive's own range inside it), target =
// middle + half range x sin(2 pi f t + phase), with the frequency and phase
// the robot's module derived from the genome (a RobotPass's drives,
// common/robots/Robot.hpp).

#include <string>
#include <vector>

#include "sim/Model.hpp"
#include "sinew/common/robots/Robot.hpp"  // SineDrive

namespace sinew::worker {

class SinusoidController {
 public:
  // One drive per joint of `model`, in joint order, each sweeping its
  // range (or its joint's). False with `error` set if the counts differ.
  bool load(const CompiledScenario& model, const std::vector<SineDrive>& drives,
            std::string& error);

  // Servo targets (rad, one per motor axis) at time t (s). A universal
  // joint's second axis holds the middle of its range.
  void targets(double t, double* out) const;

 private:
  struct Wave {
    double omega = 0.0;   // rad/s
    double phase = 0.0;   // rad
    double middle = 0.0;  // rad, axis 1's
    double half = 0.0;    // rad, half axis 1's swing
  };
  const CompiledScenario* model_ = nullptr;
  std::vector<Wave> waves_;  // per joint
};

}  // namespace sinew::worker
