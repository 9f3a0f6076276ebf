#pragma once

// The mutable half of the model/data split: one ODE world per evaluation,
// built from a CompiledScenario in a fixed order and destroyed with it. Each
// method is one stage of the step loop; none allocates or logs.

#include <ode/ode.h>

#include <cstdint>
#include <vector>

#include "sim/Model.hpp"

namespace sinew::worker {

// Why a state is not trusted any more (see World::find_blowup).
struct Blowup {
  enum Kind { NONE, NON_FINITE, SPEED, ANGULAR_SPEED, DISTANCE };
  Kind kind = NONE;
  int body = -1;       // index of the first offending body
  double value = 0.0;  // the offending magnitude (m/s, rad/s, m)
  explicit operator bool() const { return kind != NONE; }
};

class World {
 public:
  // Builds the world: settings, ground plane, bodies, then joints, in
  // description order. The caller has seeded ODE's RNG already.
  explicit World(const CompiledScenario& model);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // First body whose state is non-finite or beyond the blow-up limits.
  // Call before collision: a blown-up state must never reach the collider.
  Blowup find_blowup() const;

  // Joint angles, rad, one per motor axis (model.motor_axes).
  void read_angles(double* angles) const;

  // Turns each driven hinge (servo, not passive or velocity) to its target
  // (rad, one per motor axis, clamped to its limits) by rotating the
  // bodies on its child side about its axis, parents first; at rest. Call
  // before the first step.
  void pose(const double* targets);

  // Velocity servo on every motor axis: speed (target - angle) / control
  // period, within +-max_speed, under the joint's max_force.
  void actuate(const double* targets, const double* angles);

  // In water (model.water.enabled): buoyancy, the added mass's weight
  // compensation and each body's drag for the step starting at time t (s),
  // as forces for the next step(). Nothing on land.
  void apply_water(double t);

  // Contacts for this step; also sets touch() for sensor bodies.
  void collide();
  // One physics step, then the contacts are dropped.
  void step();

  // m: the largest gap between a joint's anchor on its two bodies.
  double joint_error() const;

  Vec3 position(int body) const;
  // m, world frame: the mass-weighted mean of the bodies' centres.
  Vec3 centre_of_mass() const;
  // z component of the body's local z axis in the world frame.
  double up(int body) const;
  // One flag per touch sensor: 1 if it touched the ground in the last collide().
  const std::uint8_t* touch() const { return touch_.data(); }
  // Contact points created by the last collide().
  int contacts() const { return contact_count_; }

  // A body's pose: centre of mass x, y, z (m, world) and its orientation
  // as a unit quaternion w, x, y, z, into out[0..6].
  void pose(int body, double* out) const;
  // For recordings (sim/Recorder.hpp): from the next collide() on, also
  // note which bodies touch the ground and where (buffers sized here; off,
  // collide() does nothing more than before).
  void record_ground_contacts();
  // One flag per body: 1 if it touched the ground in the last collide().
  const std::uint8_t* grounded() const { return grounded_.data(); }
  // x, y, z (m, world) of each ground contact point of the last collide().
  const std::vector<double>& ground_points() const { return ground_points_; }

 private:
  static void near_callback(void* data, dGeomID a, dGeomID b);
  void contact(dGeomID a, dGeomID b);
  void note_ground_contacts(dGeomID body_geom, int n);
  const BodyModel* body_of(dGeomID g) const;  // nullptr for the ground

  const CompiledScenario& model_;
  dWorldID world_ = nullptr;
  dSpaceID space_ = nullptr;
  dJointGroupID contact_group_ = nullptr;
  dGeomID ground_ = nullptr;
  dSurfaceParameters surface_{};
  std::vector<dBodyID> bodies_;
  std::vector<dGeomID> geoms_;  // one per body
  std::vector<dJointID> joints_;
  std::vector<dContact> contacts_;      // max_contacts scratch for dCollide
  std::vector<std::uint8_t> touch_;     // one per touch sensor
  int contact_count_ = 0;               // contact points of the last collide()
  bool recording_ = false;              // record_ground_contacts() was called
  std::vector<std::uint8_t> grounded_;  // one per body, when recording
  std::vector<double> ground_points_;   // when recording: at most bodies x max_contacts
};

}  // namespace sinew::worker
