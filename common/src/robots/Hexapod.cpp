#include "sinew/common/robots/Hexapod.hpp"

#include "robots/Legged.hpp"
#include "sinew/common/robots/Robot.hpp"

namespace sinew {

v1::RobotDescription make_hexapod(const v1::HexapodConfig& cfg) {
  static constexpr robots::LegPlacement kLegs[] = {{"front_left", 1, 1},  {"front_right", 1, -1},
                                                   {"middle_left", 0, 1}, {"middle_right", 0, -1},
                                                   {"rear_left", -1, 1},  {"rear_right", -1, -1}};
  return robots::make_legged(robots::legged_body(cfg), kLegs);
}

namespace robots {
namespace {

v1::RobotDescription describe(const v1::RobotConfig& robot) {
  return make_hexapod(robot.hexapod());
}

}  // namespace

extern constinit const RobotKind kHexapod{
    .kind = v1::RobotConfig::kHexapod,
    .key = "hexapod",
    .name = "the hexapod",
    .describe = describe,
};

}  // namespace robots
}  // namespace sinew
