// The Ledger's calibration rules (docs/reliability.md, "Determinism across
// machines"): a new session computes the reference's bits before it gets a
// task, or it is dropped. Apart from Ledger.cpp's task rules; the same
// class, the same clock-free design.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "sinew/master/dispatch/Ledger.hpp"

namespace sinew::master {
namespace {

// What differs between a calibration result and its reference, for the log
// and the worker's reject: the outcome, else the fitness, else the first
// metric that differs (with 17 significant digits, so one bit shows).
std::string difference(const v1::Result& got, const v1::Result& reference) {
  if (got.outcome() != reference.outcome()) {
    return fmt::format("outcome {} where the reference has {}", v1::Outcome_Name(got.outcome()),
                       v1::Outcome_Name(reference.outcome()));
  }
  if (got.fitness() != reference.fitness() ||
      std::signbit(got.fitness()) != std::signbit(reference.fitness())) {
    return fmt::format("fitness {:.17g} where the reference has {:.17g}", got.fitness(),
                       reference.fitness());
  }
  for (int i = 0; i < std::max(got.metrics_size(), reference.metrics_size()); ++i) {
    if (i >= got.metrics_size() || i >= reference.metrics_size()) {
      return fmt::format("{} metrics where the reference has {}", got.metrics_size(),
                         reference.metrics_size());
    }
    const v1::Metric& a = got.metrics(i);
    const v1::Metric& b = reference.metrics(i);
    if (a.SerializeAsString() != b.SerializeAsString()) {
      return fmt::format("metric {} = {:.17g} where the reference has {} = {:.17g}", a.name(),
                         a.value(), b.name(), b.value());
    }
  }
  return "an error text other than the reference's";
}

}  // namespace

void Ledger::calibrate(std::vector<CalibrationCheck> checks, bool trusted_only) {
  checks_ = std::move(checks);
  check_votes_.assign(checks_.size(), {});
  check_losses_.assign(checks_.size(), 0);
  abandoned_.assign(checks_.size(), false);
  trusted_only_ = trusted_only;
}

void Ledger::trust(Serial serial) {
  if (auto it = sessions_.find(serial); it != sessions_.end())
    it->second.trusted = true;
}

void Ledger::begin_vetting(Serial serial, Session& s) {
  if (checks_.empty())
    return;
  s.vetting = true;
  vetting_.insert(serial);
}

void Ledger::forget_calibration(Serial serial, const Session& s, Ending why) {
  vetting_.erase(serial);
  // A worker that dies (or hangs) evaluating a calibration task is charged
  // to it, as a task is charged; one that kills max_attempts workers would
  // keep every worker out, so the run goes on without it (warned once).
  // Silence is no evidence: the task goes to the next session.
  const bool lost = why == Ending::kDied;
  if (s.vetting && s.calibration_sent && lost && s.passed < checks_.size() &&
      ++check_losses_[s.passed] == options_.max_attempts) {
    abandoned_[s.passed] = true;
    spdlog::warn(
        "calibration task {} lost {} workers while they evaluated it (its genome kills its "
        "worker?): workers are admitted without it from now on",
        s.passed, check_losses_[s.passed]);
  }
  // A session that ended cannot define a reference: its answer leaves with it.
  for (auto& votes : check_votes_)
    std::erase_if(votes, [serial](const CalibrationVote& v) { return v.session == serial; });
}

void Ledger::assign_calibrations(TimePoint now, const Send& send) {
  for (auto it = vetting_.begin(); it != vetting_.end();) {
    const Serial serial = *it++;  // ending the session takes it out of the set
    Session& s = sessions_.at(serial);
    if (s.calibration_voted)
      continue;
    if (abandoned_[s.passed]) {
      pass_calibration(serial, s, now);  // answered or not: it is not checked any more
      continue;
    }
    if (s.calibration_sent)
      continue;
    v1::Task task = checks_[s.passed].task;
    v1::TaskId* id = task.mutable_id();
    id->Clear();
    id->set_generation(kCalibrationGeneration);
    id->set_individual(static_cast<std::uint32_t>(s.passed));
    id->set_trial(static_cast<std::uint32_t>(serial));
    if (!send(serial, task, 0, false)) {
      end(serial, Ending::kUnreachable, now);
      continue;
    }
    s.calibration_sent = now;
    ++stats_.calibrations_sent;
  }
}

Ledger::Verdict Ledger::calibration_result(Serial serial, Session& s, v1::Result result,
                                           TimePoint now) {
  const v1::TaskId& id = result.id();
  const std::size_t check = id.individual();
  // Only the session sent a calibration task may answer it: its id names
  // the session.
  if (id.run() != 0 || id.trial() != static_cast<std::uint32_t>(serial) ||
      check >= checks_.size()) {
    ++stats_.results_invalid;
    return Verdict::kNotHolder;
  }
  if (check < s.passed || (check == s.passed && s.calibration_voted)) {
    ++stats_.results_duplicate;  // answered already
    return Verdict::kDuplicate;
  }
  if (!s.vetting || check != s.passed || !s.calibration_sent) {
    ++stats_.results_invalid;  // a check it was not sent yet
    return Verdict::kNotHolder;
  }
  s.calibration_sent.reset();
  if (const std::string why = invalid_reason(result); !why.empty()) {
    ++stats_.results_invalid;
    refuse(serial, why + " for its calibration task", now);
    return Verdict::kInvalid;
  }
  if (result.outcome() == v1::OUTCOME_INTERNAL_ERROR) {
    // A worker that cannot evaluate the run's scenario cannot serve it.
    ++stats_.worker_errors;
    refuse(serial, "an internal error for its calibration task: " + result.error(), now);
    return Verdict::kWorkerError;
  }
  CalibrationCheck& c = checks_[check];
  if (c.reference) {
    if (!same_result(result, *c.reference)) {
      const std::string why = "a calibration result with " + difference(result, *c.reference);
      if (s.trusted && impasse_.empty()) {
        impasse_ = "this master's own worker " + s.worker_id + " gave " + why +
                   " for calibration task " + std::to_string(check);
      }
      refuse(serial, why, now);
      return Verdict::kRefused;
    }
    pass_calibration(serial, s, now);
    return Verdict::kCalibrated;
  }
  // No reference yet: this answer is a vote for one.
  auto& votes = check_votes_[check];
  votes.push_back({serial, std::move(result), now});
  s.calibration_voted = true;
  const v1::Result& mine = votes.back().result;
  if (s.trusted) {
    settle_reference(check, mine, serial, now);
    return Verdict::kCalibrated;
  }
  if (trusted_only_)
    return Verdict::kPending;  // the master's own workers define it
  for (std::size_t i = 0; i + 1 < votes.size(); ++i) {
    if (same_result(votes[i].result, mine)) {
      settle_reference(check, votes[i].result, votes[i].session, now);
      return Verdict::kCalibrated;
    }
  }
  if (sessions_.size() == 1) {
    // A pool of one: nobody to compare with (as verification does).
    settle_reference(check, mine, serial, now);
    return Verdict::kCalibrated;
  }
  return Verdict::kPending;
}

void Ledger::settle_reference(std::size_t check, v1::Result reference, Serial by, TimePoint now) {
  reference.clear_wall_seconds();
  reference.clear_id();
  checks_[check].reference = reference;
  new_references_.push_back({check, by, reference});
  std::vector<CalibrationVote> votes;
  votes.swap(check_votes_[check]);
  for (const CalibrationVote& v : votes) {
    auto it = sessions_.find(v.session);
    if (it == sessions_.end())
      continue;
    it->second.calibration_voted = false;
    if (same_result(v.result, reference)) {
      pass_calibration(v.session, it->second, now);
    } else {
      refuse(v.session, "a calibration result with " + difference(v.result, reference), now);
    }
  }
}

void Ledger::pass_calibration(Serial serial, Session& s, TimePoint now) {
  s.calibration_sent.reset();
  if (++s.passed < checks_.size())
    return;  // assign_calibrations() sends the next
  s.vetting = false;
  vetting_.erase(serial);
  admitted_.push_back(serial);
  ++stats_.workers_calibrated;
  refresh(serial, s, now);  // credit now: on probation, as every new session
}

void Ledger::refuse(Serial serial, const std::string& why, TimePoint now) {
  ++stats_.workers_refused;
  drops_.push_back({serial, why, true});
  end(serial, Ending::kDropped, now);
}

void Ledger::check_calibrations(TimePoint now) {
  // A worker's heartbeats say what it evaluates, so one that holds its
  // calibration task past the deadline without saying it evaluates it is
  // not evaluating it; one that says so keeps it (a long evaluation); a
  // silent one expires by the liveness rule.
  const auto deadline = task_deadline();
  std::vector<Serial> late;
  for (Serial serial : vetting_) {
    const Session& s = sessions_.at(serial);
    if (s.calibration_sent && now - *s.calibration_sent >= deadline && !s.evaluating_calibration)
      late.push_back(serial);
  }
  for (Serial serial : late) {
    refuse(serial,
           fmt::format("no answer to its calibration task within {:.1f} s",
                       std::chrono::duration<double>(deadline).count()),
           now);
  }
  if (trusted_only_)
    return;
  for (std::size_t check = 0; check < checks_.size(); ++check) {
    const auto& votes = check_votes_[check];
    if (!checks_[check].reference && !votes.empty() &&
        now - votes.front().at >= options_.liveness_window) {
      const CalibrationVote first = votes.front();
      if (votes.size() > 1 && log_budget(now)) {
        spdlog::warn(
            "{} workers gave different bits for calibration task {} and no two agree: the "
            "first answer, worker {}'s, is the reference",
            votes.size(), check, sessions_.at(first.session).worker_id);
      }
      settle_reference(check, first.result, first.session, now);
    }
  }
}

std::vector<Ledger::NewReference> Ledger::take_new_references() {
  std::vector<NewReference> out;
  out.swap(new_references_);
  return out;
}

std::vector<Ledger::Serial> Ledger::take_admitted() {
  std::vector<Serial> out;
  out.swap(admitted_);
  return out;
}

}  // namespace sinew::master
