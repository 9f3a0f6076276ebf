#include "sinew/common/robots/Hexapod.hpp"

#include <numbers>
#include <string>

namespace sinew {
namespace {

void set(v1::Vec3* v, double x, double y, double z) {
  v->set_x(x);
  v->set_y(y);
  v->set_z(z);
}

}  // namespace

v1::RobotDescription make_hexapod(const v1::HexapodConfig& cfg) {
  v1::RobotDescription robot;
  const double r = cfg.leg_radius();
  const double upper = cfg.upper_leg_length();
  const double lower = cfg.lower_leg_length();
  const double clearance = 0.001;  // m, so no foot starts inside the ground
  const double hip_z = upper + lower + r + clearance;
  const double deg = std::numbers::pi / 180.0;

  auto* torso = robot.add_bodies();
  torso->set_name("torso");
  torso->set_shape(v1::Body::BOX);
  set(torso->mutable_size(), cfg.torso_length(), cfg.torso_width(), cfg.torso_height());
  torso->set_mass(cfg.torso_mass());
  set(torso->mutable_position(), 0, 0, hip_z);
  robot.set_torso("torso");

  struct Leg {
    const char* name;
    double sx;  // -1 rear, 0 middle, 1 front
    double sy;  // 1 left, -1 right
  };
  const Leg legs[] = {{"front_left", 1, 1},    {"front_right", 1, -1}, {"middle_left", 0, 1},
                      {"middle_right", 0, -1}, {"rear_left", -1, 1},   {"rear_right", -1, -1}};
  for (const auto& l : legs) {
    // Legs hang just outside the torso's sides so they do not start touching it.
    const double x = l.sx * (cfg.torso_length() / 2 - r);
    const double y = l.sy * (cfg.torso_width() / 2 + r);
    const std::string leg = l.name;

    auto* up = robot.add_bodies();
    up->set_name(leg + "_upper");
    up->set_shape(v1::Body::CAPSULE);
    set(up->mutable_size(), r, 0, upper);
    up->set_mass(cfg.upper_leg_mass());
    set(up->mutable_position(), x, y, hip_z - upper / 2);

    auto* low = robot.add_bodies();
    low->set_name(leg + "_lower");
    low->set_shape(v1::Body::CAPSULE);
    set(low->mutable_size(), r, 0, lower);
    low->set_mass(cfg.lower_leg_mass());
    set(low->mutable_position(), x, y, hip_z - upper - lower / 2);
    low->set_touch_sensor(true);

    auto add_joint = [&](const std::string& name, const std::string& parent,
                         const std::string& child, double z, double limit_deg) {
      auto* j = robot.add_joints();
      j->set_name(name);
      j->set_type(v1::Joint::UNIVERSAL);
      j->set_parent(parent);
      j->set_child(child);
      set(j->mutable_anchor(), x, y, z);
      set(j->mutable_axis1(), 0, 1, 0);
      set(j->mutable_axis2(), 1, 0, 0);
      j->set_lo1(-limit_deg * deg);
      j->set_hi1(limit_deg * deg);
      j->set_lo2(-limit_deg * deg);
      j->set_hi2(limit_deg * deg);
      j->set_max_force(cfg.max_force());
      j->set_max_speed(cfg.max_speed());
    };
    add_joint(leg + "_hip", "torso", leg + "_upper", hip_z, cfg.hip_limit_deg());
    add_joint(leg + "_knee", leg + "_upper", leg + "_lower", hip_z - upper, cfg.knee_limit_deg());
  }
  return robot;
}

}  // namespace sinew
