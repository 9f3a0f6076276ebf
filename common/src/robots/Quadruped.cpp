#include "sinew/common/robots/Quadruped.hpp"

#include "robots/Legged.hpp"
#include "sinew/common/robots/Robot.hpp"

namespace sinew {

v1::RobotDescription make_quadruped(const v1::QuadrupedConfig& cfg) {
  static constexpr robots::LegPlacement kLegs[] = {
      {"front_left", 1, 1}, {"front_right", 1, -1}, {"rear_left", -1, 1}, {"rear_right", -1, -1}};
  return robots::make_legged(robots::legged_body(cfg), kLegs);
}

namespace robots {
namespace {

v1::RobotDescription describe(const v1::RobotConfig& robot) {
  return make_quadruped(robot.quadruped());
}

}  // namespace

extern constinit const RobotKind kQuadruped{
    .kind = v1::RobotConfig::kQuadruped,
    .key = "quadruped",
    .name = "the quadruped",
    .describe = describe,
};

}  // namespace robots
}  // namespace sinew
