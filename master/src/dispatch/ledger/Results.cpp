// The Ledger's results: validated, accepted, or charged to the worker
// (invalid results, internal errors).

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "dispatch/ledger/Serials.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/master/dispatch/Ledger.hpp"

namespace sinew::master {

using ledger::contains;

Ledger::Verdict Ledger::result(Serial serial, v1::Result result, TimePoint now) {
  auto sit = sessions_.find(serial);
  if (sit == sessions_.end()) {
    ++stats_.results_invalid;
    return Verdict::kNotHolder;
  }
  Session& s = sit->second;
  if (result.id().generation() == kCalibrationGeneration)
    return calibration_result(serial, s, std::move(result), now);
  auto kit = keys_.find(TaskKey::of(result.id()));
  if (kit == keys_.end()) {
    ++stats_.results_duplicate;  // a taken batch's result, or an id never issued
    return Verdict::kStale;
  }
  const Ref ref = kit->second;
  Batch& b = *batch_of(ref);
  TaskState& t = b.state[ref.index];
  // Only a session sent the task may answer it: a socket that said hello
  // again, or a worker whose session ended, holds no claim.
  if (!contains(t.holders, serial)) {
    ++stats_.results_invalid;
    return Verdict::kNotHolder;
  }
  note_evaluation_time(s, result.wall_seconds());
  unhold(serial, s, ref, now);
  if (b.results[ref.index]) {
    release(ref, serial);
    ++stats_.results_duplicate;
    return Verdict::kDuplicate;
  }
  if (const std::string why = invalid_reason(result); !why.empty()) {
    ++stats_.results_invalid;
    release(ref, serial);
    if (t.active.empty())
      requeue(ref, "invalid result", Cost::kNothing);
    drop(serial, why + " for " + describe(ref), now);
    return Verdict::kInvalid;
  }
  if (result.outcome() == v1::OUTCOME_INTERNAL_ERROR) {
    on_worker_error(ref, serial, s, result, now);
    return Verdict::kWorkerError;
  }
  const auto mine = std::find_if(t.active.begin(), t.active.end(),
                                 [serial](const Holder& h) { return h.session == serial; });
  if (mine != t.active.end()) {
    const double turnaround = std::chrono::duration<double>(now - mine->sent_at).count();
    ++turnarounds_;
    mean_turnaround_s_ += (turnaround - mean_turnaround_s_) / static_cast<double>(turnarounds_);
  }
  warn_if_near_cpu_limit(s, result.wall_seconds());
  if (t.verify) {
    const bool again = voted(ref, serial);
    if (!settle_vote(ref, serial, s, result, now))
      return again ? Verdict::kDuplicate : Verdict::kPending;
  }
  accept(ref, serial, s, std::move(result), now);
  // An evaluation is a function of the task: a worker that failed this
  // one, which another worker evaluated, is at fault, not the task.
  const std::vector<Serial> failed = t.failed_by;
  for (Serial f : failed) {
    if (sessions_.contains(f)) {
      drop(f, "failed " + describe(ref) + ", which worker " + s.worker_id + " evaluated", now);
    }
  }
  return Verdict::kAccepted;
}

void Ledger::accept(Ref ref, Serial serial, Session& s, v1::Result result, TimePoint now) {
  Batch& b = *batch_of(ref);
  TaskState& t = b.state[ref.index];
  b.results[ref.index] = std::move(result);
  t.answered_by = serial;
  t.active.clear();  // other copies' answers are duplicates now
  reindex(ref);
  dequeue(ref);  // put back after a deadline, and answered by its first holder after all
  if (s.results_ok++ == 0)
    ++proven_;
  refresh(serial, s, now);
  ++stats_.results_accepted;
  finish(ref);
}

void Ledger::warn_if_near_cpu_limit(const Session& s, double wall_seconds) {
  // An evaluation that uses more CPU time than the limit is ended as hung
  // by its worker's watchdog and charged an attempt. Its wall time is at
  // least its CPU time: say so once, while there is still margin.
  const double limit_s = std::chrono::duration<double>(options_.evaluation_cpu_limit).count();
  if (warned_near_cpu_limit_ || !(wall_seconds > 0.5 * limit_s))
    return;
  warned_near_cpu_limit_ = true;
  spdlog::warn(
      "an evaluation took {:.2f} s on worker {}, over half of the {:.2f} s of CPU time an "
      "evaluation may use before its worker ends it as hung (dispatch.evaluation_cpu_limit_ms): "
      "raise it",
      wall_seconds, s.worker_id, limit_s);
}

void Ledger::on_worker_error(Ref ref, Serial serial, Session& s, const v1::Result& result,
                             TimePoint now) {
  TaskState& t = *state_of(ref);
  ++stats_.worker_errors;
  const std::string& error = result.error();  // sanitised by the transport
  if (log_budget(now))
    spdlog::warn("worker {} failed {}: {}", s.worker_id, describe(ref), error);
  release(ref, serial);
  if (t.failed_by.empty())
    t.first_failure = now;
  t.failed_by.push_back(serial);
  if (!t.active.empty())
    return;  // another copy is out
  // The worker is charged, not the task, while a worker that has not
  // failed it is there to take it; when every worker has failed it, each
  // failure counts and the task is scored failed after max_attempts.
  requeue(ref, "worker error: " + error,
          error_charges(ref, s, now) ? Cost::kAttempt : Cost::kNothing);
}

}  // namespace sinew::master
