#include "sinew/worker/Simulation.hpp"

#include <ode/ode.h>
#include <ode/version.h>

#include <atomic>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>

#include "sim/DmmController.hpp"
#include "sim/Model.hpp"
#include "sim/NetworkController.hpp"
#include "sim/Recorder.hpp"
#include "sim/SinusoidController.hpp"
#include "sim/World.hpp"
#include "sinew/common/Fingerprint.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/robots/Robot.hpp"

namespace sinew::worker {
namespace {

std::string describe_blowup(const CompiledScenario& model, const Blowup& b, double t) {
  const std::string body = "body '" + model.bodies[static_cast<std::size_t>(b.body)].name + "'";
  const std::string when = " at t = " + std::to_string(t) + " s";
  switch (b.kind) {
    case Blowup::NON_FINITE:
      return body + " has a non-finite position or velocity" + when;
    case Blowup::SPEED:
      return body + " moves at " + std::to_string(b.value) + " m/s" + when;
    case Blowup::ANGULAR_SPEED:
      return body + " spins at " + std::to_string(b.value) + " rad/s" + when;
    case Blowup::DISTANCE:
      return body + " is " + std::to_string(b.value) + " m from the origin" + when;
    case Blowup::NONE:
      break;
  }
  return "unstable";
}

Vec3 minus(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}

// Chapter 3's fitness: at each scheduled step, the centre of mass at
// distance d from the station earns max(0, 1 - d / reward_radius); the
// fitness is the mean over every scheduled sample (1: on station throughout).
class StationScore {
 public:
  StationScore(const StationModel& model, const Vec3& com_start) : model_(model) {
    for (std::size_t c = 0; c < 3; ++c)
      station_[c] = com_start[c] + model.station[c];
  }

  // After physics step k (k >= 1).
  void sample(int k, const World& world) {
    const StationSchedule& s = model_.schedule;
    if (!model_.enabled || k < s.first || (k - s.first) % s.every != 0 || taken_ >= s.samples)
      return;
    const Vec3 d = minus(world.centre_of_mass(), station_);
    last_ = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    reward_ += std::max(0.0, 1.0 - last_ / model_.reward_radius);
    distance_sum_ += last_;
    ++taken_;
  }

  double fitness() const { return reward_ / model_.schedule.samples; }

  // mean_station_distance and final_station_distance (m) over the samples
  // taken; station_samples: how many (fewer if the simulation blew up).
  void add_metrics(v1::Result& result, bool blowup) const {
    add_metric(result, "station_samples", taken_);
    add_metric(result, "mean_station_distance", taken_ > 0 ? distance_sum_ / taken_ : 0.0);
    add_metric(result, "final_station_distance", blowup || taken_ == 0 ? 0.0 : last_);
  }

 private:
  const StationModel& model_;
  Vec3 station_{};  // m, world frame
  double reward_ = 0.0;
  double distance_sum_ = 0.0;
  double last_ = 0.0;
  int taken_ = 0;
};

// Per-evaluation buffers, sized before the loop so the loop allocates nothing.
struct Buffers {
  std::vector<double> angles;   // rad, per motor axis
  std::vector<double> targets;  // rad, per motor axis
};

void reserve_trace(EvaluationTrace& t, const CompiledScenario& model) {
  const auto steps = static_cast<std::size_t>(model.control.steps);
  t = EvaluationTrace{};
  t.motor_axes = model.motor_axes;
  t.touch_sensors = model.touch_sensors;
  t.time.reserve(steps);
  t.torso_position.reserve(steps);
  t.torso_up.reserve(steps);
  t.target.reserve(steps * static_cast<std::size_t>(model.motor_axes));
  t.angle.reserve(steps * static_cast<std::size_t>(model.motor_axes));
  t.touch.reserve(steps * static_cast<std::size_t>(model.touch_sensors));
  t.joint_error.reserve(steps);
  t.contacts.reserve(steps);
  if (model.control.kind == ControllerKind::kNetwork) {
    t.network_inputs = model.network.shape.inputs;
    t.inputs.reserve(steps * static_cast<std::size_t>(t.network_inputs));
  }
}

v1::Result run_model(const CompiledScenario& model, const v1::Genome& genome, std::uint64_t seed,
                     const EvaluationOptions& options, const std::vector<SineDrive>& drives);

// scenario.water in water, whatever scenario.medium says (compile_water's input).
v1::ScenarioConfig water_only(const v1::ScenarioConfig& scenario) {
  v1::ScenarioConfig water;
  water.set_medium(v1::ScenarioConfig::WATER);
  *water.mutable_water() = scenario.water();
  return water;
}

// A robot of one shape runs as compiled. One shaped by its genome asks its
// module for the passes of this genome (common/robots/Robot.hpp): each is
// the scenario with the robot rebuilt, in the pass's water.
v1::Result run(const CompiledScenario& scenario, const v1::Genome& genome, std::uint64_t seed,
               const EvaluationOptions& options) {
  if (scenario.genome_shape == nullptr)
    return run_model(scenario, genome, seed, options, {});
  const std::span<const double> genes(genome.genes().data(),
                                      static_cast<std::size_t>(genome.genes_size()));
  const RunPass run_pass = [&](const RobotPass& pass) {
    CompiledScenario model = scenario;
    compile_robot(pass.robot, model);
    model.start_posed = pass.start_posed;
    switch (pass.medium) {
      case RobotPass::Medium::kAsCompiled:
        break;
      case RobotPass::Medium::kLand:
        model.water = WaterModel{};
        break;
      case RobotPass::Medium::kWater:
        model.water =
            compile_water(water_only(*scenario.scenario), model.physics.gravity, model.bodies);
        break;
    }
    return run_model(model, genome, seed, options, pass.drives);
  };
  return scenario.genome_shape->evaluate(*scenario.scenario, genes, options.physics_only, run_pass);
}

v1::Result run_model(const CompiledScenario& model, const v1::Genome& genome, std::uint64_t seed,
                     const EvaluationOptions& options, const std::vector<SineDrive>& drives) {
  v1::Result result;
  // One of the three drives the joints, unless physics_only.
  const ControllerKind kind = model.control.kind;
  const bool network = kind == ControllerKind::kNetwork;
  DmmController dmm;
  NetworkController net;
  SinusoidController sine;
  if (!options.physics_only) {
    std::string error;
    const bool loaded = kind == ControllerKind::kSinusoid ? sine.load(model, drives, error)
                        : network                         ? net.load(model, genome, error)
                                                          : dmm.load(model, genome, error);
    if (!loaded)
      return invalid_genome(error);
  }

  const auto axes = static_cast<std::size_t>(model.motor_axes);
  Buffers buf{std::vector<double>(axes, 0.0), std::vector<double>(axes, 0.0)};
  EvaluationTrace* trace = options.trace;
  if (trace != nullptr)
    reserve_trace(*trace, model);

  // quickstep draws from ODE's one process-global RNG (above 8 iterations):
  // seed it from the evaluation seed before anything touches the world.
  dRandSetSeed(static_cast<unsigned long>(mix64(seed) >> 32));
  World world(model);
  if (model.start_posed && kind == ControllerKind::kSinusoid && !options.physics_only) {
    sine.targets(0.0, buf.targets.data());
    world.pose(buf.targets.data());
  }
  std::optional<Recorder> recorder;  // only when asked for: none, no cost
  if (options.recording != nullptr)
    recorder.emplace(model, options.recording_rate, world, *options.recording);

  const ControlModel& c = model.control;
  const Vec3 start = world.position(model.torso);
  const Vec3 com_start = world.centre_of_mass();
  const NetworkShape& shape = model.network.shape;
  const bool senses_position = network && shape.position_inputs + shape.station_inputs > 0;
  StationScore station(model.station, com_start);
  Vec3 last = start;        // m, torso position in the last trusted state
  double height_sum = 0.0;  // m, torso z summed over completed steps
  int steps_done = 0;
  Blowup blowup;
  for (int k = 0; k <= c.steps; ++k) {
    // The state after step k-1 is checked before anything uses it.
    blowup = world.find_blowup();
    if (blowup)
      break;
    if (recorder)
      recorder->sample(k, world);
    if (k > 0) {
      steps_done = k;
      const Vec3 torso = world.position(model.torso);
      last = torso;
      height_sum += torso[2];
      station.sample(k, world);
      if (trace != nullptr) {
        trace->time.push_back(k * c.timestep);
        trace->torso_position.push_back(torso);
        trace->torso_up.push_back(world.up(model.torso));
        trace->target.insert(trace->target.end(), buf.targets.begin(), buf.targets.end());
        trace->angle.insert(trace->angle.end(), buf.angles.begin(), buf.angles.end());
        const std::uint8_t* touch = world.touch();
        trace->touch.insert(trace->touch.end(), touch, touch + model.touch_sensors);
        trace->joint_error.push_back(world.joint_error());
        trace->contacts.push_back(world.contacts());
        if (trace->network_inputs > 0) {
          if (options.physics_only) {
            trace->inputs.insert(trace->inputs.end(),
                                 static_cast<std::size_t>(trace->network_inputs), 0.0);
          } else {
            trace->inputs.insert(trace->inputs.end(), net.inputs().begin(), net.inputs().end());
          }
        }
      }
    }
    if (k == c.steps)
      break;

    world.read_angles(buf.angles.data());  // sense
    if (k % c.steps_per_control == 0) {    // control
      if (options.physics_only) {
        fixed_targets(model, buf.targets.data());
      } else if (network) {
        const Vec3 moved = senses_position ? minus(world.centre_of_mass(), com_start) : Vec3{};
        net.update(k * c.timestep, buf.angles.data(), world.touch(), moved, buf.targets.data());
      } else if (kind == ControllerKind::kSinusoid) {
        sine.targets(k * c.timestep, buf.targets.data());
      } else {
        dmm.targets(k * c.timestep, buf.targets.data());
      }
    }
    world.actuate(buf.targets.data(), buf.angles.data());  // actuate
    world.apply_water(k * c.timestep);                     // drag, buoyancy (in water)
    world.collide();                                       // contacts and touch sensors
    world.step();                                          // physics
  }

  // Score: the last trusted state.
  const Vec3& end = last;
  const double dx = end[0] - start[0];
  const double dy = end[1] - start[1];
  const double distance = std::sqrt(dx * dx + dy * dy);
  const double simulated_time = steps_done * c.timestep;
  if (blowup) {
    result.set_outcome(v1::OUTCOME_UNSTABLE);
    result.set_fitness(0.0);
    result.set_error("unstable simulation: " + describe_blowup(model, blowup, simulated_time));
  } else {
    result.set_outcome(v1::OUTCOME_OK);
    result.set_fitness(model.station.enabled ? station.fitness() : distance);
  }
  // An unstable run reports distance 0 like its fitness; its pose and mean
  // height are those of the steps it completed (all finite).
  add_metric(result, "distance", blowup ? 0.0 : distance);
  add_metric(result, "mean_torso_height", steps_done > 0 ? height_sum / steps_done : start[2]);
  add_metric(result, "final_torso_x", end[0]);
  add_metric(result, "final_torso_y", end[1]);
  add_metric(result, "final_torso_z", end[2]);
  add_metric(result, "simulated_time", simulated_time);
  if (model.station.enabled)
    station.add_metrics(result, static_cast<bool>(blowup));
  return result;
}

std::atomic<long> warnings{0};

// ODE's own message handler prints the same; this one also counts.
void on_ode_message(int num, const char* msg, va_list ap) {
  warnings.fetch_add(1, std::memory_order_relaxed);
  std::fprintf(stderr, "ODE Message %d: ", num);
  std::vfprintf(stderr, msg, ap);
  std::fputc('\n', stderr);
}

}  // namespace

long physics_warnings() {
  return warnings.load(std::memory_order_relaxed);
}

void init_physics() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(&on_ode_message);
  });
  thread_local bool thread_ready = false;
  if (!thread_ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    thread_ready = true;
  }
}

v1::BuildFingerprint physics_fingerprint() {
  init_physics();
  v1::BuildFingerprint f = build_fingerprint();
  f.set_ode_version(dODE_VERSION);
  // The library's own word (dGetConfiguration) rather than the header's
  // dDOUBLE: a worker linked against another ODE build says so.
  f.set_ode_precision(dCheckConfiguration("ODE_double_precision")   ? "double"
                      : dCheckConfiguration("ODE_single_precision") ? "single"
                                                                    : "unknown");
  f.set_ode_configuration(dGetConfiguration());
  return f;
}

v1::Result evaluate(const CompiledScenario& scenario, const v1::Genome& genome, std::uint64_t seed,
                    const EvaluationOptions& options) {
  try {
    if (scenario.is_task)
      return tasks::run_task(scenario.task, genome, seed, options.solve_test);
    init_physics();
    return run(scenario, genome, seed, options);
  } catch (const std::exception& e) {
    v1::Result result;
    result.set_outcome(v1::OUTCOME_INTERNAL_ERROR);
    result.set_fitness(0.0);
    result.set_error(std::string("evaluation failed: ") + e.what());
    return result;
  }
}

}  // namespace sinew::worker
