#pragma once

#include "sinew/v1/config.pb.h"
#include "sinew/v1/robot.pb.h"

namespace sinew {

// Standard gravity used by the worm's strength rule (m/s^2).
inline constexpr double kWormStrengthGravity = 9.81;

// The maximum torque per joint axis of a worm: strength x mass x g x length
// / 8. The torque mass x g x length / 8 lifts half the worm (mass / 2, its
// centre of mass length / 4 away) about a joint at its middle, the heaviest
// part any joint ever has to move while the rest lies on the ground.
double worm_max_force(const v1::WormConfig& cfg);

// The chapter 8 worm as a description: a box of length x width x height
// (x forward) and the total mass, cut into joints + 1 equal segments lying
// end to end on the ground (1 mm above it at t = 0). Neighbouring segments
// are joined at the centre of their common face by a 2-DOF universal joint:
// axis 1 is the world y axis (the worm bends up and down), axis 2 the world
// z axis (it bends sideways); both are perpendicular to the long axis. Segments
// and joints run from the front (segment 0, at +x) to the rear; joint i joins
// segment i (parent) and segment i + 1. Every segment carries a
// touch sensor, segments do not collide with each other (self_collision is
// false), and the torso, whose displacement is scored, is segment joints / 2
// (the middle one for an even joint count).
v1::RobotDescription make_worm(const v1::WormConfig& cfg);

}  // namespace sinew
