#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "ScenarioCache.hpp"
#include "sinew/v1/wire.pb.h"
#include "sinew/worker/WorkerLoop.hpp"

namespace sinew::worker {

class Watchdog;

// A result as it leaves the evaluation thread: its encoded envelope and the
// master session whose task it answers.
struct Evaluated {
  std::uint64_t session = 0;
  std::string body;
};

// Evaluates tasks on a thread of its own, one at a time, oldest first, so
// the thread that owns the socket keeps answering the master (heartbeats,
// new tasks, goodbyes) while an evaluation runs: a busy worker is never
// taken for a dead one (docs/protocol.md). It holds the scenario cache and
// the CPU watchdog of its evaluations, and applies the test-only fault
// switches a scenario carries.
//
// Results wait to be taken in bursts: they are due once as many wait as
// tasks remain queued (so the master refills the queue before it runs dry),
// or the queue is empty, or the oldest waiting result's evaluation began
// kHoldResults ago. `wake` is called, from the evaluation or watchdog
// thread, when results become due and when an evaluation is found hung;
// it must be cheap and thread-safe (an eventfd write).
class Evaluator {
 public:
  Evaluator(const WorkerOptions& options, std::function<void()> wake);
  // Lets the evaluation in hand finish; queued tasks are dropped.
  ~Evaluator();
  Evaluator(const Evaluator&) = delete;
  Evaluator& operator=(const Evaluator&) = delete;

  void push(std::uint64_t session, v1::Task task);
  // Drops the queued (not yet started) tasks of `session`.
  void drop_queued(std::uint64_t session);
  // The results due now (all of them, with `all`), oldest first.
  std::vector<Evaluated> take_due(bool all = false);
  // The task being evaluated for `session`, if any.
  std::optional<v1::TaskId> evaluating(std::uint64_t session) const;
  // Tasks of `session` queued, under evaluation, or evaluated and not yet taken.
  std::size_t outstanding(std::uint64_t session) const;
  void set_cpu_limit(std::chrono::milliseconds limit);
  // The task whose evaluation the watchdog found over its CPU limit.
  std::optional<v1::TaskId> hung() const;

  // How long a result may wait for others to go with it.
  static constexpr std::chrono::milliseconds kHoldResults{1};

 private:
  using Clock = std::chrono::steady_clock;
  struct Item {
    std::uint64_t session = 0;
    v1::Task task;
  };

  void loop();
  bool due(Clock::time_point now) const;  // with mu_ held
  // Evaluates one task: its encoded result envelope.
  std::string evaluate_task(const v1::Task& task, std::uint64_t session, Watchdog& watchdog);
  // fault_injection.slow_evaluation_ms: waits, using no CPU, unless stopped.
  void wait_unless_stopped(std::chrono::milliseconds d);

  const WorkerOptions& options_;
  std::function<void()> wake_;
  ScenarioCache cache_;            // the evaluation thread's alone
  std::uint64_t evaluations_ = 0;  // so far (WorkerOptions::test_lie_every)

  mutable std::mutex mu_;
  std::condition_variable work_;
  std::deque<Item> queue_;
  std::optional<Item> current_;  // its task's id and session, while it is evaluated
  std::vector<Evaluated> ready_;
  Clock::time_point held_since_;  // when the first of ready_ began its evaluation
  bool woken_ = false;            // the socket thread was woken for ready_
  std::chrono::milliseconds cpu_limit_;
  std::optional<v1::TaskId> hung_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace sinew::worker
