#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "sinew/master/pool/BatchEvaluator.hpp"
#include "sinew/v1/config.pb.h"
#include "sinew/v1/wire.pb.h"

namespace sinew::master {

// A pool of evaluators that serves the batches of several runs at once
// (issue 13: one pool, many runs). Each run submits its generation's tasks
// as one batch and collects the results when the batch is complete; the
// pool interleaves every open batch on its workers, so no worker idles while
// any run has a task waiting.
//
// Tasks name their run (TaskId.run) and their scenario by hash
// (Task.scenario_hash, of a scenario given to add_scenario() first), so
// tasks of different runs never collide and a worker is sent each scenario
// once. Workers take queued tasks in order of priority (lowest first;
// within one priority, in submission order): a study passes each batch's
// generation, so the run furthest behind is served first.
//
// A task without a scenario_hash is of the pool's default scenario (the
// one a Dispatcher is constructed with), so one run needs no add_scenario().
//
// Single-threaded, like the runs it serves: all work happens inside wait()
// (and evaluate()).
class TaskPool : public BatchEvaluator {
 public:
  using BatchId = std::uint64_t;

  // Makes a compiled scenario known to the pool; returns its hash
  // (sinew::scenario_hash), which tasks of it carry. Adding one twice is harmless.
  virtual std::uint64_t add_scenario(const v1::ScenarioConfig& compiled) = 0;

  // Queues a batch. Every task has TaskId.run, generation, individual and
  // trial unique among the open batches, and a scenario_hash added before.
  // Throws sinew::Error if not (a programming error, not a peer's).
  virtual BatchId submit(std::vector<v1::Task> tasks, std::uint64_t priority) = 0;

  // Serves workers until some submitted batch is complete or `timeout`
  // passes; returns every complete batch not yet taken, in submission order.
  // Throws Interrupted if a stop was requested.
  virtual std::vector<BatchId> wait(std::chrono::milliseconds timeout) = 0;

  // The results of a complete batch, results[i] for its tasks[i], ids as
  // submitted; the pool forgets the batch.
  virtual std::vector<v1::Result> take(BatchId batch) = 0;
  // The worker that gave each result of a complete batch not yet taken,
  // [i] for tasks[i] (0: none, as for a task scored failed); empty if the
  // pool does not tell (an in-process pool).
  virtual std::vector<std::uint64_t> sources(BatchId) const { return {}; }

  // busy_seconds() (BatchEvaluator): a pool counts them, for utilisation.

  // BatchEvaluator: submit at priority 0, wait until complete, take.
  std::vector<v1::Result> evaluate(std::span<const v1::Task> tasks) override;
  std::vector<std::uint64_t> last_sources() const override { return last_sources_; }

 private:
  std::vector<std::uint64_t> last_sources_;  // of evaluate()'s batch
};

}  // namespace sinew::master
