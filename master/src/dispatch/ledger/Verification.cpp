// The Ledger's verification (dispatch.verify_fraction; docs/reliability.md,
// "Result verification"): votes, a third opinion, and a liar punished.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "dispatch/ledger/Serials.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/master/dispatch/Ledger.hpp"

namespace sinew::master {

using ledger::contains;
using ledger::distinct;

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

std::vector<Ledger::Serial> Ledger::take_liars() {
  std::vector<Serial> out;
  out.swap(liars_);
  return out;
}

}  // namespace sinew::master
