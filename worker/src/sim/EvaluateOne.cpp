#include "sinew/worker/EvaluateOne.hpp"

#include "sinew/common/Results.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/Seeds.hpp"

namespace sinew::worker {

std::uint64_t evaluation_seed_of(const v1::ChampionRecord* champion,
                                 std::optional<std::uint64_t> seed) {
  if (seed)
    return *seed;
  return champion != nullptr ? champion->seed() : 0;
}

bool replays_all_trials(const v1::ExperimentConfig& config, const v1::ChampionRecord* champion,
                        std::optional<std::uint64_t> seed) {
  return champion != nullptr && !seed && config.trials() > 1;
}

v1::Result evaluate_one(const v1::ExperimentConfig& config, const v1::Genome& genome,
                        const v1::ChampionRecord* champion, std::optional<std::uint64_t> seed,
                        const EvaluationOptions& options) {
  init_physics();
  const auto compiled = compile(compile_scenario(config.scenario()));
  if (!replays_all_trials(config, champion, seed))
    return evaluate(*compiled, genome, evaluation_seed_of(champion, seed), options);
  std::vector<v1::Result> trials;
  for (int k = 0; k < config.trials(); ++k) {
    trials.push_back(
        evaluate(*compiled, genome,
                 evaluation_seed(config.seed(), champion->generation(), champion->individual(),
                                 static_cast<std::uint32_t>(k)),
                 options));
  }
  return combine_trials(trials);
}

std::vector<TraceColumn> trace_columns(const EvaluationTrace& t) {
  const std::size_t steps = t.time.size();
  std::vector<TraceColumn> columns;
  auto column = [&](std::string name, bool integer, auto value) {
    TraceColumn c{std::move(name), integer, {}};
    c.values.reserve(steps);
    for (std::size_t k = 0; k < steps; ++k)
      c.values.push_back(value(k));
    columns.push_back(std::move(c));
  };
  column("time", false, [&](std::size_t k) { return t.time[k]; });
  const char* axes_xyz[] = {"torso_x", "torso_y", "torso_z"};
  for (std::size_t i = 0; i < 3; ++i)
    column(axes_xyz[i], false, [&](std::size_t k) { return t.torso_position[k][i]; });
  column("torso_up", false, [&](std::size_t k) { return t.torso_up[k]; });
  column("joint_gap", false, [&](std::size_t k) { return t.joint_error[k]; });
  column("contacts", true, [&](std::size_t k) { return static_cast<double>(t.contacts[k]); });
  const auto axes = static_cast<std::size_t>(t.motor_axes);
  const auto touches = static_cast<std::size_t>(t.touch_sensors);
  const auto inputs = static_cast<std::size_t>(t.network_inputs);
  for (std::size_t i = 0; i < touches; ++i)
    column("touch_" + std::to_string(i), true,
           [&](std::size_t k) { return static_cast<double>(t.touch[k * touches + i]); });
  for (std::size_t i = 0; i < axes; ++i)
    column("target_" + std::to_string(i), false,
           [&](std::size_t k) { return t.target[k * axes + i]; });
  for (std::size_t i = 0; i < axes; ++i)
    column("angle_" + std::to_string(i), false,
           [&](std::size_t k) { return t.angle[k * axes + i]; });
  for (std::size_t i = 0; i < inputs; ++i)
    column("input_" + std::to_string(i), false,
           [&](std::size_t k) { return t.inputs[k * inputs + i]; });
  return columns;
}

}  // namespace sinew::worker
