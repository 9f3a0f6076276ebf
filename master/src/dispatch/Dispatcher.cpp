#include "sinew/master/dispatch/Dispatcher.hpp"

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

namespace sinew::master {

Dispatcher::Dispatcher(DispatcherOptions options, v1::ScenarioConfig scenario)
    : options_(std::move(options)),
      scenario_hash_(sinew::scenario_hash(scenario)),
      context_(std::make_unique<zmq::context_t>(1)),
      socket_(std::make_unique<zmq::socket_t>(*context_, zmq::socket_type::router)),
      ledger_(LedgerOptions::from(options_.config, scenario.duration())) {
  scenarios_.emplace(scenario_hash_, std::move(scenario));
  socket_->set(zmq::sockopt::linger, 0);
  socket_->set(zmq::sockopt::router_mandatory, 1);
  if (options_.curve) {
    zap_ = std::make_unique<ZapHandler>(*context_, options_.curve_allowed_keys);
    socket_->set(zmq::sockopt::curve_server, 1);
    socket_->set(zmq::sockopt::curve_secretkey, options_.curve_secret_key);
    socket_->set(zmq::sockopt::zap_domain, "sinew");
  }
  // Oversized messages make libzmq drop the peer before we read a byte; the
  // slack leaves room for the header frame and framing.
  socket_->set(zmq::sockopt::maxmsgsize,
               static_cast<std::int64_t>(options_.config.max_message_bytes()) + 1024);
  try {
    socket_->bind(options_.bind);
  } catch (const zmq::error_t& e) {
    throw Error("cannot bind " + options_.bind + ": " + e.what());
  }
  endpoint_ = socket_->get(zmq::sockopt::last_endpoint);
}

Dispatcher::~Dispatcher() {
  socket_.reset();  // before the handler and the context
  zap_.reset();
}

int Dispatcher::workers() const {
  return ledger_.sessions();
}

PoolSnapshot Dispatcher::snapshot() const {
  PoolSnapshot snap;
  snap.counters = ledger_.stats();
  snap.queued = ledger_.queued();
  snap.busy_seconds = busy_seconds();
  const auto now = Clock::now();
  for (const auto& [identity, s] : sessions_) {
    const auto info = ledger_.session_info(s.serial);
    if (!info)
      continue;
    snap.workers.push_back({s.serial, s.worker_id, s.host, info->slots, info->results, info->held,
                            std::chrono::duration<double>(now - s.last_seen).count(),
                            info->vetting});
  }
  std::sort(snap.workers.begin(), snap.workers.end(),
            [](const WorkerView& a, const WorkerView& b) { return a.session < b.session; });
  return snap;
}

double Dispatcher::busy_seconds() const {
  return ledger_.busy_seconds(Clock::now());
}

std::uint64_t Dispatcher::add_scenario(const v1::ScenarioConfig& compiled) {
  const std::uint64_t hash = sinew::scenario_hash(compiled);
  scenarios_.emplace(hash, compiled);
  // Before any result is in, a task's deadline allows the longest
  // scenario's simulated time in wall time.
  double longest = 0.0;
  for (const auto& [h, s] : scenarios_)
    longest = std::max(longest, s.duration());
  ledger_.set_first_deadline(longest);
  return hash;
}

TaskPool::BatchId Dispatcher::submit(std::vector<v1::Task> tasks, std::uint64_t priority) {
  for (v1::Task& task : tasks) {
    if (!task.has_scenario_hash()) {
      task.set_scenario_hash(scenario_hash_);
    } else if (!scenarios_.contains(task.scenario_hash())) {
      throw Error("a task of run " + std::to_string(task.id().run()) + " names scenario " +
                  std::to_string(task.scenario_hash()) + ", which was not added to the pool");
    }
    task.clear_scenario();  // sent once per session by send_task()
  }
  return ledger_.submit(std::move(tasks), priority);
}

std::vector<TaskPool::BatchId> Dispatcher::wait(std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  const auto interval = std::chrono::milliseconds(options_.config.heartbeat_interval_ms());
  const auto tick = std::min(interval / 4, std::chrono::milliseconds(100));
  for (;;) {
    if (options_.stop != nullptr && options_.stop->load())
      throw Interrupted{};
    // A batch already complete: one round without waiting, so the pool
    // is served even by a caller that leaves batches untaken.
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
    serve_once(ledger_.any_complete() ? std::chrono::milliseconds(0)
                                      : std::clamp(left, std::chrono::milliseconds(0), tick));
    if (ledger_.any_complete() || Clock::now() >= end)
      return ledger_.complete();
  }
}

std::vector<v1::Result> Dispatcher::take(BatchId batch) {
  return ledger_.take(batch, Clock::now());
}

std::vector<std::uint64_t> Dispatcher::sources(BatchId batch) const {
  return ledger_.answered_by(batch);
}

void Dispatcher::serve_once(std::chrono::milliseconds timeout) {
  const auto send = [this](std::uint64_t serial, const v1::Task& task, std::uint32_t attempt,
                           bool) { return send_task(serial, task, attempt); };
  ledger_.assign_calibrations(Clock::now(), send);
  ledger_.assign(Clock::now(), send);
  act_on_drops();
  poll_once(timeout);
  check_liveness();
  ledger_.check_deadlines(Clock::now());
  ledger_.check_calibrations(Clock::now());
  act_on_drops();
  if (const std::string& why = ledger_.calibration_impasse(); !why.empty()) {
    throw Error(why +
                ": no worker of this build would be admitted. The reference bits are "
                "those in calibration.json, recorded by another build, or those of this "
                "machine's other workers: evaluate with the build that recorded them, or remove "
                "calibration.json to take this build's bits (docs/reliability.md, "
                "\"Determinism across machines\")");
  }
}

void Dispatcher::serve_for(std::chrono::milliseconds duration) {
  const auto end = Clock::now() + duration;
  while (Clock::now() < end) {
    if (options_.stop != nullptr && options_.stop->load())
      return;
    serve_once(std::min(std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()),
                        std::chrono::milliseconds(50)));
  }
}

void Dispatcher::say_goodbye(const std::string& reason) {
  v1::Envelope env;
  env.mutable_goodbye()->set_reason(reason);
  for (const auto& [identity, s] : sessions_)
    send(identity, env);
}

bool Dispatcher::send_task(std::uint64_t serial, const v1::Task& task, std::uint32_t attempt) {
  auto id = identities_.find(serial);
  if (id == identities_.end())
    return false;
  const std::string identity = id->second;
  Session& s = sessions_.at(identity);
  v1::Envelope env;
  v1::Task* out = env.mutable_task();
  *out = task;
  out->mutable_id()->set_attempt(attempt);
  const bool first = !s.scenarios.contains(task.scenario_hash());
  if (first)
    *out->mutable_scenario() = scenarios_.at(task.scenario_hash());
  if (!send(identity, env)) {
    // The ledger ends the session as unreachable; the transport forgets it.
    if (session_log_budget())
      spdlog::info("worker {} left ({})", s.worker_id,
                   Ledger::to_string(Ledger::Ending::kUnreachable));
    remember_ended(s, Clock::now());
    forget(serial);
    return false;
  }
  if (first) {
    s.scenarios.insert(task.scenario_hash());
    ++ledger_.stats().scenarios_sent;
  }
  return true;
}

bool Dispatcher::send(const std::string& identity, const v1::Envelope& envelope) {
  const std::string body = encode_envelope(envelope);
  std::array<zmq::const_buffer, 3> frames = {
      zmq::buffer(identity), zmq::buffer(kProtocolHeader.data(), kProtocolHeader.size()),
      zmq::buffer(body)};
  try {
    auto sent = zmq::send_multipart(*socket_, frames, zmq::send_flags::dontwait);
    if (!sent)
      return false;
  } catch (const zmq::error_t& e) {
    // EHOSTUNREACH: the peer is gone (router_mandatory). Its session expires.
    return false;
  }
  if (auto it = sessions_.find(identity); it != sessions_.end())
    it->second.last_sent = Clock::now();
  return true;
}

void Dispatcher::send_reject(const std::string& identity, const std::string& reason, bool retry) {
  v1::Envelope env;
  env.mutable_reject()->set_reason(reason);
  env.mutable_reject()->set_retry(retry);
  send(identity, env);
  ++ledger_.stats().workers_rejected;
}

bool Dispatcher::PerSecond::allow(int limit) {
  const auto now = Clock::now();
  if (now - window_start >= std::chrono::seconds(1)) {
    window_start = now;
    used = 0;
  }
  return ++used <= limit;
}

bool Dispatcher::session_log_budget() {
  // Joins and departures: all of them normally, at most 50 a second under a
  // flood of hellos (the rest are counted in DispatcherStats).
  return session_logs_.allow(50);
}

bool Dispatcher::drop_log_budget() {
  return drop_logs_.allow(10);
}

bool Dispatcher::reject_budget() {
  return rejects_.allow(200);
}

void Dispatcher::log_peer_problem(const std::string& identity, const std::string& what) {
  // Rate-limited: a hostile or broken peer must not flood the log.
  const auto now = Clock::now();
  if (now - last_problem_log_ < std::chrono::seconds(1)) {
    ++problems_suppressed_;
    return;
  }
  if (problems_suppressed_ > 0) {
    spdlog::warn("peer {}: {} ({} similar problems not logged)", printable(identity), what,
                 problems_suppressed_);
  } else {
    spdlog::warn("peer {}: {}", printable(identity), what);
  }
  problems_suppressed_ = 0;
  last_problem_log_ = now;
}

void Dispatcher::poll_once(std::chrono::milliseconds timeout) {
  std::vector<zmq::pollitem_t> items = {{socket_->handle(), 0, ZMQ_POLLIN, 0}};
  try {
    zmq::poll(items, timeout);
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR)
      return;  // a signal: the caller checks its stop flag
    throw;
  }
  // Drain whatever is queued, but bound the work per call so heartbeats and
  // liveness checks still run under a flood.
  for (int i = 0; i < 10000; ++i) {
    std::vector<zmq::message_t> frames;
    zmq::recv_result_t got;
    try {
      got = zmq::recv_multipart(*socket_, std::back_inserter(frames), zmq::recv_flags::dontwait);
    } catch (const zmq::error_t&) {
      ++ledger_.stats().messages_malformed;
      continue;
    }
    if (!got)
      break;
    const std::string identity = frames.empty() ? std::string() : frames[0].to_string();
    if (frames.size() != 3) {
      ++ledger_.stats().messages_malformed;
      log_peer_problem(identity, "message with " + std::to_string(frames.size()) +
                                     " frames instead of 3, dropped");
      continue;
    }
    handle_message(identity, frames[1].to_string_view(), frames[2].to_string_view(),
                   curve_user_id(frames[1]));
  }
}

std::string Dispatcher::curve_user_id(const zmq::message_t& frame) const {
  if (!zap_)
    return {};
  const char* id = zmq_msg_gets(frame.handle(), "User-Id");
  return id ? std::string(id) : std::string();
}

void Dispatcher::handle_message(const std::string& identity, std::string_view header,
                                std::string_view body, std::string curve_key) {
  DispatcherStats& stats = ledger_.stats();
  v1::Envelope env;
  const DecodeStatus status = decode_envelope(
      header, body, static_cast<std::size_t>(options_.config.max_message_bytes()), env);
  if (status == DecodeStatus::kBadHeader && header.starts_with("SINEW")) {
    // Our protocol, another version: tell the worker why before it retries.
    ++stats.messages_malformed;
    const std::string theirs = sanitized(std::string(header), 16);
    if (reject_budget()) {
      send_reject(identity, "protocol mismatch: master speaks " + std::string(kProtocolHeader) +
                                ", worker sent " + theirs);
    }
    log_peer_problem(identity, "rejected: protocol " + theirs);
    return;
  }
  if (status != DecodeStatus::kOk) {
    ++stats.messages_malformed;
    log_peer_problem(identity, std::string(to_string(status)) + ", dropped");
    return;
  }
  if (refused_.contains(identity)) {
    // Dropped for its results: whatever it says, it gets no session again.
    if (reject_budget()) {
      send_reject(identity, "refused for the rest of this run: it sent invalid results");
    }
    return;
  }
  if (env.has_hello()) {
    on_hello(identity, env.hello(), std::move(curve_key));
    return;
  }
  auto it = sessions_.find(identity);
  if (it == sessions_.end()) {
    // Not (or no longer) a known worker. A worker that outlived its session
    // is told so, and says hello again.
    // Rejects are rate-limited so a flood from strangers is not echoed back.
    if ((env.has_heartbeat() || env.has_result()) && reject_budget()) {
      send_reject(identity, "unknown session: say hello first", true);
    }
    return;
  }
  Session& session = it->second;
  session.last_seen = Clock::now();
  switch (env.body_case()) {
    case v1::Envelope::kResult:
      on_result(identity, session, std::move(*env.mutable_result()));
      break;
    case v1::Envelope::kHeartbeat:
      ledger_.heartbeat(session.serial,
                        env.heartbeat().has_evaluating() ? &env.heartbeat().evaluating() : nullptr);
      break;
    case v1::Envelope::kGoodbye:
      if (session_log_budget()) {
        spdlog::info("worker {} said goodbye: {}", session.worker_id,
                     sanitized(env.goodbye().reason(), 200));
      }
      if (env.goodbye().has_abandoned()) {
        ledger_.abandoned(session.serial, env.goodbye().abandoned(), Clock::now());
        act_on_drops();
        if (!sessions_.contains(identity))
          break;  // the ledger ended it (a calibration task it could not finish)
      }
      end_session(identity, Ledger::Ending::kGoodbye);
      break;
    default:
      ++stats.messages_malformed;
      log_peer_problem(identity, "unexpected message from a worker, dropped");
      break;
  }
}

void Dispatcher::on_result(const std::string& identity, Session& session, v1::Result result) {
  // A worker's error text goes into the log and failures.csv: printable
  // and bounded (a failed task is never accepted, so this changes no result).
  if (result.outcome() == v1::OUTCOME_INTERNAL_ERROR)
    result.set_error(sanitized(result.error(), 200));
  const Ledger::Verdict verdict = ledger_.result(session.serial, std::move(result), Clock::now());
  if (verdict == Ledger::Verdict::kNotHolder)
    log_peer_problem(identity, "result for a task it was never sent, dropped");
  act_on_drops();  // the session may be gone now
}

}  // namespace sinew::master
