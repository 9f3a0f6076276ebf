#pragma once

#include <cstdint>
#include <memory>

#include "sinew/v1/wire.pb.h"

namespace sinew::worker {

// Process-wide ODE set-up (dInitODE2 and per-thread data). Call once from
// main before any evaluation; safe to call again.
void init_physics();

// A scenario compiled once: the immutable robot model (bodies, joints,
// limits, sensors with counts precomputed) and controller layout. Each
// evaluation builds fresh mutable state (world, space, contacts, buffers)
// from it: the model/data split of STYLE.md.
class CompiledScenario;

// Compiles a scenario whose robot is an explicit description (the master
// sends it so; see common/Scenario.hpp compile_scenario). Throws
// sinew::ConfigError naming the problem if the scenario cannot be simulated.
std::shared_ptr<const CompiledScenario> compile(const v1::ScenarioConfig& scenario);

struct EvaluationOptions {
  // Replace the controller by fixed motor targets (every axis at 0 rad):
  // the same world stepped the same way, for measuring physics alone.
  bool physics_only = false;
};

// Evaluates one genome: fitness = f(genome, scenario, seed). Every random
// source, ODE's global one included, is seeded from `seed`, and the world is
// built fresh in a fixed order, so the result is bit-identical however many
// other evaluations ran before in this process. Never throws: a genome that
// does not fit gives OUTCOME_INVALID_GENOME, a blow-up OUTCOME_UNSTABLE (with
// fitness 0). Metrics: distance, mean_torso_height, final_torso_x/y/z,
// simulated_time. Not thread-safe (ODE's global RNG): one evaluation at a
// time per process.
v1::Result evaluate(const CompiledScenario& scenario, const v1::Genome& genome,
                    std::uint64_t seed, const EvaluationOptions& options = {});

}  // namespace sinew::worker
