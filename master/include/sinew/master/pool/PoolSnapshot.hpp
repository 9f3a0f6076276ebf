#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sinew::master {

// Counters of what peers did, for the log and reliability tests.
struct DispatcherStats {
  std::uint64_t tasks_sent = 0;
  std::uint64_t results_accepted = 0;
  std::uint64_t results_duplicate = 0;   // late or repeated results, dropped
  std::uint64_t results_invalid = 0;     // unknown task, wrong worker, non-finite fitness
  std::uint64_t messages_malformed = 0;  // bad header, oversized, unparsable
  std::uint64_t workers_joined = 0;
  std::uint64_t workers_rejected = 0;
  std::uint64_t workers_expired = 0;
  std::uint64_t tasks_requeued = 0;
  std::uint64_t tasks_failed = 0;      // gave up after max_attempts (or max_silent_losses)
  std::uint64_t deadlines_missed = 0;  // tasks sent again because the first went unanswered
  std::uint64_t deadlines_kept =
      0;  // tasks past their deadline kept by a worker still evaluating them
  std::uint64_t workers_died = 0;       // sessions ended by evidence that their process died
  std::uint64_t evaluations_hung = 0;   // tasks a worker's CPU watchdog abandoned
  std::uint64_t workers_dropped = 0;    // sent invalid results: refused for the rest of the run
  std::uint64_t worker_errors = 0;      // OUTCOME_INTERNAL_ERROR answers (charged to the worker)
  std::uint64_t backups_sent = 0;       // copies of a straggler's task sent to an idle worker
  std::uint64_t results_verified = 0;   // results evaluated again and found equal (verify_fraction)
  std::uint64_t verify_mismatches = 0;  // two workers disagreed: a third decided
  std::uint64_t verify_skipped = 0;     // no second worker was there to verify with
  std::uint64_t results_redone = 0;     // accepted results of an outvoted worker, evaluated again
  std::uint64_t scenarios_sent =
      0;  // tasks that carried their scenario (once per session and hash)
  std::uint64_t calibrations_sent = 0;   // calibration tasks sent (docs/reliability.md)
  std::uint64_t workers_calibrated = 0;  // sessions admitted: their calibration bits matched
  std::uint64_t workers_refused = 0;  // sessions refused: calibration bits differed, or no answer
};

// A worker serving a pool, as a live view shows it (the dashboard).
struct WorkerView {
  std::uint64_t session = 0;  // unique for the pool's life
  std::string worker_id;
  std::string host;
  std::uint32_t slots = 0;
  std::uint64_t results = 0;  // valid results delivered
  std::size_t held = 0;       // tasks it holds now
  double silent_seconds = 0;  // since its last message
  bool calibrating = false;
};

// A pool of workers at a moment: a plain value, copied out of the thread
// that serves the pool for whoever shows it (the dashboard), so nothing
// above the pool reads the transport itself.
struct PoolSnapshot {
  DispatcherStats counters;
  std::size_t queued = 0;
  double busy_seconds = 0;
  std::vector<WorkerView> workers;
};

}  // namespace sinew::master
