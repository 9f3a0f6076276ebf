#pragma once

#include <functional>
#include <map>
#include <vector>

#include "sinew/master/pool/TaskPool.hpp"

namespace sinew::master {

// A TaskPool that evaluates in this process, with a function given to it:
// the worker's evaluation for tests that link the physics, the benchmark
// tasks for sinew-neat-bench. The master itself never links an evaluation;
// whoever builds the pool brings one. wait() evaluates the open batch of
// lowest priority (oldest first on ties) whole, then returns it, so batches
// complete one by one in the order a pool of workers would favour.
class InProcessPool final : public TaskPool {
 public:
  // Evaluates `task` of the compiled `scenario`; the result's id is set by
  // the pool.
  using Evaluate =
      std::function<v1::Result(const v1::ScenarioConfig& scenario, const v1::Task& task)>;

  // `scenario` is the default one, of tasks without a scenario_hash.
  InProcessPool(const v1::ScenarioConfig& scenario, Evaluate evaluate);

  std::uint64_t add_scenario(const v1::ScenarioConfig& compiled) override;
  BatchId submit(std::vector<v1::Task> tasks, std::uint64_t priority) override;
  std::vector<BatchId> wait(std::chrono::milliseconds timeout) override;
  std::vector<v1::Result> take(BatchId batch) override;
  // One batch at once, evaluated where it is (no copy of its tasks).
  std::vector<v1::Result> evaluate(std::span<const v1::Task> tasks) override;
  int workers() const override { return 1; }
  double busy_seconds() const override { return busy_seconds_; }

 private:
  struct Batch {
    std::uint64_t priority = 0;
    std::vector<v1::Task> tasks;
    std::vector<v1::Result> results;
    bool done = false;
  };

  void check_scenarios(std::span<const v1::Task> tasks) const;            // else sinew::Error
  std::vector<v1::Result> evaluate_all(std::span<const v1::Task> tasks);  // timed

  Evaluate evaluate_;
  std::uint64_t default_hash_ = 0;
  std::map<std::uint64_t, v1::ScenarioConfig> scenarios_;
  std::map<BatchId, Batch> batches_;
  BatchId next_ = 1;
  double busy_seconds_ = 0;
};

}  // namespace sinew::master
