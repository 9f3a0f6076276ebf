#pragma once

#include "sinew/v1/config.pb.h"
#include "sinew/v1/robot.pb.h"

namespace sinew {

// The chapter 3 fish as a description (SI, x forward, z up). Bodies:
//   body          a capsule along x, body_length long overall (caps included)
//                 and body_diameter thick, its axis at start_height;
//   flipper_left  a plate fin_width (chord, x) x fin_length (span, y) x
//                 fin_thickness (z) whose span starts 2 mm off the body's
//                 side at +y; its chord lies behind its hinge, so turning the
//                 hinge sweeps its face through the water;
//   flipper_right the same at -y;
//   caudal        a plate fin_length (x) x fin_thickness (y) x fin_width (z)
//                 behind the body, on a vertical hinge at the body's tail.
// Joints, in controller order (the network's outputs): flipper_left and
// flipper_right, hinges along y driven by velocity (continuous rotation, no
// stops, +-flipper_max_speed), then caudal, a hinge along z driven to a
// position within +-caudal_limit_deg. Every part's mass is density x its
// volume; the torso is the body; the parts do not collide with each other.
// Throws ConfigError if body_length is below body_diameter.
v1::RobotDescription make_fish(const v1::FishConfig& cfg);

}  // namespace sinew
