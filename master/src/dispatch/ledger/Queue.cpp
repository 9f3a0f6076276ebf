// The Ledger's queue: batches submitted, tasks given to sessions with
// credit (probation, suspects, workers that failed a task), backups,
// deadlines, and complete batches taken.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "dispatch/ledger/Serials.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/master/dispatch/Ledger.hpp"

namespace sinew::master {

using ledger::contains;

namespace {

// Whether a task is among the share `fraction` chosen for verification: a
// hash of its evaluation seed (itself from the run's seed) and its id, so
// the choice depends only on the config and seed, and draws nothing from
// the breeding random streams.
bool chosen_for_verification(const v1::Task& task, double fraction) {
  if (!(fraction > 0.0))
    return false;
  const std::uint64_t x =
      ledger::mix(task.seed() ^ (std::uint64_t{task.id().generation()} << 40) ^
                  (std::uint64_t{task.id().run()} << 56) ^
                  (std::uint64_t{task.id().individual()} << 16) ^ task.id().trial());
  return static_cast<double>(x >> 11) * 0x1.0p-53 < fraction;
}

}  // namespace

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

Ledger::Clock::duration Ledger::task_deadline() const {
  // Before any result has been seen, allow real time: one wall second per
  // simulated second (evaluations run far faster). After, ten times the
  // mean turnaround observed.
  const double seconds = turnarounds_ == 0 ? options_.first_deadline_s : 10.0 * mean_turnaround_s_;
  const auto derived =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  return std::max<Clock::duration>(options_.min_task_deadline, derived);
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
