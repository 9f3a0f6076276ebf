#include "sinew/common/robots/Hexapod.hpp"

#include "robots/Legged.hpp"

namespace sinew {

v1::RobotDescription make_hexapod(const v1::HexapodConfig& cfg) {
  static constexpr robots::LegPlacement kLegs[] = {{"front_left", 1, 1},  {"front_right", 1, -1},
                                                   {"middle_left", 0, 1}, {"middle_right", 0, -1},
                                                   {"rear_left", -1, 1},  {"rear_right", -1, -1}};
  return robots::make_legged(robots::legged_body(cfg), kLegs);
}

}  // namespace sinew
