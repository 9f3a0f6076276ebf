#pragma once

// Records an evaluation for its replay (docs/report.md, "Replay"): the pose
// of every body, the joint angles and the ground contacts at a sample rate,
// into a v1::Recording. Everything is sized when the recorder is made, so
// sampling allocates nothing; an evaluation that records nothing has no
// recorder at all.

#include <vector>

#include "sim/Model.hpp"
#include "sim/World.hpp"
#include "sinew/v1/replay.pb.h"

namespace sinew::worker {

class Recorder {
 public:
  // Clears `out` and fills in the robot as built (bodies, joints, water);
  // samples every round(1 / (rate_hz x timestep)) physics steps (at least
  // one), the first and the last step always. Turns on the world's ground
  // contact notes.
  Recorder(const CompiledScenario& model, double rate_hz, World& world, v1::Recording& out);

  // The state after physics step k (0: the start), if k is a sample.
  void sample(int k, const World& world);

 private:
  const CompiledScenario& model_;
  v1::Recording& out_;
  int every_ = 1;
  std::vector<double> angles_;  // motor axes
};

}  // namespace sinew::worker
