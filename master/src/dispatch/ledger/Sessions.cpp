// The Ledger's sessions: opened, heartbeating (naming what they evaluate),
// ended, dead; what the loss of each costs the tasks it held
// (docs/reliability.md, "Liveness: busy is not dead").

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "dispatch/ledger/Serials.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/master/dispatch/Ledger.hpp"

namespace sinew::master {

using ledger::contains;
using ledger::distinct;

void Ledger::open(Serial serial, std::uint32_t slots, std::string worker_id, TimePoint now) {
  Session& s = sessions_[serial];
  s.slots = std::max<std::uint32_t>(slots, 1);
  s.worker_id = std::move(worker_id);
  begin_vetting(serial, s);
  refresh(serial, s, now);
}

void Ledger::heartbeat(Serial serial, const v1::TaskId* evaluating) {
  auto it = sessions_.find(serial);
  if (it == sessions_.end())
    return;
  Session& s = it->second;
  ++s.heartbeats;
  s.evaluating.reset();
  s.evaluating_calibration = false;
  if (evaluating == nullptr)
    return;
  if (evaluating->generation() == kCalibrationGeneration) {
    s.evaluating_calibration = s.calibration_sent.has_value();
    return;
  }
  // Only a task it holds: a worker names what it evaluates, not what it may claim.
  auto key = keys_.find(TaskKey::of(*evaluating));
  if (key != keys_.end() && s.outstanding.contains(key->second))
    s.evaluating = key->second;
}

bool Ledger::counts(const Session& s, Ref ref) {
  if (s.results_ok > 0 || s.trusted)
    return true;
  // An unproven worker's first loss of a task is forgiven: it may be a
  // stranger, not a genome that kills workers.
  return state_of(ref)->unproven_losses++ > 0;
}

std::optional<Ledger::Ref> Ledger::lost_task(const Session& s, const std::vector<Ref>& held) const {
  if (s.evaluating && std::find(held.begin(), held.end(), *s.evaluating) != held.end())
    return s.evaluating;
  if (held.size() == 1)
    return held.front();
  return std::nullopt;
}

void Ledger::end(Serial serial, Ending why, TimePoint now) {
  auto it = sessions_.find(serial);
  if (it == sessions_.end())
    return;
  Session& s = it->second;
  ++stats_.workers_expired;
  if (why == Ending::kDied)
    ++stats_.workers_died;
  // The tasks it held alone (a task another session still holds, a backup
  // copy, stays with it). The one it lost (the one its heartbeats named,
  // else its only one) is charged an attempt if its process died, a silent
  // loss if it went silent or was cut off; the others go back at no cost.
  // A session lost holding several and naming none may have been running
  // any of them, so none is charged; each goes out alone from now on, where
  // a genome that kills its worker is charged every time and runs out of
  // attempts (or silent losses), and the tasks that happened to share a
  // worker with it are never charged.
  std::vector<Ref> held;
  for (Ref ref : s.outstanding) {
    const auto& active = state_of(ref)->active;
    if (std::any_of(active.begin(), active.end(),
                    [serial](const Holder& h) { return h.session == serial; }))
      held.push_back(ref);
  }
  const bool clean = why == Ending::kGoodbye || why == Ending::kDropped;
  const std::optional<Ref> lost = clean ? std::nullopt : lost_task(s, held);
  std::optional<Ref> silently_lost;
  for (Ref ref : held) {
    release(ref, serial);
    TaskState& t = *state_of(ref);
    if (!t.active.empty())
      continue;
    Cost cost = Cost::kNothing;
    if (ref == lost && counts(s, ref)) {
      cost = why == Ending::kDied ? Cost::kAttempt : Cost::kSilentLoss;
      if (cost == Cost::kSilentLoss)
        silently_lost = ref;
    } else if (!lost && held.size() > 1) {
      t.suspect = true;
    }
    requeue(ref, to_string(why), cost);
  }
  if (why == Ending::kSilent || why == Ending::kUnreachable || why == Ending::kHelloAgain) {
    prune_obituaries(now);
    obituaries_[serial] = {now, silently_lost};
  }
  s.outstanding.clear();
  s.suspects.clear();
  refresh(serial, s, now);
  hungry_.erase(serial);
  if (s.results_ok > 0)
    --proven_;
  forget_calibration(serial, s, why);
  sessions_.erase(it);
}

void Ledger::prune_obituaries(TimePoint now) {
  std::erase_if(obituaries_, [&](const auto& entry) {
    return now - entry.second.ended > 2 * options_.liveness_window;
  });
}

bool Ledger::died(Serial serial, const std::string& what, TimePoint now) {
  if (auto open = sessions_.find(serial); open != sessions_.end()) {
    if (log_budget(now))
      spdlog::warn("worker {} died ({})", open->second.worker_id, what);
    end(serial, Ending::kDied, now);
    return true;
  }
  prune_obituaries(now);
  auto it = obituaries_.find(serial);
  if (it == obituaries_.end())
    return false;
  const std::optional<Ref> lost = it->second.lost;
  obituaries_.erase(it);
  ++stats_.workers_died;
  if (lost)
    charge_after_silence(*lost, what);
  return true;
}

void Ledger::charge_after_silence(Ref ref, const std::string& what) {
  Batch* b = batch_of(ref);
  if (b == nullptr || b->results[ref.index])
    return;  // settled meanwhile
  TaskState& t = b->state[ref.index];
  if (t.silent_losses > 0)
    --t.silent_losses;
  const std::string why = "its process died (" + what + ")";
  if (t.charges + 1 < options_.max_attempts || !t.queued) {
    ++t.charges;  // a worker holds it again, or it has attempts left: its next loss decides
    t.evidence = why;
    return;
  }
  dequeue(ref);
  requeue(ref, why, Cost::kAttempt);
}

void Ledger::abandoned(Serial serial, const v1::TaskId& task, TimePoint now) {
  auto sit = sessions_.find(serial);
  if (sit == sessions_.end())
    return;
  Session& s = sit->second;
  if (task.generation() == kCalibrationGeneration) {
    end(serial, Ending::kDied, now);  // forget_calibration() charges its check
    return;
  }
  auto key = keys_.find(TaskKey::of(task));
  if (key == keys_.end() || !s.outstanding.contains(key->second))
    return;  // not a task it holds: its goodbye blames nothing
  const Ref ref = key->second;
  ++stats_.evaluations_hung;
  if (log_budget(now)) {
    spdlog::warn("worker {} abandoned {}: its evaluation used more than {} ms of CPU time",
                 s.worker_id, describe(ref), options_.evaluation_cpu_limit.count());
  }
  unhold(serial, s, ref, now);
  release(ref, serial);
  if (state_of(ref)->active.empty()) {
    requeue(ref, "its evaluation used more CPU time than dispatch.evaluation_cpu_limit_ms",
            counts(s, ref) ? Cost::kAttempt : Cost::kNothing);
  }
}

bool Ledger::ready_proven(Serial serial) const {
  auto it = sessions_.find(serial);
  return it != sessions_.end() && it->second.results_ok > 0;
}

bool Ledger::someone_else_ready(const std::vector<Serial>& excluded) const {
  std::size_t there = 0;
  for (Serial e : distinct(excluded))
    there += sessions_.contains(e) ? 1 : 0;
  return sessions_.size() > there;
}

bool Ledger::error_charges(Ref ref, const Session& s, TimePoint now) {
  const TaskState& t = *state_of(ref);
  if (someone_else_ready(t.failed_by))
    return false;
  // A stranger alone (say, before the honest workers have joined) cannot
  // use up a task's attempts at once: the task first waits a liveness
  // window for a worker that has not failed it. A proven worker's
  // failure, with no one else there, is the genome's.
  return s.results_ok > 0 || now - t.first_failure >= options_.liveness_window;
}

bool Ledger::may_give(Ref ref, Serial serial, const Session& s, TimePoint now) {
  if (!contains(state_of(ref)->failed_by, serial))
    return true;
  return error_charges(ref, s, now);
}

}  // namespace sinew::master
