#pragma once

// A robot from a URDF file (the robot description of ROS and most robotics
// tools), as an ordinary v1::RobotDescription (docs/urdf.md): links with a
// box, cylinder or sphere collision shape become bodies, revolute joints
// position-servo hinges (limit lower/upper, effort and velocity become
// lo1/hi1, max_force and max_speed), continuous joints velocity-driven
// hinges, fixed joints fixed joints, and two revolute joints through a link
// without a collision shape, at one point, a universal joint (the DMM's
// muscle group). The library sinew_urdf (liburdfdom) is apart from
// sinew_common, so that only what reads URDF links it.

#include <filesystem>

#include "sinew/v1/robot.pb.h"

namespace sinew {

struct UrdfOptions {
  // Lift the robot so that its lowest point is on the ground (z = 0); false:
  // the URDF's frame is the world's, its root link's origin at the world's.
  bool on_ground = true;
  // Whether bodies not joined to each other collide (URDF collision shapes
  // commonly overlap where links meet: false).
  bool self_collision = false;
};

// Throws ConfigError naming the file and the element (link or joint) it
// cannot map, or what urdfdom could not parse.
v1::RobotDescription robot_from_urdf(const std::filesystem::path& file,
                                     const UrdfOptions& options = {});

}  // namespace sinew
