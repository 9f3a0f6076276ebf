#pragma once

#include "sinew/v1/config.pb.h"
#include "sinew/v1/robot.pb.h"

namespace sinew {

// The chapter 6 quadruped as a description: a box torso standing on four
// straight legs, each an upper and a lower capsule, with a 2-DOF universal
// joint at the hip (torso-upper) and the knee (upper-lower). Axis 1 of each
// joint is the lateral (y) axis, so it swings the leg fore and aft; axis 2 is
// the longitudinal (x) axis, moving the leg out from the body. Joints are in
// the order front-left, front-right, rear-left, rear-right, hip before knee;
// the lower legs carry the touch sensors. At t = 0 the legs hang straight
// down with the feet 1 mm above the ground, so nothing starts interpenetrating.
// docs/physics.md gives the default dimensions and why they were chosen.
v1::RobotDescription make_quadruped(const v1::QuadrupedConfig& cfg);

}  // namespace sinew
