#include "sinew/master/Dispatcher.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "sinew/common/Error.hpp"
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
        if (req.size() >= 7 && version == "1.0" && req[5].to_string() == "CURVE" &&
            req[6].size() == 32) {
          char z85[41] = {};
          zmq_z85_encode(z85, static_cast<const std::uint8_t*>(req[6].data()), 32);
          ok = allowed_.contains(z85);
          if (!ok) {
            ++refused_;
            spdlog::warn("refused a worker with an unknown CURVE key {}", z85);
          }
        }
        std::array<zmq::const_buffer, 6> reply = {
            zmq::buffer(std::string_view("1.0")),
            zmq::buffer(id),
            zmq::buffer(std::string_view(ok ? "200" : "400")),
            zmq::buffer(std::string_view(ok ? "OK" : "key not allowed")),
            zmq::buffer(std::string_view("")),
            zmq::buffer(std::string_view(""))};
        (void)zmq::send_multipart(socket_, reply);
      } catch (const zmq::error_t& e) {
        if (e.num() == ETERM)
          return;
      }
    }
  }

  zmq::socket_t socket_;
  std::set<std::string> allowed_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> refused_{0};
  std::thread thread_;
};

namespace {

// The reason a session ends when its worker stops cleanly: no task it held
// is to blame.
constexpr const char* kSaidGoodbye = "said goodbye";
// The reason a session ends when the master drops it for its answers: the
// tasks it held did not fail, it did.
constexpr const char* kDropped = "dropped for its results";

// Whether a session ending for `why` blames none of the tasks it held.
bool blameless(const char* why) {
  return std::string_view(why) == kSaidGoodbye || std::string_view(why) == kDropped;
}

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

// Whether a task is among the share `fraction` chosen for verification: a
// hash of its evaluation seed (itself from the run's seed) and its id, so
// the choice depends only on the config and seed, and draws nothing from
// the breeding random streams.
bool chosen_for_verification(const v1::Task& task, double fraction) {
  if (!(fraction > 0.0))
    return false;
  std::uint64_t x = task.seed() ^ (std::uint64_t{task.id().generation()} << 40) ^
                    (std::uint64_t{task.id().individual()} << 16) ^ task.id().trial();
  x += 0x9e3779b97f4a7c15ull;  // splitmix64's finaliser
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  x ^= x >> 31;
  return static_cast<double>(x >> 11) * 0x1.0p-53 < fraction;
}

// Two results of one task, compared bit for bit in what enters a run's
// outputs (outcome, fitness, metrics, error): not the id's attempt, nor
// the wall time.
bool same_result(const v1::Result& a, const v1::Result& b) {
  v1::Result x = a;
  v1::Result y = b;
  for (v1::Result* r : {&x, &y}) {
    r->clear_id();
    r->clear_wall_seconds();
  }
  return x.SerializeAsString() == y.SerializeAsString();
}

bool same_task(const v1::TaskId& a, const v1::TaskId& b) {
  return a.generation() == b.generation() && a.individual() == b.individual() &&
         a.trial() == b.trial();
}

}  // namespace

Dispatcher::Dispatcher(DispatcherOptions options, v1::ScenarioConfig scenario)
    : options_(std::move(options)),
      scenario_(std::move(scenario)),
      scenario_hash_(sinew::scenario_hash(scenario_)),
      context_(std::make_unique<zmq::context_t>(1)),
      socket_(std::make_unique<zmq::socket_t>(*context_, zmq::socket_type::router)) {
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
  int n = 0;
  for (const auto& [id, s] : sessions_) {
    if (s.state == SessionState::kReady)
      ++n;
  }
  return n;
}

std::size_t Dispatcher::credit(const Session& s) const {
  // On probation until its first valid result: one task at a time.
  if (s.results_ok == 0) {
    return 1;
  }
  return s.slots + static_cast<std::size_t>(options_.config.prefetch());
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
  ++stats_.workers_rejected;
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
      ++stats_.messages_malformed;
      continue;
    }
    if (!got)
      break;
    const std::string identity = frames.empty() ? std::string() : frames[0].to_string();
    if (frames.size() != 3) {
      ++stats_.messages_malformed;
      log_peer_problem(identity, "message with " + std::to_string(frames.size()) +
                                     " frames instead of 3, dropped");
      continue;
    }
    handle_message(identity, frames[1].to_string_view(), frames[2].to_string_view());
  }
}

void Dispatcher::handle_message(const std::string& identity, std::string_view header,
                                std::string_view body) {
  v1::Envelope env;
  const DecodeStatus status = decode_envelope(
      header, body, static_cast<std::size_t>(options_.config.max_message_bytes()), env);
  if (status == DecodeStatus::kBadHeader && header.starts_with("SINEW")) {
    // Our protocol, another version: tell the worker why before it retries.
    ++stats_.messages_malformed;
    const std::string theirs = sanitized(std::string(header), 16);
    if (reject_budget()) {
      send_reject(identity, "protocol mismatch: master speaks " + std::string(kProtocolHeader) +
                                ", worker sent " + theirs);
    }
    log_peer_problem(identity, "rejected: protocol " + theirs);
    return;
  }
  if (status != DecodeStatus::kOk) {
    ++stats_.messages_malformed;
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
    on_hello(identity, env.hello());
    return;
  }
  auto it = sessions_.find(identity);
  if (it == sessions_.end() || it->second.state != SessionState::kReady) {
    // Not (or no longer) a known worker. A worker that outlived its session
    // is told so, and says hello again.
    // Rejects are rate-limited so a flood from strangers is not echoed back.
    if ((env.has_heartbeat() || env.has_result()) && reject_budget()) {
      send_reject(identity, "unknown session: say hello first", true);
    }
    if (it != sessions_.end())
      sessions_.erase(it);
    return;
  }
  Session& session = it->second;
  session.last_seen = Clock::now();
  switch (env.body_case()) {
    case v1::Envelope::kResult:
      on_result(identity, session, env.result());
      break;
    case v1::Envelope::kHeartbeat:
      ++session.heartbeats;
      break;
    case v1::Envelope::kGoodbye:
      if (session_log_budget()) {
        spdlog::info("worker {} said goodbye: {}", session.worker_id,
                     sanitized(env.goodbye().reason(), 200));
      }
      expire(identity, session, kSaidGoodbye);
      sessions_.erase(identity);
      break;
    default:
      ++stats_.messages_malformed;
      log_peer_problem(identity, "unexpected message from a worker, dropped");
      break;
  }
}

void Dispatcher::on_hello(const std::string& identity, const v1::Hello& hello) {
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
  if (auto it = sessions_.find(identity); it != sessions_.end()) {
    // The same socket saying hello again: start its session afresh.
    expire(identity, it->second, "said hello again");
  }
  Session s;
  s.serial = next_serial_++;
  s.worker_id = sanitized(hello.worker_id(), 128);
  s.host = sanitized(hello.host(), 128);
  s.pid = hello.pid();
  s.slots = hello.slots();
  s.last_seen = Clock::now();
  s.last_sent = s.last_seen;
  if (session_log_budget()) {
    spdlog::info("worker {} joined (host {}, pid {}, {} slot{})", s.worker_id, s.host, s.pid,
                 s.slots, s.slots == 1 ? "" : "s");
  }
  sessions_[identity] = std::move(s);
  ++stats_.workers_joined;
  v1::Envelope env;
  auto* w = env.mutable_welcome();
  w->set_run_id(options_.run_id);
  w->set_heartbeat_interval_ms(static_cast<std::uint32_t>(options_.config.heartbeat_interval_ms()));
  w->set_liveness(static_cast<std::uint32_t>(options_.config.liveness()));
  send(identity, env);
}

std::size_t Dispatcher::find_task(const v1::TaskId& id) const {
  const Batch& b = *batch_;
  const std::size_t index = b.stride > 0 ? static_cast<std::size_t>(id.individual()) * b.stride +
                                               static_cast<std::size_t>(id.trial())
                                         : static_cast<std::size_t>(id.individual());
  // Tasks of a batch are indexed by position; the id must match that task.
  if (index < b.tasks.size() && same_task(b.tasks[index].id(), id)) {
    return index;
  }
  for (std::size_t i = 0; i < b.tasks.size(); ++i) {
    if (same_task(b.tasks[i].id(), id))
      return i;
  }
  return b.tasks.size();
}

std::string Dispatcher::invalid_reason(const v1::Result& result) {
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

void Dispatcher::on_result(const std::string& identity, Session& session,
                           const v1::Result& result) {
  if (!batch_) {
    ++stats_.results_duplicate;
    return;
  }
  Batch& b = *batch_;
  const std::size_t found = find_task(result.id());
  if (found == b.tasks.size()) {
    // A stale generation's result, or an id we never issued.
    ++stats_.results_duplicate;
    return;
  }
  // Only this session may answer a task sent to it: a socket that said
  // hello again, or a worker whose session ended, holds no claim.
  const auto& holders = b.holders[found];
  if (std::find(holders.begin(), holders.end(), session.serial) == holders.end()) {
    ++stats_.results_invalid;
    log_peer_problem(identity, "result for a task it was never sent, dropped");
    return;
  }
  session.outstanding.erase(found);
  if (b.results[found]) {
    release(found, session.serial);
    ++stats_.results_duplicate;
    return;
  }
  if (const std::string why = invalid_reason(result); !why.empty()) {
    ++stats_.results_invalid;
    release(found, session.serial);
    if (b.active[found].empty()) {
      requeue(found, "invalid result", false);
    }
    drop_worker(identity, session, why + " for individual " + std::to_string(found));
    return;
  }
  if (result.outcome() == v1::OUTCOME_INTERNAL_ERROR) {
    on_worker_error(identity, session, found, result);
    return;
  }
  const auto& active = b.active[found];
  const auto mine = std::find_if(active.begin(), active.end(),
                                 [&](const Holder& h) { return h.session == session.serial; });
  if (mine != active.end()) {
    const double turnaround = std::chrono::duration<double>(Clock::now() - mine->sent_at).count();
    ++turnarounds_;
    mean_turnaround_s_ += (turnaround - mean_turnaround_s_) / static_cast<double>(turnarounds_);
  }
  warn_if_near_liveness(session, result.wall_seconds());
  v1::Result accepted = result;
  if (b.verify[found] && !settle_vote(found, session, accepted)) {
    return;  // another worker evaluates it too
  }
  b.results[found] = std::move(accepted);
  b.answered_by[found] = session.serial;
  b.active[found].clear();  // other copies' answers are duplicates now
  ++session.results_ok;
  ++b.done;
  ++stats_.results_accepted;
  // An evaluation is a function of the task: a worker that failed this
  // one, which another worker evaluated, is at fault, not the task.
  for (std::uint64_t serial : b.failed_by[found]) {
    auto it = find_serial(serial);
    if (it != sessions_.end() && it->second.state == SessionState::kReady) {
      drop_worker(it->first, it->second,
                  "failed individual " + std::to_string(found) + ", which worker " +
                      session.worker_id + " evaluated");
    }
  }
}

bool Dispatcher::voted(std::size_t index, std::uint64_t serial) const {
  const auto& votes = batch_->votes[index];
  return std::any_of(votes.begin(), votes.end(),
                     [serial](const Vote& v) { return v.session == serial; });
}

bool Dispatcher::settle_vote(std::size_t index, const Session& session, v1::Result& result) {
  Batch& b = *batch_;
  release(index, session.serial);
  if (voted(index, session.serial)) {
    ++stats_.results_duplicate;  // one session, one vote
    return false;
  }
  auto& votes = b.votes[index];
  votes.push_back({session.serial, session.worker_id, result});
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
    std::vector<std::pair<std::uint64_t, std::string>> liars;
    for (const Vote& v : votes) {
      if (!same_result(v.result, truth))
        liars.emplace_back(v.session, v.worker_id);
    }
    if (liars.empty()) {
      ++stats_.results_verified;
    }
    votes.clear();
    for (const auto& [serial, worker_id] : liars) {
      punish_liar(serial, worker_id, index);
    }
    return true;
  }
  std::vector<std::uint64_t> voters;
  for (const Vote& v : votes)
    voters.push_back(v.session);
  for (std::uint64_t serial : b.failed_by[index])
    voters.push_back(serial);
  if (votes.size() == 1 && !someone_else_ready(voters)) {
    ++stats_.verify_skipped;  // a pool of one: nobody to compare with
    votes.clear();
    return true;
  }
  if (votes.size() == 2) {
    ++stats_.verify_mismatches;
    spdlog::warn("workers {} and {} gave different results for individual {}: a third decides",
                 votes[0].worker_id, votes[1].worker_id, index);
  }
  if (b.active[index].empty()) {
    requeue(index, "verification", false);
  }
  return false;
}

void Dispatcher::punish_liar(std::uint64_t serial, const std::string& worker_id,
                             std::size_t index) {
  Batch& b = *batch_;
  if (drop_log_budget()) {
    spdlog::warn(
        "worker {} gave a result for individual {} that two other workers contradict: dropped, "
        "and its results of this generation are evaluated again",
        worker_id, index);
  }
  auto it = find_serial(serial);
  if (it != sessions_.end() && it->second.state == SessionState::kReady) {
    drop_worker(
        it->first, it->second,
        "a result for individual " + std::to_string(index) + " that two other workers contradict");
  }
  for (std::size_t i = 0; i < b.tasks.size(); ++i) {
    auto& votes = b.votes[i];
    votes.erase(std::remove_if(votes.begin(), votes.end(),
                               [serial](const Vote& v) { return v.session == serial; }),
                votes.end());
    if (b.answered_by[i] == serial && b.results[i] && i != index) {
      b.results[i].reset();
      b.answered_by[i] = 0;
      --b.done;
      ++stats_.results_redone;
      requeue(i, "redone", false);
    }
  }
}

void Dispatcher::on_worker_error(const std::string& identity, Session& session, std::size_t index,
                                 const v1::Result& result) {
  Batch& b = *batch_;
  ++stats_.worker_errors;
  const std::string error = sanitized(result.error(), 200);
  log_peer_problem(identity, "worker " + session.worker_id + " failed individual " +
                                 std::to_string(index) + ": " + error);
  release(index, session.serial);
  if (b.failed_by[index].empty()) {
    b.first_failure[index] = Clock::now();
  }
  b.failed_by[index].push_back(session.serial);
  if (!b.active[index].empty()) {
    return;  // another copy is out
  }
  // The worker is charged, not the task, while a worker that has not
  // failed it is there to take it; when every worker has failed it, each
  // failure counts and the task is scored failed after max_attempts.
  requeue(index, "worker error: " + error, error_charges(index, session));
}

bool Dispatcher::error_charges(std::size_t index, const Session& s) const {
  const Batch& b = *batch_;
  if (someone_else_ready(b.failed_by[index])) {
    return false;
  }
  // A stranger alone (say, before the honest workers have joined) cannot
  // use up a task's attempts at once: the task first waits a liveness
  // window for a worker that has not failed it. A proven worker's
  // failure, with no one else there, is the genome's.
  const auto window = std::chrono::milliseconds(options_.config.heartbeat_interval_ms()) *
                      options_.config.liveness();
  return s.results_ok > 0 || Clock::now() - b.first_failure[index] >= window;
}

bool Dispatcher::may_give(std::size_t index, const Session& s) const {
  const auto& failed = batch_->failed_by[index];
  if (std::find(failed.begin(), failed.end(), s.serial) == failed.end()) {
    return true;
  }
  return error_charges(index, s);
}

void Dispatcher::drop_worker(const std::string& identity, Session& session,
                             const std::string& why) {
  ++stats_.workers_dropped;
  if (refused_.size() < 65536) {
    refused_.insert(identity);  // bounded: a flood of liars cannot grow memory for ever
  }
  if (drop_log_budget()) {
    spdlog::warn("worker {} (host {}, pid {}) dropped for the rest of the run: it sent {}",
                 session.worker_id, session.host, session.pid, why);
  }
  send_reject(identity, "dropped for the rest of this run: it sent " + why);
  expire(identity, session, kDropped);
}

bool Dispatcher::someone_else_ready(const std::vector<std::uint64_t>& excluded) const {
  return std::any_of(sessions_.begin(), sessions_.end(), [&](const auto& entry) {
    return entry.second.state == SessionState::kReady &&
           std::find(excluded.begin(), excluded.end(), entry.second.serial) == excluded.end();
  });
}

std::map<std::string, Dispatcher::Session>::iterator Dispatcher::find_serial(std::uint64_t serial) {
  return std::find_if(sessions_.begin(), sessions_.end(),
                      [serial](const auto& entry) { return entry.second.serial == serial; });
}

void Dispatcher::release(std::size_t index, std::uint64_t serial) {
  auto& active = batch_->active[index];
  active.erase(std::remove_if(active.begin(), active.end(),
                              [serial](const Holder& h) { return h.session == serial; }),
               active.end());
}

void Dispatcher::requeue(std::size_t index, const std::string& why, bool charge) {
  Batch& b = *batch_;
  if (b.results[index]) {
    return;
  }
  b.active[index].clear();
  if (!charge && b.attempts[index] > 0) {
    --b.attempts[index];  // never started: this attempt does not count
  }
  if (b.attempts[index] >= static_cast<std::uint32_t>(options_.config.max_attempts())) {
    v1::Result failed;
    *failed.mutable_id() = b.tasks[index].id();
    failed.set_outcome(v1::OUTCOME_FAILED);
    failed.set_fitness(0.0);
    failed.set_error(std::string("gave up after ") + std::to_string(b.attempts[index]) +
                     " attempts; last: " + why);
    b.results[index] = std::move(failed);
    ++b.done;
    ++stats_.tasks_failed;
    spdlog::warn("individual {} scored failed after {} attempts ({})", index, b.attempts[index],
                 why);
    return;
  }
  b.queue.push_front(index);
  ++stats_.tasks_requeued;
}

void Dispatcher::expire(const std::string& identity, Session& session, const char* why) {
  (void)identity;
  if (session.state == SessionState::kExpired)
    return;
  session.state = SessionState::kExpired;
  ++stats_.workers_expired;
  if (batch_) {
    // Only a worker that died holding one task tells which task it was
    // running. One holding several may have been running any of them (it
    // has slots, or its last result died with it), so none is charged;
    // each goes out alone from now on, where a genome that kills its
    // worker is charged every time and runs out of attempts, and the
    // tasks that happened to share a worker with it are never charged.
    // A task another session still holds (a backup copy) stays with it.
    Batch& b = *batch_;
    std::vector<std::size_t> held;
    for (std::size_t index : session.outstanding) {
      const auto& active = b.active[index];
      if (std::any_of(active.begin(), active.end(),
                      [&](const Holder& h) { return h.session == session.serial; })) {
        held.push_back(index);
      }
    }
    const bool clean = blameless(why);
    for (std::size_t index : held) {
      release(index, session.serial);
      if (!b.active[index].empty()) {
        continue;
      }
      if (held.size() > 1 && !clean) {
        b.suspect[index] = 1;
      }
      requeue(index, why, held.size() == 1 && charges(session, index, why));
    }
  }
  session.outstanding.clear();
  if (session_log_budget()) {
    spdlog::info("worker {} left ({})", session.worker_id, why);
  }
}

bool Dispatcher::charges(const Session& session, std::size_t index, const char* why) {
  if (blameless(why)) {
    return false;  // a clean stop, or a worker dropped for its answers, is not the task's fault
  }
  if (session.results_ok > 0) {
    return true;
  }
  // An unproven worker's first loss of a task is forgiven: it may be a
  // stranger, not a genome that kills workers.
  return batch_->unproven_losses[index]++ > 0;
}

void Dispatcher::warn_if_near_liveness(const Session& session, double wall_seconds) {
  // A worker is silent while it evaluates, so an evaluation longer than the
  // liveness window loses its worker's session and is retried, and fails
  // for good after max_attempts. Say so once, while there is still margin.
  const double window_s = options_.config.heartbeat_interval_ms() * 1e-3 *
                          static_cast<double>(options_.config.liveness());
  if (warned_near_liveness_ || !(wall_seconds > 0.5 * window_s)) {
    return;
  }
  warned_near_liveness_ = true;
  spdlog::warn(
      "an evaluation took {:.2f} s on worker {}, over half of the {:.2f} s a worker may stay "
      "silent (dispatch.liveness x dispatch.heartbeat_interval_ms); longer ones lose their worker "
      "and are retried: raise either key",
      wall_seconds, session.worker_id, window_s);
}

bool Dispatcher::holds_suspect(const Session& session) const {
  return std::any_of(session.outstanding.begin(), session.outstanding.end(),
                     [this](std::size_t index) { return batch_->suspect[index] != 0; });
}

bool Dispatcher::any_proven() const {
  for (const auto& [id, s] : sessions_) {
    if (s.state == SessionState::kReady && s.results_ok > 0) {
      return true;
    }
  }
  return false;
}

bool Dispatcher::proven_for(std::size_t index) const {
  for (const auto& [id, s] : sessions_) {
    if (s.state == SessionState::kReady && s.results_ok > 0 && !voted(index, s.serial) &&
        may_give(index, s)) {
      return true;
    }
  }
  return false;
}

void Dispatcher::check_liveness() {
  const auto now = Clock::now();
  const auto interval = std::chrono::milliseconds(options_.config.heartbeat_interval_ms());
  const auto window = interval * options_.config.liveness();
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    Session& s = it->second;
    if (s.state == SessionState::kReady && now - s.last_seen > window) {
      expire(it->first, s, "silent past its liveness");
      if (options_.on_silent_worker) {
        options_.on_silent_worker(s.host, s.pid);
      }
    }
    if (s.state == SessionState::kExpired) {
      it = sessions_.erase(it);  // memory stays bounded as workers come and go
      continue;
    }
    if (now - s.last_sent >= interval) {
      v1::Envelope env;
      env.mutable_heartbeat();
      if (!send(it->first, env)) {
        expire(it->first, s, "unreachable");
        it = sessions_.erase(it);
        continue;
      }
    }
    ++it;
  }
}

Dispatcher::Clock::duration Dispatcher::task_deadline() const {
  const auto floor = std::chrono::milliseconds(options_.config.min_task_deadline_ms());
  // Before any result has been seen, allow real time: one wall second per
  // simulated second (evaluations run far faster). After, ten times the
  // mean turnaround observed in this run.
  const double seconds = turnarounds_ == 0 ? scenario_.duration() : 10.0 * mean_turnaround_s_;
  const auto derived =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  return std::max<Clock::duration>(floor, derived);
}

void Dispatcher::check_deadlines() {
  Batch& b = *batch_;
  const auto now = Clock::now();
  const auto deadline = task_deadline();
  for (std::size_t i = 0; i < b.tasks.size(); ++i) {
    const auto& active = b.active[i];
    if (b.results[i] || active.empty() ||
        std::any_of(active.begin(), active.end(),
                    [&](const Holder& h) { return now - h.sent_at < deadline; })) {
      continue;
    }
    // The workers may still answer; the first valid result wins either way.
    for (const Holder& h : active) {
      if (auto it = find_serial(h.session); it != sessions_.end()) {
        it->second.outstanding.erase(i);
      }
    }
    ++stats_.deadlines_missed;
    requeue(i, "deadline passed");
  }
}

bool Dispatcher::give(const std::string& identity, Session& s, std::size_t index, bool backup) {
  Batch& b = *batch_;
  v1::Envelope env;
  v1::Task* task = env.mutable_task();
  *task = b.tasks[index];
  task->mutable_id()->set_attempt(backup ? b.attempts[index] - 1 : b.attempts[index]);
  task->set_scenario_hash(scenario_hash_);
  if (!s.has_scenario)
    *task->mutable_scenario() = scenario_;
  if (!send(identity, env)) {
    expire(identity, s, "unreachable");
    return false;
  }
  s.has_scenario = true;
  s.outstanding.insert(index);
  b.active[index].push_back({s.serial, Clock::now(), s.heartbeats});
  b.holders[index].push_back(s.serial);
  if (backup) {
    ++stats_.backups_sent;
  } else {
    ++b.attempts[index];
    ++stats_.tasks_sent;
  }
  return true;
}

void Dispatcher::assign_work() {
  Batch& b = *batch_;
  for (auto& [identity, s] : sessions_) {
    if (b.queue.empty())
      return;
    while (s.state == SessionState::kReady && s.outstanding.size() < credit(s) &&
           !b.queue.empty()) {
      // A task already lost once by an unproven worker waits for a proven
      // one, so strangers that take work and vanish cannot sink a task
      // (unless no proven worker is left to take it).
      // A suspect task goes only to a worker holding nothing else, and
      // that worker is sent nothing more until it answers.
      // A task this worker failed waits for another worker while one is there.
      if (holds_suspect(s)) {
        break;
      }
      const bool wary = s.results_ok == 0 && any_proven();
      auto pick = std::find_if(b.queue.begin(), b.queue.end(), [&](std::size_t index) {
        // A second or third opinion comes from a proven worker while one
        // that has not yet given its opinion is there: a liar's fresh
        // sessions cannot outvote an honest one, and a task the only proven
        // worker has already answered still reaches a newcomer.
        return !(wary && (b.unproven_losses[index] > 0 ||
                          (!b.votes[index].empty() && proven_for(index)))) &&
               !(b.suspect[index] && !s.outstanding.empty()) && may_give(index, s) &&
               !voted(index, s.serial);
      });
      if (pick == b.queue.end()) {
        break;
      }
      const std::size_t index = *pick;
      b.queue.erase(pick);
      if (!give(identity, s, index, false)) {
        b.queue.push_front(index);
        break;
      }
    }
  }
}

void Dispatcher::assign_backups() {
  Batch& b = *batch_;
  auto idle = [this](const Session& s) {
    return s.state == SessionState::kReady &&
           s.outstanding.size() < std::min<std::size_t>(s.slots, credit(s)) && !holds_suspect(s);
  };
  if (!b.queue.empty() || std::none_of(sessions_.begin(), sessions_.end(),
                                       [&](const auto& entry) { return idle(entry.second); })) {
    return;
  }
  // A worker is silent while it evaluates (docs/protocol.md), so one that
  // has sent two heartbeats since it was sent a task holds the task without
  // working on it: a straggler, or a peer that takes tasks and never
  // answers. A silent holder is presumed to be evaluating; the liveness
  // window covers it. A suspect task, or one already lost once, is never
  // copied (it may kill the worker it goes to), nor a task out twice.
  std::vector<std::pair<Clock::time_point, std::size_t>> late;
  for (std::size_t i = 0; i < b.tasks.size(); ++i) {
    if (b.results[i] || b.active[i].size() != 1 || b.suspect[i] || b.attempts[i] > 1 ||
        b.unproven_losses[i] > 0) {
      continue;
    }
    const Holder& h = b.active[i].front();
    auto it = find_serial(h.session);
    if (it != sessions_.end() && it->second.heartbeats >= h.heartbeats_before + 2) {
      late.emplace_back(h.sent_at, i);
    }
  }
  std::sort(late.begin(), late.end());
  for (auto& [identity, s] : sessions_) {
    if (late.empty()) {
      return;
    }
    if (!idle(s)) {
      continue;
    }
    auto pick = std::find_if(late.begin(), late.end(), [&](const auto& entry) {
      const std::size_t i = entry.second;
      const auto& failed = b.failed_by[i];
      return b.active[i].front().session != s.serial &&
             std::find(failed.begin(), failed.end(), s.serial) == failed.end() &&
             !voted(i, s.serial);
    });
    if (pick == late.end()) {
      continue;
    }
    const std::size_t index = pick->second;
    late.erase(pick);
    give(identity, s, index, true);
  }
}

std::vector<v1::Result> Dispatcher::evaluate(std::span<const v1::Task> tasks) {
  batch_.emplace();
  Batch& b = *batch_;
  b.tasks = tasks;
  b.results.resize(tasks.size());
  b.attempts.assign(tasks.size(), 0);
  b.active.assign(tasks.size(), {});
  b.holders.assign(tasks.size(), {});
  b.failed_by.assign(tasks.size(), {});
  b.first_failure.assign(tasks.size(), Clock::time_point{});
  b.votes.assign(tasks.size(), {});
  b.answered_by.assign(tasks.size(), 0);
  b.verify.assign(tasks.size(), 0);
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    b.verify[i] = chosen_for_verification(tasks[i], options_.config.verify_fraction());
  }
  b.unproven_losses.assign(tasks.size(), 0);
  b.suspect.assign(tasks.size(), 0);
  for (std::size_t i = 0; i < tasks.size(); ++i)
    b.queue.push_back(i);
  // The run lays out trial k of individual i at i x trials + k: find the
  // layout once, so a result finds its task without a search.
  if (!tasks.empty()) {
    std::size_t stride = 1;
    while (stride < tasks.size() && tasks[stride].id().individual() == tasks[0].id().individual())
      ++stride;
    bool regular = tasks.size() % stride == 0;
    for (std::size_t i = 0; regular && i < tasks.size(); ++i) {
      regular = tasks[i].id().individual() == i / stride && tasks[i].id().trial() == i % stride;
    }
    b.stride = regular ? stride : 0;
  }
  for (auto& [id, s] : sessions_)
    s.outstanding.clear();

  const auto interval = std::chrono::milliseconds(options_.config.heartbeat_interval_ms());
  const auto tick = std::min(interval / 4, std::chrono::milliseconds(100));
  while (b.done < tasks.size()) {
    if (options_.stop != nullptr && options_.stop->load()) {
      batch_.reset();
      throw Interrupted{};
    }
    assign_work();
    assign_backups();
    poll_once(tick);
    check_liveness();
    check_deadlines();
    if (options_.on_tick) {
      options_.on_tick();
    }
  }
  std::vector<v1::Result> out;
  out.reserve(tasks.size());
  for (auto& r : b.results)
    out.push_back(std::move(*r));
  batch_.reset();
  return out;
}

void Dispatcher::serve_for(std::chrono::milliseconds duration) {
  const auto end = Clock::now() + duration;
  while (Clock::now() < end) {
    if (options_.stop != nullptr && options_.stop->load())
      return;
    poll_once(std::min(std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()),
                       std::chrono::milliseconds(50)));
    check_liveness();
    if (options_.on_tick)
      options_.on_tick();
  }
}

void Dispatcher::say_goodbye(const std::string& reason) {
  v1::Envelope env;
  env.mutable_goodbye()->set_reason(reason);
  for (const auto& [identity, s] : sessions_)
    send(identity, env);
}

}  // namespace sinew::master
