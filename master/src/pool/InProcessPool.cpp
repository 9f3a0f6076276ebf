#include "sinew/master/pool/InProcessPool.hpp"

#include <algorithm>
#include <chrono>

#include "sinew/common/Error.hpp"
#include "sinew/common/Scenario.hpp"

namespace sinew::master {

InProcessPool::InProcessPool(const v1::ScenarioConfig& scenario, Evaluate evaluate)
    : evaluate_(std::move(evaluate)) {
  default_hash_ = add_scenario(scenario);
}

std::uint64_t InProcessPool::add_scenario(const v1::ScenarioConfig& compiled) {
  const std::uint64_t hash = scenario_hash(compiled);
  scenarios_.emplace(hash, compiled);
  return hash;
}

void InProcessPool::check_scenarios(std::span<const v1::Task> tasks) const {
  for (const auto& t : tasks) {
    if (t.has_scenario_hash() && !scenarios_.contains(t.scenario_hash()))
      throw Error("a task of an unknown scenario " + std::to_string(t.scenario_hash()));
  }
}

TaskPool::BatchId InProcessPool::submit(std::vector<v1::Task> tasks, std::uint64_t priority) {
  check_scenarios(tasks);
  const BatchId id = next_++;
  batches_[id] = Batch{priority, std::move(tasks), {}, false};
  return id;
}

std::vector<TaskPool::BatchId> InProcessPool::wait(std::chrono::milliseconds) {
  // The open batch a pool serves first: lowest priority, then oldest.
  auto next = batches_.end();
  for (auto it = batches_.begin(); it != batches_.end(); ++it) {
    if (!it->second.done && (next == batches_.end() || it->second.priority < next->second.priority))
      next = it;
  }
  if (next != batches_.end()) {
    Batch& b = next->second;
    b.results = evaluate_all(b.tasks);
    b.done = true;
  }
  std::vector<BatchId> done;
  for (const auto& [id, b] : batches_) {
    if (b.done)
      done.push_back(id);
  }
  return done;
}

std::vector<v1::Result> InProcessPool::evaluate(std::span<const v1::Task> tasks) {
  check_scenarios(tasks);
  return evaluate_all(tasks);
}

std::vector<v1::Result> InProcessPool::evaluate_all(std::span<const v1::Task> tasks) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<v1::Result> results;
  results.reserve(tasks.size());
  for (const auto& task : tasks) {
    const std::uint64_t hash = task.has_scenario_hash() ? task.scenario_hash() : default_hash_;
    results.push_back(evaluate_(scenarios_.at(hash), task));
    *results.back().mutable_id() = task.id();
  }
  busy_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return results;
}

std::vector<v1::Result> InProcessPool::take(BatchId batch) {
  auto it = batches_.find(batch);
  if (it == batches_.end() || !it->second.done)
    throw Error("batch " + std::to_string(batch) + " is not complete");
  std::vector<v1::Result> results = std::move(it->second.results);
  batches_.erase(it);
  return results;
}

}  // namespace sinew::master
