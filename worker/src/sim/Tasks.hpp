#pragma once

// Benchmark tasks (scenario.task) as evaluations: the network of genome.neat
// runs NEAT's XOR or pole balancing (tasks/include/sinew/tasks), with
// the semantics of sinew-neat-bench (docs/neat.md, "Benchmarks"). No world.

#include <cstdint>

#include "sim/Model.hpp"

namespace sinew::worker {

// fitness and metrics of one task evaluation; `seed` draws the single
// pole's random start (the other tasks are deterministic). With
// `solve_test`, the task's champion test (tasks::champion_test) instead of
// the plain score. Throws only on internal errors; a genome that does not
// fit is OUTCOME_INVALID_GENOME.
v1::Result run_task(const CompiledScenario& model, const v1::Genome& genome, std::uint64_t seed,
                    bool solve_test = false);

}  // namespace sinew::worker
