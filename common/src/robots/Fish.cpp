#include "sinew/common/robots/Fish.hpp"

#include <numbers>

#include "robots/Legged.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/robots/Robot.hpp"

namespace sinew {

using robots::add_box;
using robots::set;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGap = 0.002;  // m between a flipper's root and the body's side

v1::Joint* add_hinge(v1::RobotDescription& robot, const char* name, const char* child, double x,
                     double y, double z, double ax, double ay, double az) {
  auto* j = robot.add_joints();
  j->set_name(name);
  j->set_type(v1::Joint::HINGE);
  j->set_parent("body");
  j->set_child(child);
  set(j->mutable_anchor(), x, y, z);
  set(j->mutable_axis1(), ax, ay, az);
  return j;
}

}  // namespace

v1::RobotDescription make_fish(const v1::FishConfig& cfg) {
  const double r = cfg.body_diameter() / 2;
  const double cylinder = cfg.body_length() - cfg.body_diameter();
  if (cylinder < 0) {
    throw ConfigError("scenario.robot.fish.body_length: must be at least body_diameter (" +
                      std::to_string(cfg.body_diameter()) + " m)");
  }
  const double h = cfg.start_height();
  const double rho = cfg.density();
  const double span = cfg.fin_length();
  const double chord = cfg.fin_width();
  const double t = cfg.fin_thickness();
  v1::RobotDescription robot;

  auto* body = robot.add_bodies();
  body->set_name("body");
  body->set_shape(v1::Body::CAPSULE);
  set(body->mutable_size(), r, 0, cylinder);
  body->set_mass(rho * (kPi * r * r * cylinder + 4.0 / 3.0 * kPi * r * r * r));
  set(body->mutable_position(), 0, 0, h);
  set(body->mutable_z_axis(), 1, 0, 0);

  const double root = r + kGap;  // y of a flipper's root
  add_box(robot, "flipper_left", chord, span, t, -chord / 2, root + span / 2, h, rho);
  add_box(robot, "flipper_right", chord, span, t, -chord / 2, -(root + span / 2), h, rho);
  const double tail = -cfg.body_length() / 2;
  add_box(robot, "caudal", span, t, chord, tail - span / 2, 0, h, rho);
  robot.set_torso("body");
  robot.set_self_collision(false);

  for (const auto& [name, y] :
       {std::pair{"flipper_left", root}, std::pair{"flipper_right", -root}}) {
    auto* j = add_hinge(robot, name, name, 0, y, h, 0, 1, 0);
    j->set_drive(v1::Joint::VELOCITY);
    j->set_max_speed(cfg.flipper_max_speed());
    j->set_max_force(cfg.max_force());
  }
  auto* caudal = add_hinge(robot, "caudal", "caudal", tail, 0, h, 0, 0, 1);
  const double limit = cfg.caudal_limit_deg() * kPi / 180.0;
  caudal->set_lo1(-limit);
  caudal->set_hi1(limit);
  caudal->set_max_speed(cfg.caudal_max_speed());
  caudal->set_max_force(cfg.max_force());
  return robot;
}

namespace robots {
namespace {

v1::RobotDescription describe(const v1::RobotConfig& robot) {
  return make_fish(robot.fish());
}

}  // namespace

extern constinit const RobotKind kFish{
    .kind = v1::RobotConfig::kFish,
    .key = "fish",
    .name = "the fish",
    .describe = describe,
};

}  // namespace robots
}  // namespace sinew
