#include "sim/Recorder.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "sinew/common/Error.hpp"

namespace sinew::worker {
namespace {

constexpr double kMaxValues = 1e8;  // numbers a recording may reserve (800 MB)

void set_vec(v1::Vec3* v, const Vec3& a) {
  v->set_x(a[0]);
  v->set_y(a[1]);
  v->set_z(a[2]);
}

void describe_robot(const CompiledScenario& model, v1::Recording& out) {
  for (const BodyModel& b : model.bodies) {
    v1::Body* body = out.add_bodies();
    body->set_name(b.name);
    body->set_shape(b.shape);
    set_vec(body->mutable_size(), b.size);
    body->set_mass(b.mass);
    set_vec(body->mutable_position(), b.position);
    set_vec(body->mutable_z_axis(), b.z_axis);
    body->set_touch_sensor(b.touch_sensor >= 0);
    body->set_ground_contact(b.ground_contact);
    set_vec(body->mutable_mass_offset(), b.mass_offset);
  }
  for (const JointModel& j : model.joints) {
    v1::Joint* joint = out.add_joints();
    joint->set_name(j.name);
    joint->set_type(j.type);
    joint->set_parent(model.bodies[static_cast<std::size_t>(j.parent)].name);
    joint->set_child(model.bodies[static_cast<std::size_t>(j.child)].name);
    set_vec(joint->mutable_anchor(), j.anchor);
    set_vec(joint->mutable_axis1(), j.axis1);
    set_vec(joint->mutable_axis2(), j.axis2);
    for (int a = 0; a < j.axes; ++a)
      out.add_axes(j.axes == 1 ? j.name : j.name + "." + std::to_string(a + 1));
  }
  out.set_torso(static_cast<std::uint32_t>(model.torso));
  if (model.water.enabled) {
    v1::RecordedWater* w = out.mutable_water();
    w->set_surface(model.water.surface);
    w->set_flow(v1::FlowConfig::Kind_Name(model.water.flow));
  }
}

}  // namespace

Recorder::Recorder(const CompiledScenario& model, double rate_hz, World& world, v1::Recording& out)
    : model_(model), out_(out) {
  const ControlModel& c = model.control;
  const double per_sample = std::round(1.0 / (rate_hz * c.timestep));
  every_ = static_cast<int>(
      std::clamp(std::isfinite(per_sample) ? per_sample : 1.0, 1.0, static_cast<double>(c.steps)));
  out.Clear();
  out.set_format("sinew recording 1");
  out.set_sample_rate(rate_hz);
  out.set_sample_period(every_ * c.timestep);
  out.set_timestep(c.timestep);
  out.set_duration(c.steps * c.timestep);
  describe_robot(model, out);

  const int samples = c.steps / every_ + 2;  // 0, every, 2 every, ... and the last
  const int bodies = static_cast<int>(model.bodies.size());
  const double values =
      static_cast<double>(samples) * bodies * (8.0 + 3.0 * model.physics.max_contacts);
  if (values > kMaxValues) {
    throw Error("a recording of " + std::to_string(samples) + " samples of " +
                std::to_string(bodies) + " bodies is too large: lower the sample rate");
  }
  out.mutable_time()->Reserve(samples);
  out.mutable_poses()->Reserve(samples * bodies * 7);
  out.mutable_angles()->Reserve(samples * model.motor_axes);
  out.mutable_ground()->Reserve(samples * bodies);
  out.mutable_contact_counts()->Reserve(samples);
  out.mutable_contacts()->Reserve(samples * bodies * model.physics.max_contacts * 3);
  if (model.water.enabled)
    out.mutable_flow()->Reserve(samples * 3);
  angles_.assign(static_cast<std::size_t>(model.motor_axes), 0.0);
  world.record_ground_contacts();
}

void Recorder::sample(int k, const World& world) {
  if (k % every_ != 0 && k != model_.control.steps)
    return;
  const double t = k * model_.control.timestep;
  out_.add_time(t);
  double pose[7];
  const int bodies = static_cast<int>(model_.bodies.size());
  for (int b = 0; b < bodies; ++b) {
    world.pose(b, pose);
    for (const double v : pose)
      out_.add_poses(v);
  }
  world.read_angles(angles_.data());
  for (const double a : angles_)
    out_.add_angles(a);
  const std::uint8_t* grounded = world.grounded();
  for (int b = 0; b < bodies; ++b)
    out_.add_ground(grounded[b]);
  const std::vector<double>& points = world.ground_points();
  out_.add_contact_counts(static_cast<std::uint32_t>(points.size() / 3));
  for (const double p : points)
    out_.add_contacts(p);
  if (model_.water.enabled) {
    for (const double v : flow_velocity(model_.water, t))
      out_.add_flow(v);
  }
}

}  // namespace sinew::worker
