#pragma once

// The immutable half of the model/data split: a scenario compiled once into
// plain numbers, checked so that nothing built from it can make ODE abort.
// World.hpp builds the mutable half from it for each evaluation.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/Water.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/neat/Network.hpp"
#include "sinew/common/robots/Robot.hpp"
#include "sinew/tasks/Task.hpp"
#include "sinew/worker/Simulation.hpp"

namespace sinew::worker {

using Vec3 = std::array<double, 3>;

struct BodyModel {
  std::string name;
  v1::Body::Shape shape = v1::Body::BOX;
  Vec3 size{};                 // m: box extents; x = radius, z = length for capsules
  double mass = 1.0;           // kg
  Vec3 position{};             // m, centre of mass, world frame
  bool rotated = false;        // whether z_axis turns the body
  Vec3 z_axis{0, 0, 1};        // unit vector: where the local z axis points
  int touch_sensor = -1;       // index into touch buffers, or -1
  bool ground_contact = true;  // false: passes through the ground
  Vec3 mass_offset{};          // m, body frame: centre of mass from the shape's centre
  double friction = -1.0;      // Coulomb coefficient of its contacts; < 0: physics.friction
};

struct JointModel {
  std::string name;
  v1::Joint::Type type = v1::Joint::UNIVERSAL;
  int parent = 0;      // body index
  int child = 0;       // body index
  Vec3 anchor{};       // m, world frame
  Vec3 axis1{};        // unit, world frame
  Vec3 axis2{};        // unit, world frame; universal only
  int axes = 2;        // motor axes: 2 universal, 1 hinge, 0 fixed
  int first_axis = 0;  // index of axis 1 in per-axis buffers
  // rad, per axis; a velocity-driven hinge: -max_speed and max_speed (rad/s),
  // so its "target" is a speed and a command of 0 stops it.
  std::array<double, 2> lo{};
  std::array<double, 2> hi{};
  bool velocity = false;   // continuous rotation, no stops (hinge only)
  bool passive = false;    // no servo, stops exactly at lo/hi, max_force is friction (hinge only)
  double max_force = 0.0;  // N m per axis; 0 = passive
  double max_speed = 0.0;  // rad/s per axis
  int muscle_group = -1;   // DMM group driving it, -1 if none
};

struct PhysicsModel {
  double gravity = 9.81;  // m/s^2, along -z
  bool quick = true;      // dWorldQuickStep, else dWorldStep
  int iterations = 20;    // quickstep only
  double erp = 0.2;
  double cfm = 1e-5;
  double friction = 1.0;  // Coulomb coefficient (dContactApprox1)
  double contact_erp = 0.3;
  double contact_cfm = 1e-4;
  int max_contacts = 4;           // per colliding geom pair
  double blowup_speed = 100;      // m/s
  double blowup_distance = 1000;  // m
  double stop_fudge = 1.0;        // dParamFudgeFactor of joints with stops
};

// Chapter 3's fitness (scenario.objective station_keeping).
struct StationModel {
  bool enabled = false;
  Vec3 station{};              // m, relative to the robot's centre of mass at t = 0
  StationSchedule schedule;    // physics steps of the samples
  double reward_radius = 1.0;  // m
};

// Which controller drives the joints (scenario.controller.kind).
enum class ControllerKind { kDmm, kNetwork, kSinusoid };

struct ControlModel {
  ControllerKind kind = ControllerKind::kDmm;
  double timestep = 0.005;        // s
  int steps = 0;                  // physics steps per evaluation
  int steps_per_control = 1;      // physics steps between controller updates
  double control_period = 0.02;   // s: steps_per_control * timestep
  double signal_frequency = 1.0;  // Hz, of the sinusoid (DMM drive or network input)
  int nodes_per_group = 4;        // DMM nodes per muscle group (dmm, sc, ic)
  v1::DmmConfig::Activation activation = v1::DmmConfig::GAUSSIAN;  // of every DMM node
  int muscle_groups = 0;
  int genes = 0;  // real-valued genes: the DMM's, or a hybrid's DMM half; 0 for ann
};

// A network controller (scenario.controller.network): the network's shape,
// how its outputs reach the joints, and what it reads (docs/controllers.md).
struct NetworkModel {
  v1::NetworkControllerConfig::Mapping mapping = v1::NetworkControllerConfig::ANN;
  neat::Network::Options options;  // activation mode and bias value
  NetworkShape shape;              // inputs (bias not counted) and outputs
  double position_range = 1.0;     // m: position and station inputs of 1
  // ann: what an output means to a position servo (docs/controllers.md,
  // "Servo outputs"): its angle, or the amplitude (swing: and offset) of an
  // oscillation at servo_frequency.
  v1::NetworkControllerConfig::ServoOutput servo_output = v1::NetworkControllerConfig::TARGET;
  double servo_frequency = 2.0;  // Hz
};

// A benchmark task instead of a robot (scenario.task): no world at all.
using TaskModel = tasks::TaskModel;

// Fixed world settings that the config does not expose (docs/physics.md).
inline constexpr double kSurfaceLayer = 0.001;          // m of allowed penetration
inline constexpr double kMaxCorrectingVelocity = 10.0;  // m/s, contact push-out cap
inline constexpr double kBlowupAngularSpeed = 1000.0;   // rad/s
// rad: ODE's hard stops sit this far beyond a joint's lo/hi, the servo's
// range. At a stop ODE replaces the velocity motor by an explicit torque of
// the full max_force, however small the requested speed; a servo holding a
// target exactly on the stop would get that kick every time it touched it.
// With the stops just outside, only a load that overpowers the motor reaches
// them (docs/physics.md, "Joint stops").
inline constexpr double kStopMargin = 0.05;
inline constexpr int kMaxContactsLimit = 64;  // schema maximum of max_contacts

class CompiledScenario {
 public:
  bool is_task = false;  // a benchmark task: only `task` is set
  TaskModel task;
  std::vector<BodyModel> bodies;   // creation order = description order
  std::vector<JointModel> joints;  // creation order = controller order
  int torso = 0;                   // body index
  int motor_axes = 0;
  int touch_sensors = 0;
  bool self_collision = true;  // robot-robot contacts; ground contacts always
  PhysicsModel physics;
  WaterModel water;  // enabled only in water
  StationModel station;
  ControlModel control;
  NetworkModel network;  // control.kind == kNetwork only
  // A robot shaped by its genome (the hopper, the amphibian;
  // common/robots/Robot.hpp): bodies and joints above are its nominal
  // shape, and each evaluation rebuilds them with compile_robot for every
  // pass genome_shape->evaluate asks for, from `scenario`.
  const GenomeShape* genome_shape = nullptr;
  std::shared_ptr<const v1::ScenarioConfig> scenario;
  // Before the first step, turn each driven hinge to the controller's first
  // target (World::pose); else every joint starts at 0 (RobotPass).
  bool start_posed = false;
};

// Replaces out's bodies, joints, torso and their counts by the robot's,
// checking what could make ODE abort. Throws ConfigError naming the field
// (paths start at robot.description).
void compile_robot(const v1::RobotDescription& robot, CompiledScenario& out);

}  // namespace sinew::worker
