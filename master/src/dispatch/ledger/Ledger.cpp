// The fault ledger (dispatch/Ledger.hpp): its bookkeeping of tasks and
// sessions, the queue's order, and a task put back (what a loss costs it).

#include "sinew/master/dispatch/Ledger.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "dispatch/ledger/Serials.hpp"
#include "sinew/common/Error.hpp"

namespace sinew::master {

std::size_t TaskKeyHash::operator()(const TaskKey& k) const noexcept {
  const std::uint64_t a = (std::uint64_t{k.run} << 32) | k.generation;
  const std::uint64_t b = (std::uint64_t{k.individual} << 32) | k.trial;
  return static_cast<std::size_t>(ledger::mix(a ^ ledger::mix(b)));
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

}  // namespace sinew::master
