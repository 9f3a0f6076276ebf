#pragma once

#include "sinew/v1/config.pb.h"
#include "sinew/v1/robot.pb.h"

namespace sinew {

// The chapter 7 hexapod as a description: a box torso standing on six
// straight legs, three on each side (front, middle, rear), each an upper and
// a lower capsule, with a 2-DOF universal joint at the hip (torso-upper) and
// the knee (upper-lower). Axis 1 of each joint is the lateral (y) axis, so it
// swings the leg fore and aft; axis 2 is the longitudinal (x) axis, moving
// the leg out from the body. Joints are in the order front-left,
// front-right, middle-left, middle-right, rear-left, rear-right, hip before
// knee; that is also the muscle-group order. The lower legs carry the touch
// sensors. At t = 0 the legs hang straight down just outside the torso's
// sides with the feet 1 mm above the ground. docs/physics.md gives the
// default dimensions and why they were chosen.
v1::RobotDescription make_hexapod(const v1::HexapodConfig& cfg);

}  // namespace sinew
