#include "sinew/common/robots/Quadruped.hpp"

#include "robots/Legged.hpp"

namespace sinew {

v1::RobotDescription make_quadruped(const v1::QuadrupedConfig& cfg) {
  static constexpr robots::LegPlacement kLegs[] = {
      {"front_left", 1, 1}, {"front_right", 1, -1}, {"rear_left", -1, 1}, {"rear_right", -1, -1}};
  return robots::make_legged(robots::legged_body(cfg), kLegs);
}

}  // namespace sinew
