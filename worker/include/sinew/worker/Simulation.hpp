#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sinew/common/Results.hpp"
#include "sinew/v1/replay.pb.h"
#include "sinew/v1/wire.pb.h"

namespace sinew::worker {

// Process-wide ODE set-up (dInitODE2 and per-thread data). Call once from
// main before any evaluation; safe to call again. compile() and evaluate()
// call it too, so forgetting it is harmless.
void init_physics();

// This worker's build fingerprint (common/Fingerprint.hpp) with ODE's
// fields: its version, precision and the linked library's configuration.
v1::BuildFingerprint physics_fingerprint();

// A scenario compiled once: the immutable robot model (bodies, joints,
// limits, sensors with counts precomputed) and controller layout. Each
// evaluation builds fresh mutable state (world, space, contacts, buffers)
// from it. The model is never written after compile(), so one compiled
// scenario serves every evaluation, and nothing an evaluation does can reach
// the next one.
class CompiledScenario;

// Compiles a scenario whose robot is an explicit description (the master
// sends it so; see common/Scenario.hpp compile_scenario), driven by the DMM
// controller or a network controller (ann, sc, ic; docs/controllers.md), or
// a benchmark task (scenario.task: no robot, no world). Throws
// sinew::ConfigError naming the problem if the scenario cannot be simulated
// (missing description, unknown body, zero or parallel joint axes, limits
// outside (-pi + 0.05, pi - 0.05), no controller, no 2-DOF joint for a
// muscle group, ...): the aim is that nothing compile() accepts makes ODE
// abort later. A joint's lo/hi are the servo's range; ODE's hard stops sit
// 0.05 rad beyond (docs/physics.md).
std::shared_ptr<const CompiledScenario> compile(const v1::ScenarioConfig& scenario);

// Sizes of a compiled scenario, for tools and tests.
struct ModelInfo {
  int bodies = 0;
  int joints = 0;
  int motor_axes = 0;     // 2 per universal joint, 1 per hinge
  int touch_sensors = 0;  // bodies with touch_sensor set, in body order
  int muscle_groups = 0;  // one per universal joint, in joint order
  int genes = 0;          // real-valued genes evaluate() expects (genome.genes)
  int steps = 0;          // physics steps in a full evaluation (0 for a task)
  int steps_per_control = 0;
  // Network controllers and tasks: the NEAT genome's sensor inputs (the
  // bias neuron not counted) and outputs (common/Scenario.hpp network_shape).
  int network_inputs = 0;
  int network_outputs = 0;
};
ModelInfo describe(const CompiledScenario& scenario);

// What one evaluation did, step by step (filled only when asked for: it
// costs memory, not time). Sample k is the state after physics step k.
struct EvaluationTrace {
  int motor_axes = 0;
  int touch_sensors = 0;
  std::vector<double> time;                           // s, one per step
  std::vector<std::array<double, 3>> torso_position;  // m, world frame, one per step
  std::vector<double> torso_up;     // z of the torso's local z axis in world (1 upright)
  std::vector<double> target;       // rad, steps x motor_axes: servo targets
  std::vector<double> angle;        // rad, steps x motor_axes: joint angles before the step
  std::vector<std::uint8_t> touch;  // steps x touch_sensors: 1 if touching the ground
  // m, one per step: the largest gap between a joint's anchor as seen from
  // its two bodies (0 for a perfectly solved constraint).
  std::vector<double> joint_error;
  std::vector<int> contacts;  // contact points created for each step
  // Network controllers: the input vector of the controller update that set
  // this step's targets, steps x network_inputs (docs/controllers.md).
  int network_inputs = 0;
  std::vector<double> inputs;
};

struct EvaluationOptions {
  // Replace the controller by fixed motor targets (every axis at 0 rad,
  // clamped into its limits): the same world stepped the same way, for
  // measuring physics alone. The genome is then ignored.
  bool physics_only = false;
  // If set, filled with the evaluation's trajectory (cleared first).
  EvaluationTrace* trace = nullptr;
  // If set, filled with the evaluation's recording for a replay (robots
  // only; cleared first): every body's pose, the joint angles and the ground
  // contacts, at recording_rate (Hz; rounded to a whole number of physics
  // steps, at most every step), and at t = 0 and the end. Sized before the
  // step loop, which it costs no allocation; the result is the same bit
  // for bit as without it. The result itself is not filled in.
  v1::Recording* recording = nullptr;
  double recording_rate = 50.0;
  // Benchmark tasks (Task.solve_test): run the task's solve test on the
  // genome (tasks::champion_test), as the run asks for one champion a
  // generation of a champion-tested task.
  bool solve_test = false;
};

// Evaluates one genome: fitness = f(genome, scenario, seed). Every random
// source, ODE's global one included, is seeded from `seed`, and the world is
// built fresh in a fixed order, so the result is bit-identical however many
// other evaluations ran before in this process. The DMM controller reads
// genome.genes; network controllers genome.neat (and, for sc and ic, the
// DMM half in genome.genes); tasks genome.neat. Never throws: a genome that
// does not fit gives OUTCOME_INVALID_GENOME, a blow-up OUTCOME_UNSTABLE (with
// fitness 0), anything else unexpected OUTCOME_INTERNAL_ERROR; `error` says
// why. Metrics of robots: distance, mean_torso_height, final_torso_x/y/z,
// simulated_time (docs/physics.md defines them); of tasks: solved (0 or 1)
// and the task's own (docs/controllers.md). Tasks read only `options.solve_test`. Not
// thread-safe (ODE's global RNG): one evaluation at a time per process.
v1::Result evaluate(const CompiledScenario& scenario, const v1::Genome& genome, std::uint64_t seed,
                    const EvaluationOptions& options = {});

// How many warnings ODE has printed (to stderr) in this process, for
// example about degenerate joint axes. compile() is meant to make this
// impossible; tests check that it stays 0.
long physics_warnings();

// Reading and writing a result's metrics: sinew::metric and
// sinew::add_metric (common/Results.hpp).
using sinew::add_metric;
using sinew::metric;

}  // namespace sinew::worker
