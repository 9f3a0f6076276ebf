#include "sinew/common/robots/Worm.hpp"

#include <numbers>
#include <string>

#include "robots/Legged.hpp"
#include "sinew/common/robots/Robot.hpp"

namespace sinew {

using robots::set;

double worm_max_force(const v1::WormConfig& cfg) {
  return cfg.strength() * cfg.mass() * kWormStrengthGravity * cfg.length() / 8.0;
}

v1::RobotDescription make_worm(const v1::WormConfig& cfg) {
  v1::RobotDescription robot;
  const int joints = cfg.joints();
  const int segments = joints + 1;
  const double length = cfg.length() / segments;
  const double mass = cfg.mass() / segments;
  const double clearance = 0.001;  // m, so no segment starts inside the ground
  const double z = cfg.height() / 2 + clearance;
  const double limit = cfg.limit_deg() * std::numbers::pi / 180.0;
  const double max_force = worm_max_force(cfg);
  // Segment i spans x in [front - (i + 1) length, front - i length].
  const double front = cfg.length() / 2;

  for (int i = 0; i < segments; ++i) {
    auto* s = robot.add_bodies();
    s->set_name("segment_" + std::to_string(i));
    s->set_shape(v1::Body::BOX);
    set(s->mutable_size(), length, cfg.width(), cfg.height());
    s->set_mass(mass);
    set(s->mutable_position(), front - (i + 0.5) * length, 0, z);
    s->set_touch_sensor(true);
  }
  robot.set_torso("segment_" + std::to_string(joints / 2));
  robot.set_self_collision(false);

  for (int i = 0; i < joints; ++i) {
    auto* j = robot.add_joints();
    j->set_name("joint_" + std::to_string(i));
    j->set_type(v1::Joint::UNIVERSAL);
    j->set_parent("segment_" + std::to_string(i));
    j->set_child("segment_" + std::to_string(i + 1));
    set(j->mutable_anchor(), front - (i + 1) * length, 0, z);
    set(j->mutable_axis1(), 0, 1, 0);
    set(j->mutable_axis2(), 0, 0, 1);
    j->set_lo1(-limit);
    j->set_hi1(limit);
    j->set_lo2(-limit);
    j->set_hi2(limit);
    j->set_max_force(max_force);
    j->set_max_speed(cfg.max_speed());
  }
  return robot;
}

namespace robots {
namespace {

v1::RobotDescription describe(const v1::RobotConfig& robot) {
  return make_worm(robot.worm());
}

}  // namespace

extern constinit const RobotKind kWorm{
    .kind = v1::RobotConfig::kWorm,
    .key = "worm",
    .name = "the worm",
    .describe = describe,
};

}  // namespace robots
}  // namespace sinew
