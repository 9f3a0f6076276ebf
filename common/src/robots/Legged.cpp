#include "robots/Legged.hpp"

#include <numbers>
#include <string>

namespace sinew::robots {

v1::RobotDescription make_legged(const LeggedBody& b, std::span<const LegPlacement> legs) {
  v1::RobotDescription robot;
  const double r = b.leg_radius;
  const double upper = b.upper_leg_length;
  const double lower = b.lower_leg_length;
  const double clearance = 0.001;  // m, so no foot starts inside the ground
  const double hip_z = upper + lower + r + clearance;
  const double deg = std::numbers::pi / 180.0;

  auto* torso = robot.add_bodies();
  torso->set_name("torso");
  torso->set_shape(v1::Body::BOX);
  set(torso->mutable_size(), b.torso_length, b.torso_width, b.torso_height);
  torso->set_mass(b.torso_mass);
  set(torso->mutable_position(), 0, 0, hip_z);
  robot.set_torso("torso");

  for (const auto& l : legs) {
    // Legs hang just outside the torso's sides so they do not start touching it.
    const double x = l.sx * (b.torso_length / 2 - r);
    const double y = l.sy * (b.torso_width / 2 + r);
    const std::string leg = l.name;

    auto* up = robot.add_bodies();
    up->set_name(leg + "_upper");
    up->set_shape(v1::Body::CAPSULE);
    set(up->mutable_size(), r, 0, upper);
    up->set_mass(b.upper_leg_mass);
    set(up->mutable_position(), x, y, hip_z - upper / 2);

    auto* low = robot.add_bodies();
    low->set_name(leg + "_lower");
    low->set_shape(v1::Body::CAPSULE);
    set(low->mutable_size(), r, 0, lower);
    low->set_mass(b.lower_leg_mass);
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
      j->set_max_force(b.max_force);
      j->set_max_speed(b.max_speed);
    };
    add_joint(leg + "_hip", "torso", leg + "_upper", hip_z, b.hip_limit_deg);
    add_joint(leg + "_knee", leg + "_upper", leg + "_lower", hip_z - upper, b.knee_limit_deg);
  }
  return robot;
}

}  // namespace sinew::robots
