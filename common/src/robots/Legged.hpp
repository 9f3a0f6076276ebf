#pragma once

// Private to the robot generators: the build shared by the legged robots.

#include <span>
#include <string>

#include "sinew/v1/robot.pb.h"

namespace sinew::robots {

inline void set(v1::Vec3* v, double x, double y, double z) {
  v->set_x(x);
  v->set_y(y);
  v->set_z(z);
}

// A box of size (sx, sy, sz) m centred at (x, y, z), of the density's mass (kg/m^3).
inline v1::Body* add_box(v1::RobotDescription& robot, const std::string& name, double sx, double sy,
                         double sz, double x, double y, double z, double density) {
  auto* b = robot.add_bodies();
  b->set_name(name);
  b->set_shape(v1::Body::BOX);
  set(b->mutable_size(), sx, sy, sz);
  b->set_mass(density * sx * sy * sz);
  set(b->mutable_position(), x, y, z);
  return b;
}

// A box torso on straight two-segment legs (SI; limits in degrees).
struct LeggedBody {
  double torso_length, torso_width, torso_height, torso_mass;
  double leg_radius, upper_leg_length, lower_leg_length, upper_leg_mass, lower_leg_mass;
  double hip_limit_deg, knee_limit_deg, max_force, max_speed;
};

// The same fields from a QuadrupedConfig or a HexapodConfig.
template <typename Config>
LeggedBody legged_body(const Config& c) {
  return {c.torso_length(),   c.torso_width(),      c.torso_height(),     c.torso_mass(),
          c.leg_radius(),     c.upper_leg_length(), c.lower_leg_length(), c.upper_leg_mass(),
          c.lower_leg_mass(), c.hip_limit_deg(),    c.knee_limit_deg(),   c.max_force(),
          c.max_speed()};
}

struct LegPlacement {
  const char* name;
  double sx;  // 1 front corner, 0 middle, -1 rear corner
  double sy;  // 1 left, -1 right
};

// The torso, then per leg in the order given: upper and lower capsules (the
// lower one carries a touch sensor) and universal joints at the hip and the
// knee, axis 1 along y (fore and aft), axis 2 along x (out from the body).
// The legs hang just outside the torso's sides; the feet start 1 mm above
// the ground.
v1::RobotDescription make_legged(const LeggedBody& body, std::span<const LegPlacement> legs);

}  // namespace sinew::robots
