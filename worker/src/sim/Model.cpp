#include "sim/Model.hpp"

#include <cmath>
#include <numbers>
#include <unordered_map>

#include "sinew/common/Error.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/robots/Robot.hpp"

namespace sinew::worker {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMinSize = 1e-5;  // m

bool finite(const Vec3& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

double norm(const Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

Vec3 to_vec(const v1::Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw ConfigError("scenario." + path + ": " + what);
}

Vec3 unit_axis(const v1::Vec3& axis, const std::string& path) {
  Vec3 a = to_vec(axis);
  const double n = norm(a);
  if (!finite(a) || !(n > 1e-9))
    fail(path, "an axis must be a finite non-zero vector");
  for (double& c : a)
    c /= n;
  return a;
}

void check_finite(double value, const std::string& path) {
  if (!std::isfinite(value))
    fail(path, "must be a finite number");
}

// Universal joint angles wrap at +-pi, which would flip the servo's sign:
// keep every stop (the limit plus kStopMargin) strictly inside.
void check_limits(double lo, double hi, const std::string& path) {
  check_finite(lo, path);
  check_finite(hi, path);
  if (!(lo < hi))
    fail(path, "the lower limit must be below the upper limit");
  if (!(lo - kStopMargin > -kPi && hi + kStopMargin < kPi))
    fail(path, "limits must lie strictly inside (-pi + 0.05, pi - 0.05) rad");
}

BodyModel compile_body(const v1::Body& b, const std::string& path) {
  BodyModel m;
  m.name = b.name();
  m.shape = b.shape();
  m.size = to_vec(b.size());
  m.mass = b.mass();
  m.position = to_vec(b.position());
  if (!finite(m.size) || !finite(m.position) || !std::isfinite(m.mass)) {
    fail(path, "sizes, mass and position must be finite");
  }
  // Far outside these, ODE's inertia checks (assertions that abort) can fail.
  if (!(m.mass >= 1e-9 && m.mass <= 1e9))
    fail(path + ".mass", "must be within 1e-9..1e9 kg");
  for (double d : m.size) {
    if (d > 1e5)
      fail(path + ".size", "dimensions must be at most 1e5 m");
  }
  switch (m.shape) {
    case v1::Body::BOX:
      if (!(m.size[0] >= kMinSize && m.size[1] >= kMinSize && m.size[2] >= kMinSize)) {
        fail(path + ".size", "a box needs three extents of at least 1e-5 m");
      }
      break;
    case v1::Body::CAPSULE:
      if (!(m.size[0] >= kMinSize && m.size[2] >= 0)) {
        fail(path + ".size",
             "a capsule needs a radius (x) of at least 1e-5 m and a length (z) >= 0");
      }
      break;
    case v1::Body::SPHERE:
      if (!(m.size[0] >= kMinSize))
        fail(path + ".size", "a sphere needs a radius (x) of at least 1e-5 m");
      break;
  }
  m.ground_contact = b.ground_contact();
  m.friction = b.friction();
  if (!std::isfinite(m.friction))
    fail(path + ".friction", "must be finite");
  m.mass_offset = to_vec(b.mass_offset());
  if (!finite(m.mass_offset))
    fail(path + ".mass_offset", "must be finite");
  if (b.has_z_axis()) {
    const Vec3 z = to_vec(b.z_axis());
    if (!finite(z))
      fail(path + ".z_axis", "must be finite");
    const double n = norm(z);
    if (n > 1e-12) {
      m.z_axis = {z[0] / n, z[1] / n, z[2] / n};
      // An axis already along +z needs no rotation; skipping it keeps the
      // body's frame exactly the world's.
      m.rotated = !(m.z_axis[0] == 0 && m.z_axis[1] == 0 && m.z_axis[2] > 0);
    }
  }
  return m;
}

neat::Network::Options network_options(const v1::NeatNetworkConfig& config,
                                       const std::string& path) {
  check_finite(config.bias(), path + ".bias");
  return {config.mode(), config.bias()};
}

std::shared_ptr<const CompiledScenario> compile_task(const v1::ScenarioConfig& scenario) {
  if (scenario.robot().kind_case() != v1::RobotConfig::KIND_NOT_SET)
    fail("robot", "a benchmark task (scenario.task) has no robot");
  if (scenario.controller().kind_case() != v1::ControllerConfig::KIND_NOT_SET)
    fail("controller", "a benchmark task (scenario.task) has no controller");
  auto out = std::make_shared<CompiledScenario>();
  out->is_task = true;
  TaskModel& t = out->task;
  if (scenario.task().max_steps() < 1)
    fail("task.max_steps", "must be at least 1");
  t.rules = tasks::task_rules(scenario.task());
  if (const char* key = xor_only_key_set(scenario.task()))
    fail(std::string("task.") + key, "only the xor task uses it");
  t.options = network_options(scenario.task().network(), "task.network");
  t.shape = network_shape(scenario);
  return out;
}

// The controller half of the model: DMM or network, with their counts.
void compile_controller(const v1::ScenarioConfig& scenario, CompiledScenario& out) {
  ControlModel& c = out.control;
  const auto& controller = scenario.controller();
  if (controller.has_dmm()) {
    c.kind = ControllerKind::kDmm;
    c.signal_frequency = controller.dmm().signal_frequency();
    check_finite(c.signal_frequency, "controller.dmm.signal_frequency");
    c.nodes_per_group = controller.dmm().nodes_per_group();
    c.activation = controller.dmm().activation();
    if (c.nodes_per_group < 1)
      fail("controller.dmm.nodes_per_group", "must be at least 1");
  } else if (controller.has_network()) {
    const auto& net = controller.network();
    c.kind = ControllerKind::kNetwork;
    c.signal_frequency = net.signal_frequency();
    check_finite(c.signal_frequency, "controller.network.signal_frequency");
    c.nodes_per_group = net.dmm().nodes_per_group();
    c.activation = net.dmm().activation();
    if (c.nodes_per_group < 1)
      fail("controller.network.dmm.nodes_per_group", "must be at least 1");
    NetworkModel& n = out.network;
    n.mapping = net.mapping();
    n.options = network_options(net.network(), "controller.network.network");
    n.shape = network_shape(scenario);
    n.position_range = net.sensors().position_range();
    if (!(n.position_range > 0) || !std::isfinite(n.position_range))
      fail("controller.network.sensors.position_range", "must be positive");
    n.servo_output = net.servo_output();
    n.servo_frequency = net.servo_frequency();
    if (n.servo_output != v1::NetworkControllerConfig::TARGET &&
        n.mapping != v1::NetworkControllerConfig::ANN)
      fail("controller.network.servo_output",
           "an oscillation (amplitude or swing) needs mapping ann: sc and ic drive DMM groups");
    if (!(n.servo_frequency > 0) || !std::isfinite(n.servo_frequency))
      fail("controller.network.servo_frequency", "must be positive");
  } else if (controller.has_sinusoid()) {
    c.kind = ControllerKind::kSinusoid;  // the drives come from the robot's GenomeShape
  } else {
    fail("controller", "needs a controller: dmm, network or sinusoid");
  }
  // Counts the genes and, for dmm, sc and ic, checks there is a 2-DOF joint.
  c.genes = static_cast<int>(gene_layout(scenario).genes.size());
}

void compile_station(const v1::ScenarioConfig& scenario, CompiledScenario& out) {
  StationModel& st = out.station;
  st.enabled = scenario.objective() == v1::ScenarioConfig::STATION_KEEPING;
  if (!st.enabled)
    return;
  const auto& cfg = scenario.station_keeping();
  st.station = to_vec(cfg.station());
  st.reward_radius = cfg.reward_radius();
  if (!finite(st.station))
    fail("station_keeping.station", "must be finite");
  if (!(st.reward_radius > 0) || !std::isfinite(st.reward_radius))
    fail("station_keeping.reward_radius", "must be positive");
  st.schedule = station_schedule(scenario);
}

JointModel compile_joint(const v1::Joint& j, const std::unordered_map<std::string, int>& index,
                         const std::string& path, int& motor_axes, int& groups) {
  JointModel m;
  m.name = j.name();
  m.type = j.type();
  m.parent = index.at(j.parent());
  m.child = index.at(j.child());
  m.anchor = to_vec(j.anchor());
  if (!finite(m.anchor))
    fail(path + ".anchor", "must be finite");
  m.first_axis = motor_axes;
  if (m.type == v1::Joint::FIXED) {
    m.axes = 0;  // welded where the bodies were placed: no axis, no motor
    return m;
  }
  m.axis1 = unit_axis(j.axis1(), path + ".axis1");
  m.axes = m.type == v1::Joint::UNIVERSAL ? 2 : 1;
  motor_axes += m.axes;
  m.velocity = j.drive() == v1::Joint::VELOCITY;
  m.passive = j.drive() == v1::Joint::PASSIVE;
  if ((m.velocity || m.passive) && m.type != v1::Joint::HINGE)
    fail(path + ".drive", "velocity and passive drives are for hinges only");
  if (m.velocity) {
    check_finite(j.max_speed(), path + ".max_speed");
    m.lo[0] = -j.max_speed();
    m.hi[0] = j.max_speed();
  } else {
    check_limits(j.lo1(), j.hi1(), path + ".lo1/hi1");
    m.lo[0] = j.lo1();
    m.hi[0] = j.hi1();
  }
  if (m.type == v1::Joint::UNIVERSAL) {
    m.axis2 = unit_axis(j.axis2(), path + ".axis2");
    const double dot = m.axis1[0] * m.axis2[0] + m.axis1[1] * m.axis2[1] + m.axis1[2] * m.axis2[2];
    if (std::abs(dot) > 0.99)
      fail(path, "axis1 and axis2 must not be (nearly) parallel");
    check_limits(j.lo2(), j.hi2(), path + ".lo2/hi2");
    m.lo[1] = j.lo2();
    m.hi[1] = j.hi2();
    m.muscle_group = groups++;
  }
  m.max_force = j.max_force();
  m.max_speed = j.max_speed();
  check_finite(m.max_force, path + ".max_force");
  check_finite(m.max_speed, path + ".max_speed");
  if (m.max_force < 0 || m.max_speed < 0)
    fail(path, "max_force and max_speed must be >= 0");
  return m;
}

// A robot shaped by its genome: its nominal shape, and what evaluate()
// needs to rebuild it per genome.
void compile_genome_shape(const RobotKind& kind, const v1::ScenarioConfig& scenario,
                          CompiledScenario& out) {
  check_scenario(scenario, "");
  RobotPass nominal_pass = kind.genome_shape->nominal(scenario);
  v1::ScenarioConfig nominal;
  *nominal.mutable_robot()->mutable_description() = std::move(nominal_pass.robot);
  check_scenario(nominal, "");
  compile_robot(nominal.robot().description(), out);
  out.genome_shape = kind.genome_shape;
  out.scenario = std::make_shared<const v1::ScenarioConfig>(scenario);
  out.start_posed = nominal_pass.start_posed;
}

}  // namespace

void compile_robot(const v1::RobotDescription& robot, CompiledScenario& out) {
  out.bodies.clear();
  out.joints.clear();
  out.motor_axes = 0;
  out.touch_sensors = 0;
  std::unordered_map<std::string, int> index;
  for (int i = 0; i < robot.bodies_size(); ++i) {
    const std::string path = "robot.description.bodies[" + std::to_string(i) + "]";
    BodyModel body = compile_body(robot.bodies(i), path);
    if (robot.bodies(i).touch_sensor())
      body.touch_sensor = out.touch_sensors++;
    index.emplace(body.name, i);
    out.bodies.push_back(std::move(body));
  }
  out.torso = index.at(robot.torso());
  out.self_collision = robot.self_collision();

  int groups = 0;
  for (int i = 0; i < robot.joints_size(); ++i) {
    const std::string path = "robot.description.joints[" + std::to_string(i) + "]";
    out.joints.push_back(compile_joint(robot.joints(i), index, path, out.motor_axes, groups));
  }
  out.control.muscle_groups = groups;
}

std::shared_ptr<const CompiledScenario> compile(const v1::ScenarioConfig& scenario) {
  init_physics();
  if (scenario.has_task())
    return compile_task(scenario);
  auto out = std::make_shared<CompiledScenario>();
  const RobotKind* kind = find_robot_kind(scenario.robot());
  if (kind != nullptr && kind->genome_shape != nullptr) {
    compile_genome_shape(*kind, scenario, *out);
  } else if (scenario.robot().has_description()) {
    check_scenario(scenario, "");
    compile_robot(scenario.robot().description(), *out);
  } else {
    fail("robot", "needs an explicit description (run compile_scenario on the master)");
  }

  const auto& p = scenario.physics();
  PhysicsModel& ph = out->physics;
  ph.gravity = p.gravity();
  ph.quick = p.stepper() == v1::PhysicsConfig::QUICK;
  ph.iterations = p.quickstep_iterations();
  ph.erp = p.erp();
  ph.cfm = p.cfm();
  ph.friction = p.friction();
  ph.contact_erp = p.contact_erp();
  ph.contact_cfm = p.contact_cfm();
  ph.max_contacts = p.max_contacts();
  ph.blowup_speed = p.blowup_speed();
  ph.blowup_distance = p.blowup_distance();
  ph.stop_fudge = p.stop_fudge();
  for (double v : {ph.gravity, ph.erp, ph.cfm, ph.friction, ph.contact_erp, ph.contact_cfm,
                   ph.blowup_speed, ph.blowup_distance, ph.stop_fudge}) {
    check_finite(v, "physics");
  }
  if (ph.iterations < 1)
    fail("physics.quickstep_iterations", "must be at least 1");
  if (ph.max_contacts < 1 || ph.max_contacts > kMaxContactsLimit) {
    fail("physics.max_contacts", "must be within 1.." + std::to_string(kMaxContactsLimit));
  }

  ControlModel& c = out->control;
  c.timestep = scenario.timestep();
  if (!(c.timestep > 0) || !std::isfinite(c.timestep))
    fail("timestep", "must be positive");
  const double duration = scenario.duration();
  if (!(duration > 0) || !std::isfinite(duration))
    fail("duration", "must be positive");
  const double steps = std::round(duration / c.timestep);
  if (steps > 1e9)
    fail("duration", "needs more than 1e9 steps");
  c.steps = std::max(1, static_cast<int>(steps));
  const double per_control = std::round(scenario.control_period() / c.timestep);
  if (!std::isfinite(per_control))
    fail("control_period", "must be finite");
  c.steps_per_control = static_cast<int>(std::clamp(per_control, 1.0, 1e9));
  c.control_period = c.steps_per_control * c.timestep;

  compile_controller(scenario, *out);
  out->water = compile_water(scenario, ph.gravity, out->bodies);
  compile_station(scenario, *out);
  return out;
}

ModelInfo describe(const CompiledScenario& s) {
  ModelInfo info;
  if (s.is_task) {
    info.network_inputs = s.task.shape.inputs;
    info.network_outputs = s.task.shape.outputs;
    return info;
  }
  if (s.control.kind == ControllerKind::kNetwork) {
    info.network_inputs = s.network.shape.inputs;
    info.network_outputs = s.network.shape.outputs;
  }
  info.bodies = static_cast<int>(s.bodies.size());
  info.joints = static_cast<int>(s.joints.size());
  info.motor_axes = s.motor_axes;
  info.touch_sensors = s.touch_sensors;
  info.muscle_groups = s.control.muscle_groups;
  info.genes = s.control.genes;
  info.steps = s.control.steps;
  info.steps_per_control = s.control.steps_per_control;
  return info;
}

}  // namespace sinew::worker
