#include "sim/Tasks.hpp"

#include <cctype>
#include <string>

#include "sim/NetworkController.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/worker/tasks/PoleBalancing.hpp"
#include "sinew/worker/tasks/Xor.hpp"

namespace sinew::worker {
namespace {

constexpr std::uint32_t kGeneralizationToSolve = 200;  // of 625 starts (NEAT's criterion)

}  // namespace

v1::Result run_task(const CompiledScenario& model, const v1::Genome& genome, std::uint64_t seed) {
  const TaskModel& task = model.task;
  v1::Result result;
  std::string what = v1::BenchmarkTaskConfig::Kind_Name(task.kind);
  for (char& ch : what)
    ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  what = "the " + what + " task";
  neat::Genome decoded;
  std::string error;
  if (!decode_network(genome, task.shape, what, decoded, error)) {
    result.set_outcome(v1::OUTCOME_INVALID_GENOME);
    result.set_fitness(0.0);
    result.set_error(error);
    return result;
  }
  neat::Network net(decoded, task.options);
  result.set_outcome(v1::OUTCOME_OK);
  switch (task.kind) {
    case v1::BenchmarkTaskConfig::XOR: {
      const int activations =
          tasks::xor_activations(task.activations, task.options.mode, decoded.hidden_count());
      const tasks::XorResult r = tasks::evaluate_xor(net, activations, task.solve_fitness);
      result.set_fitness(r.fitness);
      add_metric(result, "solved", r.solved ? 1.0 : 0.0);
      add_metric(result, "error", r.error);
      break;
    }
    case v1::BenchmarkTaskConfig::SINGLE_POLE: {
      Rng rng(seed);
      const auto steps =
          tasks::balance_single_pole(net, tasks::random_single_pole(rng), task.max_steps);
      result.set_fitness(static_cast<double>(steps));
      add_metric(result, "solved", steps == task.max_steps ? 1.0 : 0.0);
      add_metric(result, "steps", static_cast<double>(steps));
      break;
    }
    case v1::BenchmarkTaskConfig::DOUBLE_POLE: {
      const auto steps =
          tasks::balance_double_pole(net, tasks::DoublePole::standard_start(), task.max_steps);
      result.set_fitness(static_cast<double>(steps));
      add_metric(result, "solved", steps == task.max_steps ? 1.0 : 0.0);
      add_metric(result, "steps", static_cast<double>(steps));
      break;
    }
    case v1::BenchmarkTaskConfig::DOUBLE_POLE_NO_VELOCITIES: {
      // Gruau's fitness; solved only if it also balances max_steps from the
      // standard start and then survives >= 200 of the 625 starts (run only
      // when the first holds, as sinew-neat-bench checks its champions).
      result.set_fitness(tasks::gruau_fitness(net));
      net.reset();
      const auto run = tasks::balance_double_pole_no_velocities(
          net, tasks::DoublePole::standard_start(), task.max_steps);
      std::uint32_t generalization = 0;
      if (run.steps == task.max_steps)
        generalization = tasks::generalization_score(net);
      add_metric(result, "solved", generalization >= kGeneralizationToSolve ? 1.0 : 0.0);
      add_metric(result, "steps", static_cast<double>(run.steps));
      add_metric(result, "generalization", static_cast<double>(generalization));
      break;
    }
  }
  return result;
}

}  // namespace sinew::worker
