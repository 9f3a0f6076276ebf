#include "sinew/tasks/Task.hpp"

#include "sinew/common/Random.hpp"
#include "sinew/tasks/PoleBalancing.hpp"
#include "sinew/tasks/Xor.hpp"

namespace sinew::tasks {

TaskRules task_rules(const v1::BenchmarkTaskConfig& task) {
  return {task.kind(), static_cast<std::uint32_t>(task.max_steps()), task.activations(),
          task.solve_fitness()};
}

TaskScore score_task(const TaskRules& rules, neat::Network& network, std::size_t hidden,
                     std::uint64_t seed) {
  TaskScore s;
  switch (rules.kind) {
    case v1::BenchmarkTaskConfig::XOR: {
      const XorResult r = evaluate_xor(
          network, xor_activations(rules.activations, network.mode(), hidden), rules.solve_fitness);
      s.fitness = r.fitness;
      s.solved = r.solved;
      s.error = r.error;
      break;
    }
    case v1::BenchmarkTaskConfig::SINGLE_POLE: {
      Rng rng(seed);
      s.steps = balance_single_pole(network, random_single_pole(rng), rules.max_steps);
      s.fitness = static_cast<double>(s.steps);
      s.solved = s.steps == rules.max_steps;
      break;
    }
    case v1::BenchmarkTaskConfig::DOUBLE_POLE: {
      s.steps = balance_double_pole(network, DoublePole::standard_start(), rules.max_steps);
      s.fitness = static_cast<double>(s.steps);
      s.solved = s.steps == rules.max_steps;
      break;
    }
    case v1::BenchmarkTaskConfig::DOUBLE_POLE_NO_VELOCITIES:
      s.fitness = gruau_fitness(network);
      break;
  }
  return s;
}

TaskScore champion_test(const TaskRules& rules, neat::Network& network, std::size_t hidden,
                        std::uint64_t seed) {
  if (rules.kind != v1::BenchmarkTaskConfig::DOUBLE_POLE_NO_VELOCITIES)
    return score_task(rules, network, hidden, seed);
  TaskScore s;
  s.fitness = gruau_fitness(network);
  network.reset();
  s.steps =
      balance_double_pole_no_velocities(network, DoublePole::standard_start(), rules.max_steps)
          .steps;
  if (s.steps == rules.max_steps)
    s.generalization = generalization_score(network);
  s.solved = s.generalization >= kGeneralizationToSolve;
  return s;
}

}  // namespace sinew::tasks
