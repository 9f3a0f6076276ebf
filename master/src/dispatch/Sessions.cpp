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

void Dispatcher::forget(std::uint64_t serial) {
  auto id = identities_.find(serial);
  if (id == identities_.end())
    return;
  sessions_.erase(id->second);
  identities_.erase(id);
}

void Dispatcher::end_session(const std::string& identity, Ledger::Ending why) {
  auto it = sessions_.find(identity);
  if (it == sessions_.end())
    return;
  const auto now = Clock::now();
  ledger_.end(it->second.serial, why, now);
  if (session_log_budget())
    spdlog::info("worker {} left ({})", it->second.worker_id, Ledger::to_string(why));
  if (why == Ledger::Ending::kSilent || why == Ledger::Ending::kUnreachable ||
      why == Ledger::Ending::kHelloAgain)
    remember_ended(it->second, now);
  identities_.erase(it->second.serial);
  sessions_.erase(it);
}

void Dispatcher::remember_ended(const Session& s, Clock::time_point now) {
  // A death told late (a supervisor's next process says hello after the
  // silence) is still evidence: remember the session for a while.
  const auto window = 2 * std::chrono::milliseconds(options_.config.heartbeat_interval_ms()) *
                      options_.config.liveness();
  std::erase_if(recently_ended_, [&](const Ended& e) { return now - e.at > window; });
  if (recently_ended_.size() < 4096)
    recently_ended_.push_back({s.serial, s.worker_id, s.host, s.pid, s.curve_key, now});
}

std::optional<std::uint64_t> Dispatcher::session_of_process(const std::string& host,
                                                            std::uint32_t pid,
                                                            const std::string* worker_id,
                                                            const std::string* curve_key) const {
  const auto same = [&](const std::string& h, std::uint32_t p, const std::string& id,
                        const std::string& key) {
    return h == host && p == pid && (worker_id == nullptr || id == *worker_id) &&
           (curve_key == nullptr || key == *curve_key);
  };
  for (const auto& [identity, s] : sessions_) {
    if (same(s.host, s.pid, s.worker_id, s.curve_key))
      return s.serial;
  }
  for (auto it = recently_ended_.rbegin(); it != recently_ended_.rend(); ++it) {
    if (same(it->host, it->pid, it->worker_id, it->curve_key))
      return it->serial;
  }
  return std::nullopt;
}

void Dispatcher::on_death(std::uint64_t serial, const std::string& what) {
  std::erase_if(recently_ended_, [serial](const Ended& e) { return e.serial == serial; });
  const auto id = identities_.find(serial);
  const std::string worker_id =
      id != identities_.end() ? sessions_.at(id->second).worker_id : std::string();
  if (!ledger_.died(serial, what, Clock::now()))
    return;
  if (id != identities_.end()) {
    if (session_log_budget())
      spdlog::info("worker {} left ({}: {})", worker_id, Ledger::to_string(Ledger::Ending::kDied),
                   what);
    forget(serial);
  }
}

void Dispatcher::own_workers(std::string host, std::set<std::uint32_t> pids) {
  own_host_ = std::move(host);
  own_pids_ = std::move(pids);
}

std::vector<std::pair<std::string, std::uint32_t>> Dispatcher::take_silent() {
  std::vector<std::pair<std::string, std::uint32_t>> out;
  out.swap(silent_);
  return out;
}

bool Dispatcher::worker_died(const std::string& host, std::uint32_t pid, const std::string& what) {
  const auto serial = session_of_process(host, pid, nullptr, nullptr);
  if (!serial)
    return false;
  on_death(*serial, what);
  act_on_drops();
  return true;
}

void Dispatcher::on_hello(const std::string& identity, const v1::Hello& hello,
                          std::string curve_key) {
  if (hello.protocol_version() != kProtocolVersion) {
    if (reject_budget()) {
      send_reject(identity, "protocol version " + std::to_string(hello.protocol_version()) +
                                " is not supported; the master speaks version " +
                                std::to_string(kProtocolVersion));
    }
    log_peer_problem(identity,
                     "rejected: protocol version " + std::to_string(hello.protocol_version()));
    return;
  }
  if (hello.slots() == 0 || hello.slots() > 1024) {
    if (reject_budget()) {
      send_reject(identity,
                  "slots must be between 1 and 1024, got " + std::to_string(hello.slots()));
    }
    log_peer_problem(identity, "rejected: " + std::to_string(hello.slots()) + " slots");
    return;
  }
  // The same socket saying hello again: its old session ends, and with it
  // every claim it had on a task.
  end_session(identity, Ledger::Ending::kHelloAgain);
  if (hello.has_predecessor()) {
    // A supervisor's new process, telling how the one it replaces ended.
    // Believed only of a session of the same worker id, host and CURVE key.
    const std::string worker_id = sanitized(hello.worker_id(), 128);
    if (const auto dead = session_of_process(sanitized(hello.host(), 128),
                                             hello.predecessor().pid(), &worker_id, &curve_key)) {
      on_death(*dead, sanitized(hello.predecessor().ended(), 100));
      act_on_drops();
    }
  }
  Session s;
  s.serial = next_serial_++;
  s.worker_id = sanitized(hello.worker_id(), 128);
  s.host = sanitized(hello.host(), 128);
  s.pid = hello.pid();
  s.last_seen = Clock::now();
  s.last_sent = s.last_seen;
  s.fingerprint = sanitized(hello.fingerprint());
  s.curve_key = std::move(curve_key);
  if (session_log_budget()) {
    spdlog::info("worker {} joined (host {}, pid {}, {} slot{})", s.worker_id, s.host, s.pid,
                 hello.slots(), hello.slots() == 1 ? "" : "s");
  }
  ledger_.open(s.serial, hello.slots(), s.worker_id, s.last_seen);
  if (s.host == own_host_ && own_pids_.contains(s.pid))
    ledger_.trust(s.serial);
  note_fingerprint(s);
  identities_[s.serial] = identity;
  sessions_[identity] = std::move(s);
  ++ledger_.stats().workers_joined;
  v1::Envelope env;
  auto* w = env.mutable_welcome();
  w->set_run_id(options_.run_id);
  w->set_heartbeat_interval_ms(static_cast<std::uint32_t>(options_.config.heartbeat_interval_ms()));
  w->set_liveness(static_cast<std::uint32_t>(options_.config.liveness()));
  w->set_evaluation_cpu_limit_ms(
      static_cast<std::uint32_t>(options_.config.evaluation_cpu_limit_ms()));
  send(identity, env);
}

void Dispatcher::check_liveness() {
  // Every session is looked at a few times per heartbeat interval, not on
  // every poll: the cost stays bounded however busy the socket is.
  const auto now = Clock::now();
  const auto interval = std::chrono::milliseconds(options_.config.heartbeat_interval_ms());
  if (now - last_liveness_check_ < std::min(interval / 4, std::chrono::milliseconds(100)))
    return;
  last_liveness_check_ = now;
  const auto window = interval * options_.config.liveness();
  std::vector<std::pair<std::string, Ledger::Ending>> ended;
  for (auto& [identity, s] : sessions_) {
    if (now - s.last_seen > window) {
      ended.emplace_back(identity, Ledger::Ending::kSilent);
      continue;
    }
    if (now - s.last_sent >= interval) {
      v1::Envelope env;
      env.mutable_heartbeat();
      if (!send(identity, env))
        ended.emplace_back(identity, Ledger::Ending::kUnreachable);
    }
  }
  for (const auto& [identity, why] : ended) {
    const Session s = sessions_.at(identity);
    end_session(identity, why);
    if (why == Ledger::Ending::kSilent && silent_.size() < 4096)
      silent_.emplace_back(s.host, s.pid);
  }
}

}  // namespace sinew::master
