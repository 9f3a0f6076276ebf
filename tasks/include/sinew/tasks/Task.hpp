#pragma once

// One evaluation of a benchmark task (scenario.task), shared by the worker
// (worker/src/sim/Tasks.cpp) and sinew-neat-bench, so the two score and
// count "solved" the same way (with the same champion rule,
// neat::champion_to_test, for champion_tested tasks).

#include <cstddef>
#include <cstdint>

#include "sinew/common/Scenario.hpp"
#include "sinew/common/neat/Network.hpp"
#include "sinew/v1/config.pb.h"
#include "sinew/v1/wire.pb.h"

namespace sinew::tasks {

// NEAT's criterion for the double pole without velocities: a network that
// balances max_steps from the standard start must then survive this many of
// the 625 generalisation starts.
inline constexpr std::uint32_t kGeneralizationToSolve = 200;

// What of scenario.task the evaluation reads.
struct TaskRules {
  v1::BenchmarkTaskConfig::Kind kind = v1::BenchmarkTaskConfig::XOR;
  std::uint32_t max_steps = 100000;  // pole tasks: actions for success
  int activations = 0;               // xor: per pattern (0: xor_activations decides)
  double solve_fitness = 0.0;        // xor: solved above this fitness (0: the outputs decide)
};

TaskRules task_rules(const v1::BenchmarkTaskConfig& task);

struct TaskScore {
  double fitness = 0.0;
  bool solved = false;
  double error = 0.0;                // xor: sum of |target - output|
  std::uint32_t steps = 0;           // pole tasks: actions balanced
  std::uint32_t generalization = 0;  // double pole without velocities: starts survived
};

// Scores `network` (fresh from its genome, `hidden` hidden neurons) on the
// task; `seed` draws the single pole's random start (the other tasks are
// deterministic). Tasks that are not champion_tested (common/Scenario.hpp) also say whether the
// network solved them; a champion-tested task scores its fitness only (the
// double pole without velocities: Gruau's fitness), and `solved` is false.
TaskScore score_task(const TaskRules& rules, neat::Network& network, std::size_t hidden,
                     std::uint64_t seed);

// The solve test of a champion_tested task, on a network fresh from its
// genome: its fitness as score_task gives it, and whether it solves the
// task. The double pole without velocities: it must balance max_steps from
// the standard start, and then survive kGeneralizationToSolve of the 625
// starts (tried only when the first holds). Other tasks: score_task.
TaskScore champion_test(const TaskRules& rules, neat::Network& network, std::size_t hidden,
                        std::uint64_t seed);

// A benchmark task as a scenario compiles it: its rules, and the network
// its genomes build.
struct TaskModel {
  TaskRules rules;
  neat::Network::Options options;
  NetworkShape shape;
};

// One task of a benchmark scenario, as the worker evaluates it and
// sinew-neat-bench's in-process pool does: the network of genome.neat
// scored on the task (with `solve_test`, its champion test instead), as a
// result with the metrics "solved", then "error" (xor) or "steps" (pole
// tasks, but a champion-tested task's plain score) and "generalization"
// (a champion test). A genome that does not fit is OUTCOME_INVALID_GENOME.
v1::Result run_task(const TaskModel& task, const v1::Genome& genome, std::uint64_t seed,
                    bool solve_test = false);

}  // namespace sinew::tasks
