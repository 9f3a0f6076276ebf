#include "sinew/master/dispatch/Ledger.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "sinew/common/Error.hpp"

namespace sinew::master {

namespace {

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;  // splitmix64's finaliser
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Whether a task is among the share `fraction` chosen for verification: a
// hash of its evaluation seed (itself from the run's seed) and its id, so
// the choice depends only on the config and seed, and draws nothing from
// the breeding random streams.
bool chosen_for_verification(const v1::Task& task, double fraction) {
  if (!(fraction > 0.0))
    return false;
  const std::uint64_t x = mix(task.seed() ^ (std::uint64_t{task.id().generation()} << 40) ^
                              (std::uint64_t{task.id().run()} << 56) ^
                              (std::uint64_t{task.id().individual()} << 16) ^ task.id().trial());
  return static_cast<double>(x >> 11) * 0x1.0p-53 < fraction;
}

bool contains(const std::vector<std::uint64_t>& serials, std::uint64_t serial) {
  return std::find(serials.begin(), serials.end(), serial) != serials.end();
}

std::vector<std::uint64_t> distinct(std::vector<std::uint64_t> serials) {
  std::sort(serials.begin(), serials.end());
  serials.erase(std::unique(serials.begin(), serials.end()), serials.end());
  return serials;
}

}  // namespace

std::size_t TaskKeyHash::operator()(const TaskKey& k) const noexcept {
  const std::uint64_t a = (std::uint64_t{k.run} << 32) | k.generation;
  const std::uint64_t b = (std::uint64_t{k.individual} << 32) | k.trial;
  return static_cast<std::size_t>(mix(a ^ mix(b)));
}

LedgerOptions LedgerOptions::from(const v1::DispatchConfig& config, double first_deadline_s) {
  LedgerOptions o;
  o.max_attempts = static_cast<std::uint32_t>(config.max_attempts());
  o.max_silent_losses = static_cast<std::uint32_t>(config.max_silent_losses());
  o.evaluation_cpu_limit = std::chrono::milliseconds(config.evaluation_cpu_limit_ms());
  o.prefetch = static_cast<std::uint32_t>(config.prefetch());
  o.queue_s = config.queue_ms() / 1000.0;
  o.verify_fraction = config.verify_fraction();
  o.liveness_window = std::chrono::milliseconds(config.heartbeat_interval_ms()) * config.liveness();
  o.min_task_deadline = std::chrono::milliseconds(config.min_task_deadline_ms());
  o.first_deadline_s = first_deadline_s;
  return o;
}

const char* Ledger::to_string(Ending why) {
  switch (why) {
    case Ending::kGoodbye:
      return "said goodbye";
    case Ending::kDropped:
      return "dropped for its results";
    case Ending::kHelloAgain:
      return "said hello again";
    case Ending::kSilent:
      return "silent past its liveness";
    case Ending::kUnreachable:
      return "unreachable";
    case Ending::kDied:
      return "its process died";
  }
  return "ended";
}

Ledger::Ledger(LedgerOptions options) : options_(std::move(options)) {}

bool Ledger::same_result(const v1::Result& a, const v1::Result& b) {
  v1::Result x = a;
  v1::Result y = b;
  for (v1::Result* r : {&x, &y}) {
    r->clear_id();
    r->clear_wall_seconds();
  }
  return x.SerializeAsString() == y.SerializeAsString();
}

std::string Ledger::invalid_reason(const v1::Result& result) {
  if (!v1::Outcome_IsValid(result.outcome()) || result.outcome() == v1::OUTCOME_FAILED) {
    return "an outcome a worker never gives";
  }
  if (!std::isfinite(result.fitness())) {
    return "a non-finite fitness";
  }
  if (result.metrics_size() > 256) {
    return "over 256 metrics";
  }
  // An evaluation that ran (OK or unstable) always reports its metrics; a
  // result without them did not come from an evaluation.
  const bool evaluated =
      result.outcome() == v1::OUTCOME_OK || result.outcome() == v1::OUTCOME_UNSTABLE;
  if (evaluated && result.metrics_size() == 0) {
    return "no metrics";
  }
  for (const auto& m : result.metrics()) {
    if (!std::isfinite(m.value()) || m.name().size() > 64) {
      return "a non-finite or oversized metric";
    }
  }
  return "";
}

// --- Bookkeeping -----------------------------------------------------------

Ledger::Batch* Ledger::batch_of(Ref ref) {
  auto it = batches_.find(ref.batch);
  return it == batches_.end() ? nullptr : &it->second;
}

Ledger::TaskState* Ledger::state_of(Ref ref) {
  Batch* b = batch_of(ref);
  return b == nullptr || ref.index >= b->state.size() ? nullptr : &b->state[ref.index];
}

std::string Ledger::describe(Ref ref) {
  const Batch* b = batch_of(ref);
  if (b == nullptr)
    return "a finished task";
  const v1::TaskId& id = b->tasks[ref.index].id();
  std::string out = "individual " + std::to_string(id.individual());
  if (id.trial() != 0)
    out += " trial " + std::to_string(id.trial());
  out += " of generation " + std::to_string(id.generation());
  if (id.run() != 0)
    out += " of run " + std::to_string(id.run());
  return out;
}

bool Ledger::log_budget(TimePoint now) {
  // Warnings about tasks and workers: at most 10 a second, so a hostile
  // or broken peer cannot flood the log (the counters keep the rest).
  if (now - log_window_ >= std::chrono::seconds(1)) {
    log_window_ = now;
    logs_in_window_ = 0;
  }
  return ++logs_in_window_ <= 10;
}

std::size_t Ledger::credit(const Session& s) const {
  if (s.vetting)
    return 0;  // calibration first: no task until admitted
  // On probation until its first valid result: one task at a time.
  if (s.results_ok == 0)
    return 1;
  std::size_t extra = options_.prefetch;
  if (options_.queue_s > 0 && extra > 1) {
    // As many as its slots evaluate in queue_s; a worker that reports no
    // time (or a liar reporting 0) gets the most.
    const double per_task_s = std::max(s.evaluation_s, 1e-7) / s.slots;
    const double wanted = std::ceil(options_.queue_s / per_task_s);
    extra = static_cast<std::size_t>(std::clamp(wanted, 1.0, static_cast<double>(extra)));
  }
  return s.slots + extra;
}

void Ledger::note_evaluation_time(Session& s, double wall_seconds) {
  if (!(wall_seconds >= 0.0) || !std::isfinite(wall_seconds))
    return;  // timing only: a nonsense value changes nothing
  s.evaluation_s =
      s.results_ok == 0 ? wall_seconds : s.evaluation_s + 0.2 * (wall_seconds - s.evaluation_s);
}

void Ledger::refresh(Serial serial, Session& s, TimePoint now) {
  busy_s_ +=
      std::chrono::duration<double>(now - busy_since_).count() * static_cast<double>(busy_slots_);
  busy_since_ = now;
  const std::size_t in_use = std::min<std::size_t>(s.outstanding.size(), s.slots);
  busy_slots_ = busy_slots_ - s.busy + in_use;
  s.busy = in_use;
  if (s.outstanding.size() < credit(s)) {
    hungry_.insert(serial);
  } else {
    hungry_.erase(serial);
  }
}

double Ledger::busy_seconds(TimePoint now) const {
  if (busy_slots_ == 0)
    return busy_s_;
  return busy_s_ + std::chrono::duration<double>(now - busy_since_).count() *
                       static_cast<double>(busy_slots_);
}

std::size_t Ledger::held(Serial session) const {
  auto it = sessions_.find(session);
  return it == sessions_.end() ? 0 : it->second.outstanding.size();
}

std::optional<Ledger::SessionInfo> Ledger::session_info(Serial session) const {
  auto it = sessions_.find(session);
  if (it == sessions_.end())
    return std::nullopt;
  const Session& s = it->second;
  return SessionInfo{s.slots, s.results_ok, s.outstanding.size(), s.vetting};
}

void Ledger::hold(Serial serial, Session& s, Ref ref, TimePoint now) {
  s.outstanding.insert(ref);
  if (state_of(ref)->suspect)
    s.suspects.insert(ref);
  refresh(serial, s, now);
}

void Ledger::unhold(Serial serial, Session& s, Ref ref, TimePoint now) {
  s.suspects.erase(ref);
  if (s.outstanding.erase(ref) > 0)
    refresh(serial, s, now);
}

void Ledger::reindex(Ref ref) {
  TaskState& t = *state_of(ref);
  if (t.in_flight) {
    in_flight_.erase({*t.in_flight, ref});
    t.in_flight.reset();
  }
  if (t.active.empty() || batch_of(ref)->results[ref.index])
    return;
  TimePoint latest = t.active.front().sent_at;
  for (const Holder& h : t.active)
    latest = std::max(latest, h.sent_at);
  t.in_flight = latest;
  in_flight_.insert({latest, ref});
}

void Ledger::release(Ref ref, Serial serial) {
  auto& active = state_of(ref)->active;
  active.erase(std::remove_if(active.begin(), active.end(),
                              [serial](const Holder& h) { return h.session == serial; }),
               active.end());
  reindex(ref);
}

void Ledger::enqueue(Ref ref, bool front) {
  TaskState& t = *state_of(ref);
  const QueuePos pos{batch_of(ref)->priority, front ? next_front_-- : next_back_++};
  queue_.emplace(pos, ref);
  t.queued = pos;
}

void Ledger::dequeue(Ref ref) {
  TaskState& t = *state_of(ref);
  if (t.queued) {
    queue_.erase(*t.queued);
    t.queued.reset();
  }
}

void Ledger::finish(Ref ref) {
  Batch& b = *batch_of(ref);
  if (++b.done == b.tasks.size())
    complete_.insert(ref.batch);
}

void Ledger::requeue(Ref ref, const std::string& why, Cost cost) {
  Batch& b = *batch_of(ref);
  TaskState& t = b.state[ref.index];
  if (b.results[ref.index] || t.queued)
    return;  // settled, or already waiting for a worker
  t.active.clear();
  t.overdue = false;
  reindex(ref);
  if (cost == Cost::kAttempt) {
    ++t.charges;
    t.evidence = why;
  }
  if (cost == Cost::kSilentLoss)
    ++t.silent_losses;
  const bool out_of_attempts = t.charges >= options_.max_attempts;
  if (out_of_attempts || t.silent_losses >= options_.max_silent_losses) {
    v1::Result failed;
    *failed.mutable_id() = b.tasks[ref.index].id();
    failed.set_outcome(v1::OUTCOME_FAILED);
    failed.set_fitness(0.0);
    failed.set_error(out_of_attempts
                         ? "gave up after " + std::to_string(t.charges) +
                               " attempts; last: " + t.evidence
                         : "gave up after " + std::to_string(t.silent_losses) +
                               " workers went silent while evaluating it; last: " + why);
    b.results[ref.index] = std::move(failed);
    ++stats_.tasks_failed;
    spdlog::warn("{} scored failed ({})", describe(ref), b.results[ref.index]->error());
    finish(ref);
    return;
  }
  enqueue(ref, true);
  ++stats_.tasks_requeued;
}

// --- Sessions --------------------------------------------------------------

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

bool Ledger::voted(Ref ref, Serial serial) {
  const auto& votes = state_of(ref)->votes;
  return std::any_of(votes.begin(), votes.end(),
                     [serial](const Vote& v) { return v.session == serial; });
}

std::vector<Ledger::Serial> Ledger::opinions_given(const TaskState& t) {
  std::vector<Serial> sessions = t.failed_by;
  for (const Vote& v : t.votes)
    sessions.push_back(v.session);
  return sessions;
}

bool Ledger::proven_for(Ref ref, TimePoint now) {
  // A proven session that may still give this task its opinion: one that
  // has neither voted on it nor failed it, or one that failed it but may
  // take it again (no one else is there).
  const TaskState& t = *state_of(ref);
  const std::vector<Serial> excluded = opinions_given(t);
  std::size_t excluded_proven = 0;
  for (Serial e : distinct(excluded))
    excluded_proven += ready_proven(e) ? 1 : 0;
  if (proven_ > excluded_proven)
    return true;
  for (Serial f : distinct(t.failed_by)) {
    if (ready_proven(f) && !voted(ref, f) && error_charges(ref, sessions_.at(f), now))
      return true;
  }
  return false;
}

// --- Giving tasks ----------------------------------------------------------

Ledger::BatchId Ledger::submit(std::vector<v1::Task> tasks, std::uint64_t priority) {
  const BatchId id = next_batch_;
  std::vector<TaskKey> added;
  added.reserve(tasks.size());
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const TaskKey key = TaskKey::of(tasks[i].id());
    if (!keys_.emplace(key, Ref{id, static_cast<std::uint32_t>(i)}).second) {
      for (const TaskKey& k : added)
        keys_.erase(k);
      throw Error("task run " + std::to_string(key.run) + " generation " +
                  std::to_string(key.generation) + " individual " + std::to_string(key.individual) +
                  " trial " + std::to_string(key.trial) + " is already in an open batch");
    }
    added.push_back(key);
  }
  ++next_batch_;
  Batch& b = batches_[id];
  b.priority = priority;
  b.state.resize(tasks.size());
  b.results.resize(tasks.size());
  for (std::size_t i = 0; i < tasks.size(); ++i)
    b.state[i].verify = chosen_for_verification(tasks[i], options_.verify_fraction);
  b.tasks = std::move(tasks);
  for (std::size_t i = 0; i < b.tasks.size(); ++i)
    enqueue({id, static_cast<std::uint32_t>(i)}, false);
  if (b.tasks.empty())
    complete_.insert(id);
  return id;
}

bool Ledger::eligible(Ref ref, Serial serial, const Session& s, TimePoint now) {
  const TaskState& t = *state_of(ref);
  // A task already lost once by an unproven worker waits for a proven one,
  // so strangers that take work and vanish cannot sink a task (unless no
  // proven worker is left to take it). A second or third opinion comes
  // from a proven worker while one that has not yet given its opinion is
  // there: a liar's fresh sessions cannot outvote an honest one, and a task
  // the only proven worker has already answered still reaches a newcomer.
  const bool wary = s.results_ok == 0 && proven_ > 0;
  if (wary && (t.unproven_losses > 0 || (!t.votes.empty() && proven_for(ref, now))))
    return false;
  // A suspect task goes only to a worker holding nothing else.
  if (t.suspect && !s.outstanding.empty())
    return false;
  // A task this worker failed waits for another worker while one is there.
  return may_give(ref, serial, s, now) && !voted(ref, serial);
}

bool Ledger::give(Serial serial, Session& s, Ref ref, bool backup, TimePoint now,
                  const Send& send) {
  Batch& b = *batch_of(ref);
  TaskState& t = b.state[ref.index];
  // TaskId.attempt: the evidence against the task so far (0 on a first
  // send, and after losses that cost it nothing).
  const std::uint32_t attempt = t.charges;
  if (!send(serial, b.tasks[ref.index], attempt, backup)) {
    end(serial, Ending::kUnreachable, now);
    return false;
  }
  if (!backup)
    dequeue(ref);
  t.active.push_back({serial, now, s.heartbeats});
  t.holders.push_back(serial);
  b.sent_to[serial].push_back(ref.index);
  reindex(ref);
  hold(serial, s, ref, now);
  if (backup) {
    ++stats_.backups_sent;
  } else {
    ++t.sends;
    ++stats_.tasks_sent;
  }
  return true;
}

void Ledger::assign(TimePoint now, const Send& send) {
  // Sessions with credit left take one task each in turn, so a short queue
  // spreads over every worker; each takes the first queued task it may have
  // (almost always the queue's front). One that can take nothing more is
  // out of the turn.
  turn_.assign(hungry_.begin(), hungry_.end());
  while (!turn_.empty() && !queue_.empty()) {
    std::size_t kept = 0;
    for (const Serial serial : turn_) {
      if (!queue_.empty() && take_one(serial, now, send))
        turn_[kept++] = serial;
    }
    turn_.resize(kept);
  }
  assign_backups(now, send);
}

bool Ledger::take_one(Serial serial, TimePoint now, const Send& send) {
  auto it = sessions_.find(serial);
  if (it == sessions_.end())
    return false;
  Session& s = it->second;
  if (s.outstanding.size() >= credit(s) || !s.suspects.empty())
    return false;  // full, or sent nothing more until it answers
  auto pick = std::find_if(queue_.begin(), queue_.end(), [&](const auto& entry) {
    return eligible(entry.second, serial, s, now);
  });
  return pick != queue_.end() && give(serial, s, pick->second, false, now, send);
}

void Ledger::assign_backups(TimePoint now, const Send& send) {
  if (!queue_.empty())
    return;
  std::vector<Serial> idle;
  for (Serial serial : hungry_) {
    Session& s = sessions_.at(serial);
    if (s.outstanding.size() < std::min<std::size_t>(s.slots, credit(s)) && s.suspects.empty())
      idle.push_back(serial);
  }
  if (idle.empty())
    return;
  // A worker's heartbeats name the task it is evaluating (docs/protocol.md),
  // so one that has sent two heartbeats since it was sent a task, naming
  // another or none, holds the task without working on it: a straggler, a
  // task queued behind a long evaluation, or a peer that takes tasks and
  // never answers. A task past its deadline that its holder is still
  // evaluating (overdue) is copied too: a slow worker's work goes to a fast
  // one. A suspect task, or one already lost once, is never copied (it may
  // kill the worker it goes to), nor a task out twice. Only tasks in flight
  // are looked at, oldest first.
  std::vector<Ref> late;
  for (const auto& [sent_at, ref] : in_flight_) {
    const TaskState& t = *state_of(ref);
    if (t.active.size() != 1 || t.suspect || t.sends > 1 || t.unproven_losses > 0)
      continue;
    const Holder& h = t.active.front();
    auto holder = sessions_.find(h.session);
    if (holder == sessions_.end())
      continue;
    const Session& hs = holder->second;
    if (t.overdue || (hs.heartbeats >= h.heartbeats_before + 2 && hs.evaluating != ref))
      late.push_back(ref);
  }
  for (Serial serial : idle) {
    if (late.empty())
      return;
    auto pick = std::find_if(late.begin(), late.end(), [&](Ref ref) {
      const TaskState& t = *state_of(ref);
      return t.active.front().session != serial && !contains(t.failed_by, serial) &&
             !voted(ref, serial);
    });
    if (pick == late.end())
      continue;
    const Ref ref = *pick;
    late.erase(pick);
    give(serial, sessions_.at(serial), ref, true, now, send);
  }
}

void Ledger::check_deadlines(TimePoint now) {
  const auto deadline = task_deadline();
  while (!in_flight_.empty() && now - in_flight_.begin()->first >= deadline) {
    const Ref ref = in_flight_.begin()->second;
    TaskState& t = *state_of(ref);
    // A worker that says it is evaluating the task keeps it: a long
    // evaluation is not lost work, and its deadline starts again. Once
    // turnarounds have been measured (the deadline is ten times their
    // mean), it is a straggler, and its task may go to an idle worker as a
    // backup; before, the deadline is a guess, and no copy goes out.
    const bool in_hand = std::any_of(t.active.begin(), t.active.end(), [&](const Holder& h) {
      auto it = sessions_.find(h.session);
      return it != sessions_.end() && it->second.evaluating == ref;
    });
    if (in_hand) {
      ++stats_.deadlines_kept;
      t.overdue = turnarounds_ > 0;
      in_flight_.erase(in_flight_.begin());
      t.in_flight = now;
      in_flight_.insert({now, ref});
      continue;
    }
    // The workers may still answer; the first valid result wins either way.
    for (const Holder& h : t.active) {
      if (auto it = sessions_.find(h.session); it != sessions_.end())
        unhold(h.session, it->second, ref, now);
    }
    ++stats_.deadlines_missed;
    requeue(ref, "deadline passed", Cost::kNothing);
    if (t.in_flight) {
      t.active.clear();
      reindex(ref);
    }
  }
  while (!lone_votes_.empty() && now - lone_votes_.begin()->first >= options_.liveness_window) {
    const Ref ref = lone_votes_.begin()->second;
    lone_votes_.erase(lone_votes_.begin());
    settle_lone_vote(ref, now);
  }
}

void Ledger::settle_lone_vote(Ref ref, TimePoint now) {
  Batch* b = batch_of(ref);
  if (b == nullptr || b->results[ref.index])
    return;  // taken, or settled meanwhile
  TaskState& t = b->state[ref.index];
  if (t.votes.size() != 1)
    return;  // a second opinion came
  const auto sit = sessions_.find(t.votes.front().session);
  if (sit == sessions_.end())
    return;  // its worker is gone: the task waits for another, whose result settles it
  if (!t.active.empty() || someone_else_ready(opinions_given(t))) {
    // A second opinion is out, or a worker is there to give one; if it
    // never comes (that worker leaves), look again a window later.
    lone_votes_.insert({now, ref});
    return;
  }
  v1::Result result = std::move(t.votes.front().result);
  t.votes.clear();
  ++stats_.verify_skipped;
  accept(ref, sit->first, sit->second, std::move(result), now);
}

Ledger::Clock::duration Ledger::task_deadline() const {
  // Before any result has been seen, allow real time: one wall second per
  // simulated second (evaluations run far faster). After, ten times the
  // mean turnaround observed.
  const double seconds = turnarounds_ == 0 ? options_.first_deadline_s : 10.0 * mean_turnaround_s_;
  const auto derived =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  return std::max<Clock::duration>(options_.min_task_deadline, derived);
}

// --- Results ---------------------------------------------------------------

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

bool Ledger::settle_vote(Ref ref, Serial serial, const Session& s, v1::Result& result,
                         TimePoint now) {
  TaskState& t = *state_of(ref);
  release(ref, serial);
  if (voted(ref, serial)) {
    ++stats_.results_duplicate;  // one session, one vote
    return false;
  }
  auto& votes = t.votes;
  votes.push_back({serial, s.worker_id, result});
  // The value two workers gave, if any.
  const Vote* agreed = nullptr;
  for (std::size_t i = 0; i < votes.size() && agreed == nullptr; ++i) {
    for (std::size_t j = i + 1; j < votes.size(); ++j) {
      if (same_result(votes[i].result, votes[j].result)) {
        agreed = &votes[i];
        break;
      }
    }
  }
  if (agreed != nullptr) {
    result = agreed->result;
    const v1::Result truth = agreed->result;
    std::vector<std::pair<Serial, std::string>> liars;
    for (const Vote& v : votes) {
      if (!same_result(v.result, truth))
        liars.emplace_back(v.session, v.worker_id);
    }
    if (liars.empty())
      ++stats_.results_verified;
    votes.clear();
    for (const auto& [liar, worker_id] : liars)
      punish_liar(liar, worker_id, ref, now);
    return true;
  }
  if (votes.size() == 1 && !someone_else_ready(opinions_given(t))) {
    // A pool of one: nobody to compare with. One of the master's own
    // workers is taken at its word. A stranger alone (say, a liar that
    // joined before the master's workers) waits a liveness window for a
    // second opinion: check_deadlines accepts its result after that.
    if (s.trusted) {
      ++stats_.verify_skipped;
      votes.clear();
      return true;
    }
    lone_votes_.insert({now, ref});
  }
  if (votes.size() == 2) {
    ++stats_.verify_mismatches;
    spdlog::warn("workers {} and {} gave different results for {}: a third decides",
                 votes[0].worker_id, votes[1].worker_id, describe(ref));
  }
  if (t.active.empty())
    requeue(ref, "verification", Cost::kNothing);
  return false;
}

void Ledger::punish_liar(Serial serial, const std::string& worker_id, Ref ref, TimePoint now) {
  if (std::find(liars_.begin(), liars_.end(), serial) == liars_.end())
    liars_.push_back(serial);
  if (log_budget(now)) {
    spdlog::warn(
        "worker {} gave a result for {} that two other workers contradict: dropped, and its "
        "results in the open batches are evaluated again",
        worker_id, describe(ref));
  }
  if (sessions_.contains(serial))
    drop(serial, "a result for " + describe(ref) + " that two other workers contradict", now);
  for (auto& [id, b] : batches_) {
    auto sent = b.sent_to.find(serial);
    if (sent == b.sent_to.end())
      continue;
    for (std::uint32_t index : sent->second) {
      const Ref other{id, index};
      TaskState& t = b.state[index];
      std::erase_if(t.votes, [serial](const Vote& v) { return v.session == serial; });
      if (t.answered_by == serial && b.results[index] && other != ref) {
        b.results[index].reset();
        t.answered_by = 0;
        --b.done;
        complete_.erase(id);
        ++stats_.results_redone;
        requeue(other, "redone", Cost::kNothing);
      }
    }
  }
}

void Ledger::drop(Serial serial, const std::string& why, TimePoint now) {
  ++stats_.workers_dropped;
  drops_.push_back({serial, why});
  end(serial, Ending::kDropped, now);
}

std::vector<Ledger::Drop> Ledger::take_drops() {
  std::vector<Drop> out;
  out.swap(drops_);
  return out;
}

std::vector<Ledger::Serial> Ledger::answered_by(BatchId batch) const {
  auto it = batches_.find(batch);
  if (it == batches_.end() || it->second.done < it->second.tasks.size())
    throw Error("batch " + std::to_string(batch) + " is not complete");
  std::vector<Serial> out;
  out.reserve(it->second.state.size());
  for (const TaskState& t : it->second.state)
    out.push_back(t.answered_by);
  return out;
}

std::vector<Ledger::Serial> Ledger::take_liars() {
  std::vector<Serial> out;
  out.swap(liars_);
  return out;
}

std::vector<v1::Result> Ledger::take(BatchId batch, TimePoint now) {
  auto it = batches_.find(batch);
  if (it == batches_.end() || it->second.done < it->second.tasks.size())
    throw Error("batch " + std::to_string(batch) + " is not complete");
  Batch& b = it->second;
  std::vector<v1::Result> out;
  out.reserve(b.tasks.size());
  for (std::uint32_t i = 0; i < b.tasks.size(); ++i) {
    const Ref ref{batch, i};
    TaskState& t = b.state[i];
    // A copy still out (a backup's twin) no longer counts against its
    // session's credit.
    for (Serial serial : t.holders) {
      if (auto s = sessions_.find(serial); s != sessions_.end())
        unhold(serial, s->second, ref, now);
    }
    dequeue(ref);
    t.active.clear();
    reindex(ref);
    keys_.erase(TaskKey::of(b.tasks[i].id()));
    out.push_back(std::move(*b.results[i]));
  }
  batches_.erase(it);
  complete_.erase(batch);
  return out;
}

}  // namespace sinew::master
