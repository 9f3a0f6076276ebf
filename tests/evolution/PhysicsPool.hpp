#pragma once

// master::InProcessPool with the worker's simulation linked in, as only
// tests may: the evaluation a worker would run, without sockets.

#include <map>
#include <memory>

#include "sinew/common/Scenario.hpp"
#include "sinew/master/pool/InProcessPool.hpp"
#include "sinew/worker/Simulation.hpp"

namespace sinew::test {

inline master::InProcessPool physics_pool(const v1::ScenarioConfig& scenario) {
  worker::init_physics();
  // Compiled once per scenario, as a worker keeps them by hash.
  auto compiled =
      std::make_shared<std::map<std::uint64_t, std::shared_ptr<const worker::CompiledScenario>>>();
  return master::InProcessPool(
      compile_scenario(scenario), [compiled](const v1::ScenarioConfig& s, const v1::Task& task) {
        auto& slot = (*compiled)[scenario_hash(s)];
        if (!slot)
          slot = worker::compile(s);
        worker::EvaluationOptions options;
        options.solve_test = task.solve_test();  // as the worker loop passes it
        return worker::evaluate(*slot, task.genome(), task.seed(), options);
      });
}

}  // namespace sinew::test
