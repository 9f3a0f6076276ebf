#pragma once

// Water for ODE, which has none (docs/physics.md, "Water"): drag on patches
// of every body's faces, buoyancy, added mass and the flow, compiled once
// into plain numbers; World applies them every step.
//
// Drag follows the dissertation's Algorithm 1: each face (here each of its
// n x n patches) whose velocity relative to the water has a positive
// component v_n along its outward normal gets a force against that
// component, at the patch's centre: c v_n^2 (quadratic law, c = rho Cd A / 2)
// or c v_n (linear law, c = k A). Integrated semi-implicitly per body: the
// drag wrench of a step is -D u', where D = sum over the active patches of
// (c |v_n|^q) J J^T (J = (n, r x n) in the body frame, q = 1 or 0) and u' solves
// (M + dt D) u' = M u. Its kinetic energy can only fall, whatever the
// coefficient, body mass or step, so drag never reverses a patch's motion
// or blows up (explicit drag diverges once dt c |v| / m >= 2).

#include <Eigen/Core>
#include <array>
#include <vector>

#include "sinew/v1/config.pb.h"

namespace sinew::worker {

using Vec3 = std::array<double, 3>;
struct BodyModel;

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// One patch of a body's face, in the body frame.
struct DragPatch {
  Vec6 j;       // (n, r x n): v_n = j . (v, w) for body-frame (v, w)
  double c;     // kg/m (quadratic) or kg/s (linear): law coefficient x patch area
  Vec3 centre;  // m, body frame: for the check against the water surface
};

struct BodyWater {
  int first_patch = 0;
  int patches = 0;
  double volume = 0.0;       // m^3
  double added_mass = 0.0;   // kg: inertia beyond BodyModel::mass (weight unchanged)
  Mat6 mass = Mat6::Zero();  // body frame: diag(m, m, m) and the inertia tensor, added mass in
};

struct WaterModel {
  bool enabled = false;  // scenario.medium water
  double surface = 0.0;  // m: the water fills z < surface
  double density = 1000.0;
  double gravity = 9.81;  // m/s^2, for buoyancy and the added mass's weight
  bool quadratic = true;  // else linear
  bool buoyancy = true;
  v1::FlowConfig::Kind flow = v1::FlowConfig::STILL;
  Vec3 flow_base{};         // m/s, world: the constant component
  Vec3 flow_side{};         // m/s, world: sweeping: the swinging component at its peak
  double sweep_rate = 0.0;  // rad/s: 2 pi / sweep_period
  std::vector<DragPatch> patches;
  std::vector<BodyWater> bodies;  // one per model body, in body order
};

// Compiles scenario.water for the bodies (their inertial mass must be set).
// Throws ConfigError naming the key if a value cannot be used.
WaterModel compile_water(const v1::ScenarioConfig& scenario, double gravity,
                         const std::vector<BodyModel>& bodies);

// The water's velocity at time t (s), world frame, m/s.
Vec3 flow_velocity(const WaterModel& water, double t);

// The drag wrench (force, torque; body frame) of one step of dt on a body
// whose velocity relative to the water is u = (v, w) in the body frame.
// With `up` null every patch is wet; else a patch is wet if height +
// up . centre (its world z) is below the surface (`up`: the world z row of
// the body's rotation). Returns false, leaving `out` unchanged, if no wet
// patch moves into the water. Allocates nothing.
bool drag_wrench(const WaterModel& water, const BodyWater& body, const Vec6& u, double dt,
                 const double* up, double height, Vec6& out);

}  // namespace sinew::worker
