#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "dispatch/Printable.hpp"
#include "dispatch/ZapHandler.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Fingerprint.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/dispatch/Dispatcher.hpp"

namespace sinew::master {

void Dispatcher::act_on_drops() {
  act_on_calibration();  // a reference settled may have refused sessions: name it first
  for (const Ledger::Drop& drop : ledger_.take_drops()) {
    auto id = identities_.find(drop.session);
    if (id == identities_.end())
      continue;
    const std::string identity = id->second;
    const Session& s = sessions_.at(identity);
    if (refused_.size() < 65536)
      refused_.insert(identity);  // bounded: a flood of liars cannot grow memory for ever
    if (zap_ && !s.curve_key.empty() && s.curve_key != options_.curve_own_key) {
      zap_->refuse(s.curve_key);  // and not back on a new socket either
      if (drop_log_budget())
        spdlog::warn("CURVE key {} refused for the rest of the run", s.curve_key);
    }
    if (drop.calibration) {
      log_refusal(s, drop.why);
      send_reject(identity, "refused for the rest of this run: it sent " + drop.why +
                                ", and a run's workers must compute the same bits "
                                "(docs/reliability.md, \"Determinism across machines\")");
      if (session_log_budget())
        spdlog::info("worker {} left (refused: its bits differ)", s.worker_id);
      forget(drop.session);
      continue;
    }
    if (drop_log_budget()) {
      spdlog::warn("worker {} (host {}, pid {}) dropped for the rest of the run: it sent {}",
                   s.worker_id, s.host, s.pid, drop.why);
    }
    send_reject(identity, "dropped for the rest of this run: it sent " + drop.why);
    if (session_log_budget())
      spdlog::info("worker {} left ({})", s.worker_id, Ledger::to_string(Ledger::Ending::kDropped));
    forget(drop.session);
  }
}

void Dispatcher::calibrate(std::vector<v1::Task> tasks,
                           std::vector<v1::CalibrationReference> references, bool local_only,
                           OnReference on_reference) {
  if (references.size() != tasks.size())
    throw Error("calibrate: one reference record per calibration task");
  std::vector<CalibrationCheck> checks;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    v1::Task& task = tasks[i];
    if (!task.has_scenario_hash())
      task.set_scenario_hash(scenario_hash_);
    if (!scenarios_.contains(task.scenario_hash()))
      throw Error("a calibration task names a scenario that was not added to the pool");
    task.clear_scenario();  // sent once per session by send_task()
    CalibrationCheck check{std::move(task), std::nullopt};
    if (references[i].has_result())
      check.reference = references[i].result();
    checks.push_back(std::move(check));
  }
  ledger_.calibrate(std::move(checks), local_only);
  references_ = std::move(references);
  on_reference_ = std::move(on_reference);
}

std::string Dispatcher::build_difference(const v1::BuildFingerprint& fingerprint) const {
  if (references_.empty() || !references_.front().has_fingerprint())
    return "";
  const v1::CalibrationReference& ref = references_.front();
  const auto differences = fingerprint_differences(fingerprint, ref.fingerprint());
  if (differences.empty()) {
    return "its build fingerprint equals the reference worker " + ref.worker_id() +
           "'s, so the difference is in what the fingerprint does not record (the CPU model, "
           "the binary itself)";
  }
  std::string out = "its build differs from the reference worker " + ref.worker_id() + "'s in ";
  for (std::size_t i = 0; i < differences.size(); ++i)
    out += (i == 0 ? "" : ", ") + differences[i];
  return out;
}

void Dispatcher::log_refusal(const Session& s, const std::string& why) {
  if (!drop_log_budget())
    return;  // counted in DispatcherStats::workers_refused
  const std::string build = build_difference(s.fingerprint);
  spdlog::warn("worker {} (host {}, pid {}) refused for the rest of the run: it sent {}{}{}",
               s.worker_id, s.host, s.pid, why, build.empty() ? "" : "; ", build);
}

void Dispatcher::act_on_calibration() {
  for (const Ledger::NewReference& r : ledger_.take_new_references()) {
    v1::CalibrationReference& record = references_.at(r.check);
    *record.mutable_result() = r.result;
    if (auto id = identities_.find(r.session); id != identities_.end()) {
      const Session& s = sessions_.at(id->second);
      record.set_worker_id(s.worker_id);
      *record.mutable_fingerprint() = s.fingerprint;
    }
    spdlog::info("calibration task {}: worker {}'s bits (fitness {:.17g}) are the reference",
                 r.check, record.worker_id(), r.result.fitness());
    if (on_reference_)
      on_reference_(r.check, record);
  }
  for (Ledger::Serial serial : ledger_.take_admitted()) {
    auto id = identities_.find(serial);
    if (id == identities_.end())
      continue;
    const Session& s = sessions_.at(id->second);
    const v1::BuildFingerprint& reference = references_.front().fingerprint();
    if (!fingerprint_differences(s.fingerprint, reference).empty() && drop_log_budget()) {
      spdlog::warn(
          "worker {} (host {}, pid {}) computes the reference's bits and is admitted, but {}",
          s.worker_id, s.host, s.pid, build_difference(s.fingerprint));
    } else {
      spdlog::debug("worker {} admitted after calibration", s.worker_id);
    }
  }
}

void Dispatcher::note_fingerprint(const Session& s) {
  spdlog::debug("worker {} build: {}", s.worker_id, describe_fingerprint(s.fingerprint));
  if (!ledger_.calibration_checks().empty())
    return;  // compared with the reference's once calibrated
  // Without calibration: compared with the first worker's.
  if (!first_fingerprint_) {
    first_fingerprint_ = s.fingerprint;
    return;
  }
  const auto differences = fingerprint_differences(s.fingerprint, *first_fingerprint_);
  if (differences.empty() || !drop_log_budget())
    return;
  std::string list;
  for (const auto& d : differences)
    list += (list.empty() ? "" : ", ") + d;
  spdlog::warn(
      "worker {} (host {}, pid {}) has another build than the first worker's: {}; with "
      "dispatch.calibrate off nothing checks that it computes the same bits",
      s.worker_id, s.host, s.pid, list);
}

}  // namespace sinew::master
