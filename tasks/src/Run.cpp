#include <cctype>
#include <string>

#include "sinew/common/Results.hpp"
#include "sinew/common/neat/Decode.hpp"
#include "sinew/tasks/Task.hpp"

namespace sinew::tasks {

v1::Result run_task(const TaskModel& task, const v1::Genome& genome, std::uint64_t seed,
                    bool solve_test) {
  v1::Result result;
  std::string what = v1::BenchmarkTaskConfig::Kind_Name(task.rules.kind);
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
  const TaskScore s = solve_test ? champion_test(task.rules, net, decoded.hidden_count(), seed)
                                 : score_task(task.rules, net, decoded.hidden_count(), seed);
  result.set_outcome(v1::OUTCOME_OK);
  result.set_fitness(s.fitness);
  add_metric(result, "solved", s.solved ? 1.0 : 0.0);
  const bool tested = champion_tested(task.rules.kind);
  if (task.rules.kind == v1::BenchmarkTaskConfig::XOR) {
    add_metric(result, "error", s.error);
  } else if (!tested || solve_test) {
    add_metric(result, "steps", static_cast<double>(s.steps));
  }
  if (tested && solve_test)
    add_metric(result, "generalization", static_cast<double>(s.generalization));
  return result;
}

}  // namespace sinew::tasks
