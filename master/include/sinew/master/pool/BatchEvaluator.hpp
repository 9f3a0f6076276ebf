#pragma once

#include <span>
#include <vector>

#include "sinew/v1/wire.pb.h"

namespace sinew::master {

// One seam between evolution and evaluation (as SharpNEAT's batch
// evaluators): the evolutionary loop hands over a generation's tasks and gets
// one result per task, in task order, however and wherever they were run. The
// ZeroMQ dispatcher and InProcessPool are two (both TaskPools, which serve
// several runs' batches at once).
class BatchEvaluator {
 public:
  virtual ~BatchEvaluator() = default;

  // Evaluates every task and returns results[i] for tasks[i]. Blocks until
  // all are done. Throws Interrupted if a stop was requested meanwhile.
  virtual std::vector<v1::Result> evaluate(std::span<const v1::Task> tasks) = 0;

  // Workers (or evaluation slots) currently serving, for the progress line.
  virtual int workers() const = 0;

  // Slot-seconds workers have spent holding tasks (evaluation time summed
  // over slots) since the evaluator started, for pool utilisation (busy
  // worker time over wall time); 0 if it does not count them.
  virtual double busy_seconds() const { return 0.0; }

  // The worker that gave each result of the last evaluate(), [i] for
  // results[i] (0: none known); empty if the evaluator does not tell.
  virtual std::vector<std::uint64_t> last_sources() const { return {}; }
  // Workers proven to have lied since the last call (dispatch.verify_fraction),
  // named as last_sources() names them: a run undoes their results
  // (RunLoop::undo).
  virtual std::vector<std::uint64_t> take_liars() { return {}; }
};

// Thrown out of evaluate() when the run is asked to stop (SIGINT/SIGTERM).
struct Interrupted {};

}  // namespace sinew::master
