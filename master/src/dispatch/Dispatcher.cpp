#include "sinew/master/dispatch/Dispatcher.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "sinew/common/Error.hpp"
#include "sinew/common/Fingerprint.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Scenario.hpp"

namespace sinew::master {

// The ZeroMQ authentication (ZAP, RFC 27) handler for CURVE: a thread
// answering libzmq's requests on inproc://zeromq.zap.01. A key not in the
// allowlist gets 400, as does any request it does not understand, so the
// master fails closed. Started before the ROUTER binds.
class ZapHandler {
 public:
  ZapHandler(zmq::context_t& ctx, std::set<std::string> allowed)
      : socket_(ctx, zmq::socket_type::rep), allowed_(std::move(allowed)) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.bind("inproc://zeromq.zap.01");
    thread_ = std::thread([this] { serve(); });
  }
  ~ZapHandler() {
    stop_ = true;
    thread_.join();
  }
  std::uint64_t refused() const { return refused_; }
  // Refuses a key at every later handshake: a worker dropped for its
  // results cannot come back on a new socket with the same key.
  void refuse(const std::string& z85) {
    const std::lock_guard lock(mutex_);
    if (refused_keys_.size() < 65536)
      refused_keys_.insert(z85);
  }

 private:
  void serve() {
    while (!stop_) {
      std::vector<zmq::pollitem_t> items = {{socket_.handle(), 0, ZMQ_POLLIN, 0}};
      try {
        zmq::poll(items, std::chrono::milliseconds(50));
        std::vector<zmq::message_t> req;
        if (!zmq::recv_multipart(socket_, std::back_inserter(req), zmq::recv_flags::dontwait)) {
          continue;
        }
        const std::string version = req.size() > 0 ? req[0].to_string() : "";
        const std::string id = req.size() > 1 ? req[1].to_string() : "";
        bool ok = false;
        std::string key;
        if (req.size() >= 7 && version == "1.0" && req[5].to_string() == "CURVE" &&
            req[6].size() == 32) {
          char z85[41] = {};
          zmq_z85_encode(z85, static_cast<const std::uint8_t*>(req[6].data()), 32);
          key = z85;
          const bool dropped = is_refused(key);
          ok = allowed_.contains(key) && !dropped;
          if (!ok) {
            ++refused_;
            if (dropped)
              spdlog::warn("refused a worker with CURVE key {}: dropped earlier in this run", key);
            else
              spdlog::warn("refused a worker with an unknown CURVE key {}", key);
          }
        }
        // The user id (the key) comes with every message of the connection.
        const std::string user_id = ok ? key : std::string();
        std::array<zmq::const_buffer, 6> reply = {
            zmq::buffer(std::string_view("1.0")),
            zmq::buffer(id),
            zmq::buffer(std::string_view(ok ? "200" : "400")),
            zmq::buffer(std::string_view(ok ? "OK" : "key not allowed")),
            zmq::buffer(user_id),
            zmq::buffer(std::string_view(""))};
        (void)zmq::send_multipart(socket_, reply);
      } catch (const zmq::error_t& e) {
        if (e.num() == ETERM)
          return;
      }
    }
  }

  bool is_refused(const std::string& z85) {
    const std::lock_guard lock(mutex_);
    return refused_keys_.contains(z85);
  }

  zmq::socket_t socket_;
  std::set<std::string> allowed_;
  std::mutex mutex_;
  std::set<std::string> refused_keys_;  // guarded by mutex_
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> refused_{0};
  std::thread thread_;
};

namespace {

std::string printable(const std::string& identity) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char c : identity) {
    out += hex[c >> 4];
    out += hex[c & 15];
  }
  return out;
}

// A peer's self-description, fit for one log line: printable ASCII only,
// bounded in length (hostile peers must not forge log lines).
std::string sanitized(const std::string& text, std::size_t limit) {
  std::string out;
  for (char c : text.substr(0, limit)) {
    out += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  return out;
}

// A peer's fingerprint with every field made printable and bounded.
v1::BuildFingerprint sanitized(const v1::BuildFingerprint& given) {
  v1::BuildFingerprint out;
  const auto* descriptor = v1::BuildFingerprint::descriptor();
  const auto* reflection = v1::BuildFingerprint::GetReflection();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const auto* field = descriptor->field(i);
    if (reflection->HasField(given, field))
      reflection->SetString(&out, field, sanitized(reflection->GetString(given, field), 256));
  }
  return out;
}

}  // namespace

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
  if (options_.on_tick)
    options_.on_tick();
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

bool Dispatcher::worker_died(const std::string& host, std::uint32_t pid, const std::string& what) {
  const auto serial = session_of_process(host, pid, nullptr, nullptr);
  if (!serial)
    return false;
  on_death(*serial, what);
  act_on_drops();
  return true;
}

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
  if (options_.is_local_worker && options_.is_local_worker(s.host, s.pid))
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
    if (why == Ledger::Ending::kSilent && options_.on_silent_worker)
      options_.on_silent_worker(s.host, s.pid);
  }
}

}  // namespace sinew::master
