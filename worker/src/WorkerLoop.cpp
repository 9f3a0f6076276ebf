#include "sinew/worker/WorkerLoop.hpp"

#include <netdb.h>
#include <poll.h>
#include <pthread.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <unordered_map>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "sinew/common/Error.hpp"
#include "sinew/common/Fingerprint.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/worker/Simulation.hpp"

namespace sinew::worker {
namespace {

using Clock = std::chrono::steady_clock;

// What fault_injection.crash_worker compares with crash_gene_above: the
// first link's weight of a NEAT genome, else the first gene (-inf if none).
double crash_value(const v1::Genome& genome) {
  if (genome.has_neat())
    return genome.neat().links_size() > 0 ? genome.neat().links(0).weight()
                                          : -std::numeric_limits<double>::infinity();
  return genome.genes_size() > 0 ? genome.genes(0) : -std::numeric_limits<double>::infinity();
}

// Compiled scenarios by hash. The master sends a scenario to a session only
// with the first task of it that the session gets, so the worker must keep
// every scenario of the current session: a study's runs share one pool, and
// their tasks arrive interleaved. Entries outlive their session (the next
// session's first task of a scenario skips the compile), but only those of
// the current session are sure to be needed: when the cache is full, the
// others go; when all of them belong to the current session, a new one is
// refused (an internal error the master charges to this worker).
struct CachedScenario {
  std::shared_ptr<const CompiledScenario> compiled;
  v1::FaultInjectionConfig faults;  // test-only switches of that scenario
  std::uint64_t session = 0;        // the last session that used it
};

class ScenarioCache {
 public:
  void begin_session() { ++session_; }

  const CachedScenario* find(std::uint64_t hash) {
    auto it = entries_.find(hash);
    if (it == entries_.end())
      return nullptr;
    it->second.session = session_;
    return &it->second;
  }

  // Throws Error when kMaxWorkerScenarios of this session are held already.
  const CachedScenario* put(std::uint64_t hash, CachedScenario s) {
    if (entries_.size() >= kMaxWorkerScenarios) {
      std::erase_if(entries_, [&](const auto& entry) { return entry.second.session != session_; });
    }
    if (entries_.size() >= kMaxWorkerScenarios) {
      const std::string why = "this worker already holds " + std::to_string(entries_.size()) +
                              " scenarios for this master session (its limit); scenario " +
                              std::to_string(hash) + " refused";
      spdlog::error("{}", why);
      throw Error(why);
    }
    s.session = session_;
    return &(entries_[hash] = std::move(s));
  }

 private:
  std::unordered_map<std::uint64_t, CachedScenario> entries_;
  std::uint64_t session_ = 0;
};

// CPU time used so far by the thread behind `clock` (pthread_getcpuclockid).
std::chrono::nanoseconds cpu_time(clockid_t clock) {
  timespec t{};
  ::clock_gettime(clock, &t);
  return std::chrono::seconds(t.tv_sec) + std::chrono::nanoseconds(t.tv_nsec);
}

// Ends this process when one evaluation has used more CPU time than the
// master's liveness window. Its wall time is longer still, so by then the
// master has written the session off (a worker is silent while it
// evaluates) and would drop the result, and a simulation that never ends
// would hold the process, and its core, for good. `sinew run` and
// `sinew-worker --processes` start a fresh process; the master charges the
// task an attempt, as it does a genome that crashes its worker. CPU time,
// not wall time: a loaded machine, or a worker stopped (SIGSTOP) and
// continued, does not make a sound evaluation look hung.
//
// The evaluating thread only notes each evaluation's start and end, under an
// uncontended lock: no system call and no wake-up per task, which a worker
// of one-step tasks does tens of thousands of times a second. The watchdog
// looks every limit / 8 (at least 10 ms) and measures an evaluation's CPU time
// from the first look that saw it running: it never stops an evaluation
// before the limit, and stops a hung one within 1.25 x the limit.
class Watchdog {
 public:
  // Watches evaluations run by the thread that constructs it.
  Watchdog() {
    if (::pthread_getcpuclockid(::pthread_self(), &clock_) != 0) {
      throw Error("cannot read this thread's CPU clock");
    }
    thread_ = std::thread([this] { watch(); });
  }
  ~Watchdog() {
    {
      std::lock_guard lock(mu_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  void begin(const v1::TaskId& id, std::chrono::milliseconds limit) {
    std::lock_guard lock(mu_);
    id_ = id;
    limit_ = limit;
    ++evaluations_;
    running_ = true;
  }
  void end() {
    std::lock_guard lock(mu_);
    running_ = false;
  }

 private:
  void watch() {
    std::unique_lock lock(mu_);
    std::uint64_t seen = 0;              // the evaluation the last look saw running
    std::chrono::nanoseconds seen_at{};  // this thread's CPU time at the first look that saw it
    while (!done_) {
      if (running_) {
        const auto now = cpu_time(clock_);
        if (evaluations_ != seen) {
          seen = evaluations_;
          seen_at = now;
        } else if (now - seen_at > limit_) {
          stop(now - seen_at);
        }
      }
      wake_.wait_for(
          lock, std::max<std::chrono::milliseconds>(limit_ / 8, std::chrono::milliseconds(10)));
    }
  }

  [[noreturn]] void stop(std::chrono::nanoseconds used) const {
    spdlog::error(
        "the evaluation of generation {} individual {} trial {} used over {} ms of CPU time, "
        "longer than the master waits for a silent worker ({} ms); this process stops so that a "
        "fresh one takes its place",
        id_.generation(), id_.individual(), id_.trial(),
        std::chrono::duration_cast<std::chrono::milliseconds>(used).count(), limit_.count());
    spdlog::default_logger()->flush();
    std::_Exit(kExitEvaluationHung);
  }

  clockid_t clock_{};
  std::mutex mu_;
  std::condition_variable wake_;
  bool done_ = false;
  bool running_ = false;           // an evaluation is under way
  std::uint64_t evaluations_ = 0;  // begun so far
  std::chrono::milliseconds limit_{1000};
  v1::TaskId id_;
  std::thread thread_;
};

// WorkerOptions::test_flip_fitness_bit: the neighbouring double.
double flip_lowest_bit(double x) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  bits ^= 1;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

// This worker's fingerprint, with the test-only overrides applied.
v1::BuildFingerprint worker_fingerprint(const WorkerOptions& options) {
  v1::BuildFingerprint f = physics_fingerprint();
  for (const std::string& entry : options.test_fingerprint) {
    if (!set_fingerprint_field(f, entry)) {
      throw Error("--test-fingerprint " + entry + ": not FIELD=VALUE of a fingerprint field");
    }
  }
  return f;
}

// How long a result may wait for others to go with it (Session::evaluate_next).
constexpr std::chrono::milliseconds kHoldResults{1};

enum class SessionEnd { kStopped, kReconnect, kRejected };

// What a failed ZeroMQ handshake means for this worker, from the socket
// monitor's event (ZMQ_EVENT_HANDSHAKE_FAILED_*) and its value.
std::string handshake_problem(std::uint16_t event, std::uint32_t value, bool curve) {
  if (event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) {
    return "the master refused this worker's CURVE key (ZAP status " + std::to_string(value) +
           "): add its public key (the .pub beside --curve-key) to the master's --allow-workers "
           "file";
  }
  std::string detail;
  if (event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%08x", value);
    detail = std::string("ZMTP error ") + code;
  } else {
    detail = zmq_strerror(static_cast<int>(value));
  }
  // Two plaintext peers always complete their handshake: one that fails
  // is a mismatch of security settings.
  return (curve ? std::string("the master does not speak CURVE, or --master-key is not its "
                              "public key")
                : std::string("the master speaks CURVE: give this worker --curve-key and "
                              "--master-key")) +
         " (the security handshake failed: " + detail + ")";
}

// Whether a ZeroMQ peer answers at a tcp:// endpoint within `wait`: a ZMTP
// peer sends its greeting (first byte 0xFF) as soon as a connection opens. A
// relay, tunnel or port forward whose master is down accepts the worker's
// connection and closes it without a byte, and ZeroMQ reports that as a
// failed handshake too; such failures say nothing about the keys. Endpoints
// it cannot probe (ipc://, unparsable) count as answering.
bool zmtp_peer_answers(const std::string& endpoint, std::chrono::milliseconds wait) {
  const std::optional<TcpEndpoint> tcp = split_tcp_endpoint(endpoint);
  if (!tcp)
    return true;
  std::string_view host = tcp->host;
  if (host.size() > 1 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* address = nullptr;
  if (::getaddrinfo(std::string(host).c_str(), std::string(tcp->port).c_str(), &hints, &address) !=
      0)
    return true;
  const int fd = ::socket(address->ai_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  bool answered = false;
  if (fd >= 0) {
    const auto end = Clock::now() + wait;
    ::connect(fd, address->ai_addr, address->ai_addrlen);  // EINPROGRESS; poll says when
    pollfd p{fd, POLLIN, 0};  // data, or the end of the connection (POLLHUP, POLLERR)
    while (true) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count();
      const int ready = left > 0 ? ::poll(&p, 1, static_cast<int>(left)) : 0;
      if (ready < 0 && errno == EINTR)
        continue;
      if (ready <= 0)
        break;  // nothing within `wait`
      unsigned char first = 0;
      const ssize_t n = ::recv(fd, &first, 1, 0);
      if (n < 0 && (errno == EAGAIN || errno == EINTR))
        continue;
      answered = n == 1 && first == 0xFF;
      break;  // a byte, or closed, refused or reset
    }
    ::close(fd);
  }
  ::freeaddrinfo(address);
  return answered;
}

// Failed handshakes, over sessions. One that may be a relay's (the connection
// closed before the master answered) counts only while a ZMTP peer answers
// and no relay has been seen without its master for a while: ZeroMQ tells of
// failures after the fact, so those of connections made while the master was
// down may be read just after it came up.
struct Handshakes {
  int refused = 0;                   // in a row
  Clock::time_point master_missing;  // when a relay was last seen without its master
};
constexpr std::chrono::seconds kRelayGrace{2};

class Session {
 public:
  Session(zmq::context_t& ctx, const WorkerOptions& opts, ScenarioCache& cache, Watchdog& watchdog,
          Handshakes& handshakes, const v1::BuildFingerprint& fingerprint)
      : opts_(opts),
        fingerprint_(fingerprint),
        cache_(cache),
        watchdog_(watchdog),
        socket_(ctx, zmq::socket_type::dealer),
        monitor_(ctx, zmq::socket_type::pair),
        handshakes_(handshakes) {
    // Handshake failures are told only to a socket monitor: without it a
    // refused worker would see a master that is silent for ever.
    static std::atomic<int> monitors{0};
    const std::string monitor_address =
        "inproc://sinew-worker-monitor-" + std::to_string(++monitors);
    if (zmq_socket_monitor(
            socket_.handle(), monitor_address.c_str(),
            ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
                ZMQ_EVENT_HANDSHAKE_FAILED_AUTH | ZMQ_EVENT_HANDSHAKE_SUCCEEDED) != 0) {
      throw Error(std::string("cannot monitor the worker's socket: ") + zmq_strerror(zmq_errno()));
    }
    monitor_.set(zmq::sockopt::linger, 0);
    monitor_.connect(monitor_address);
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(opts.max_message_bytes) + 1024);
    if (!opts.curve_server_key.empty()) {
      socket_.set(zmq::sockopt::curve_serverkey, opts.curve_server_key);
      socket_.set(zmq::sockopt::curve_publickey, opts.curve_public_key);
      socket_.set(zmq::sockopt::curve_secretkey, opts.curve_secret_key);
    }
    socket_.connect(opts.endpoint);
    header_ = opts.protocol_header.empty() ? std::string(kProtocolHeader) : opts.protocol_header;
    interval_ = opts.heartbeat_interval;
    liveness_ = opts.liveness;
  }

  bool welcomed() const { return welcomed_; }

  ~Session() { zmq_socket_monitor(socket_.handle(), nullptr, 0); }

  SessionEnd run() {
    cache_.begin_session();  // the master sends every scenario afresh to a new session
    send_hello();
    last_heard_ = Clock::now();
    while (!stopped()) {
      if (tasks_.empty()) {
        flush();
        if (!wait_for_master())
          continue;  // a signal: the loop condition checks the stop flag
        if (auto end = check_handshakes())
          return *end;
      }
      if (auto end = receive())
        return *end;
      if (!tasks_.empty() && !stopped())
        evaluate_next();
      const auto now = Clock::now();
      // Silence counts only while this worker waits for the master: tasks
      // it holds are answered first (the master does not speak while the
      // worker holds all the tasks it may).
      if (tasks_.empty() && now - last_heard_ > interval_ * liveness_) {
        spdlog::warn(
            "master {} silent for {} ms; reconnecting", opts_.endpoint,
            std::chrono::duration_cast<std::chrono::milliseconds>(now - last_heard_).count());
        return SessionEnd::kReconnect;
      }
      // One hello per session: the socket queues it until the master is
      // there. Another would reach it too, and each hello starts a session
      // afresh there: a worker started before its master joined, left and
      // joined again. A master that never answers ends the session above,
      // and the next one (a new socket) says hello again.
      if (welcomed_ && pending_.empty() && now - last_sent_ >= interval_) {
        v1::Envelope env;
        env.mutable_heartbeat();
        send(env);
      }
    }
    flush();
    if (welcomed_) {
      v1::Envelope bye;
      bye.mutable_goodbye()->set_reason("worker stopping");
      send(bye);
    }
    return SessionEnd::kStopped;
  }

 private:
  bool stopped() const { return opts_.stop != nullptr && opts_.stop->load(); }

  // Waits up to a quarter heartbeat (at most 100 ms) for the master or the
  // socket monitor; false if a signal cut the wait short.
  bool wait_for_master() {
    std::array<zmq::pollitem_t, 2> items = {zmq::pollitem_t{socket_.handle(), 0, ZMQ_POLLIN, 0},
                                            zmq::pollitem_t{monitor_.handle(), 0, ZMQ_POLLIN, 0}};
    try {
      zmq::poll(items.data(), items.size(),
                std::min(interval_ / 4, std::chrono::milliseconds(100)));
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR)
        throw;
      return false;
    }
    return true;
  }

  // Takes every message the socket holds: tasks join the queue, the rest is
  // handled at once (a goodbye or a rejection ends the session).
  std::optional<SessionEnd> receive() {
    while (zmq::recv_multipart(socket_, std::back_inserter(frames_), zmq::recv_flags::dontwait)) {
      last_heard_ = Clock::now();
      auto end = handle(frames_);
      frames_.clear();
      if (end)
        return end;
      if (stopped())
        break;
    }
    return std::nullopt;
  }

  // Evaluates the oldest queued task. Its result waits with the others for
  // one burst of sends (one wake-up of the sockets' threads here and at the
  // master, instead of one per result), until as many results wait as tasks
  // remain queued (so the master refills the queue before it runs dry), or
  // the queue is empty, or the oldest waiting result's evaluation started
  // kHoldResults ago (so a result of an evaluation that long goes at once).
  void evaluate_next() {
    const v1::Task task = std::move(tasks_.front());
    tasks_.pop_front();
    const auto start = Clock::now();
    if (pending_.empty())
      held_since_ = start;
    on_task(task, start);
    if (pending_.size() >= tasks_.size() || Clock::now() - held_since_ >= kHoldResults)
      flush();
  }

  void flush() {
    for (const std::string& body : pending_)
      send_body(body);
    pending_.clear();
  }

  // Reads the socket monitor's events: each failed handshake is logged with
  // its meaning; kMaxRefusedHandshakes in a row (over sessions) end the worker.
  std::optional<SessionEnd> check_handshakes() {
    std::vector<zmq::message_t> event;
    while (zmq::recv_multipart(monitor_, std::back_inserter(event), zmq::recv_flags::dontwait)) {
      if (event.size() < 1 || event[0].size() < 6) {
        event.clear();
        continue;
      }
      std::uint16_t id = 0;
      std::uint32_t value = 0;
      std::memcpy(&id, event[0].data(), sizeof id);
      std::memcpy(&value, static_cast<const char*>(event[0].data()) + 2, sizeof value);
      event.clear();
      if (id == ZMQ_EVENT_HANDSHAKE_SUCCEEDED) {
        handshakes_.refused = 0;
        continue;
      }
      if (id == ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL && perhaps_a_relay_without_master())
        continue;
      const std::string why = handshake_problem(id, value, !opts_.curve_server_key.empty());
      if (++handshakes_.refused >= kMaxRefusedHandshakes) {
        spdlog::error("cannot join the master {}: {}; giving up after {} failed handshakes",
                      opts_.endpoint, why, handshakes_.refused);
        return SessionEnd::kRejected;
      }
      spdlog::warn("master {}: {}", opts_.endpoint, why);
    }
    return std::nullopt;
  }

  // A connection that closed during its handshake: a relay, tunnel or port
  // forward whose master is down (or was, a moment ago), not a wrong key.
  bool perhaps_a_relay_without_master() {
    const auto now = Clock::now();
    if (zmtp_peer_answers(opts_.endpoint, std::chrono::seconds(1)))
      return now - handshakes_.master_missing < kRelayGrace;
    handshakes_.master_missing = now;
    handshakes_.refused = 0;
    if (!told_no_master_) {
      spdlog::warn(
          "master {}: something there (a relay, tunnel or port forward) closed the connection "
          "before the master answered; waiting for the master",
          opts_.endpoint);
      told_no_master_ = true;
    }
    return true;
  }

  void fill_hello(v1::Envelope& env) const {
    auto* h = env.mutable_hello();
    h->set_protocol_version(opts_.protocol_version != 0 ? opts_.protocol_version
                                                        : kProtocolVersion);
    h->set_worker_id(opts_.id);
    h->set_host(host_name());
    h->set_pid(static_cast<std::uint32_t>(::getpid()));
    h->set_slots(1);
    h->add_capabilities("ga-real");
    h->add_capabilities("dmm");
    *h->mutable_fingerprint() = fingerprint_;
  }

  void send_hello() {
    v1::Envelope env;
    fill_hello(env);
    send(env);
  }

  void send(const v1::Envelope& env) { send_body(encode_envelope(env)); }

  void send_body(const std::string& body) {
    std::array<zmq::const_buffer, 2> frames = {zmq::buffer(header_), zmq::buffer(body)};
    // DEALER queues while disconnected; dontwait so a full queue never blocks us.
    (void)zmq::send_multipart(socket_, frames, zmq::send_flags::dontwait);
    last_sent_ = Clock::now();
  }

  std::optional<SessionEnd> handle(std::vector<zmq::message_t>& frames) {
    if (frames.size() != 2) {
      spdlog::warn("dropped a message of {} frames from the master", frames.size());
      return std::nullopt;
    }
    v1::Envelope env;
    const auto status = decode_envelope(frames[0].to_string_view(), frames[1].to_string_view(),
                                        opts_.max_message_bytes, env);
    if (status != DecodeStatus::kOk) {
      spdlog::warn("dropped a message from the master: {}", to_string(status));
      return std::nullopt;
    }
    switch (env.body_case()) {
      case v1::Envelope::kWelcome: {
        welcomed_ = true;
        const auto& w = env.welcome();
        if (w.heartbeat_interval_ms() > 0)
          interval_ = std::chrono::milliseconds(w.heartbeat_interval_ms());
        if (w.liveness() > 0)
          liveness_ = static_cast<int>(w.liveness());
        spdlog::info("welcomed by {} (run {})", opts_.endpoint, w.run_id());
        return std::nullopt;
      }
      case v1::Envelope::kReject:
        if (env.reject().retry()) {
          spdlog::info("master asks for a new hello: {}", env.reject().reason());
          return SessionEnd::kReconnect;
        }
        spdlog::error("rejected by the master {}: {}", opts_.endpoint, env.reject().reason());
        return SessionEnd::kRejected;
      case v1::Envelope::kTask:
        tasks_.push_back(std::move(*env.mutable_task()));
        return std::nullopt;
      case v1::Envelope::kHeartbeat:
        return std::nullopt;
      case v1::Envelope::kGoodbye:
        spdlog::info("master said goodbye: {}", env.goodbye().reason());
        return SessionEnd::kReconnect;
      default:
        spdlog::warn("dropped an unexpected message from the master");
        return std::nullopt;
    }
  }

  // Evaluates one task; its result joins pending_.
  void on_task(const v1::Task& task, Clock::time_point start) {
    // The master hears nothing from this worker until the result: past its
    // liveness window (plus one interval for the messages in flight) it has
    // given the task to another.
    watchdog_.begin(task.id(), interval_ * liveness_ + interval_);
    v1::Envelope env;
    v1::Result* result = env.mutable_result();
    try {
      const CachedScenario* scenario = cache_.find(task.scenario_hash());
      if (scenario == nullptr && task.has_scenario()) {
        if (scenario_hash(task.scenario()) != task.scenario_hash()) {
          throw Error("the scenario does not match its hash");
        }
        scenario = cache_.put(task.scenario_hash(),
                              {compile(task.scenario()), task.scenario().fault_injection()});
      }
      if (scenario == nullptr) {
        throw Error("unknown scenario " + std::to_string(task.scenario_hash()));
      }
      const auto& faults = scenario->faults;
      if ((faults.crash_worker() || faults.hang_worker()) &&
          crash_value(task.genome()) > faults.crash_gene_above()) {
        if (faults.crash_worker())
          std::abort();  // fault injection: a genome that kills its worker every time
        // one whose simulation never ends: it burns CPU time, as a hung solver would
        volatile std::uint64_t spin = 0;
        while (faults.hang_worker()) {
          spin = spin + 1;
        }
      }
      EvaluationOptions options;
      options.solve_test = task.solve_test();
      *result = evaluate(*scenario->compiled, task.genome(), task.seed(), options);
      if (opts_.test_flip_fitness_bit)
        result->set_fitness(flip_lowest_bit(result->fitness()));
    } catch (const std::exception& e) {
      result->Clear();
      result->set_outcome(v1::OUTCOME_INTERNAL_ERROR);
      result->set_fitness(0.0);
      result->set_error(e.what());
    }
    watchdog_.end();
    *result->mutable_id() = task.id();
    result->set_wall_seconds(std::chrono::duration<double>(Clock::now() - start).count());
    pending_.push_back(encode_envelope(env));
  }

  const WorkerOptions& opts_;
  const v1::BuildFingerprint& fingerprint_;
  ScenarioCache& cache_;
  Watchdog& watchdog_;
  zmq::socket_t socket_;
  zmq::socket_t monitor_;  // handshake events of socket_
  Handshakes& handshakes_;
  bool told_no_master_ = false;  // that a relay closed connections, in this session's log
  std::string header_;
  std::chrono::milliseconds interval_;
  int liveness_;
  bool welcomed_ = false;
  Clock::time_point last_heard_;
  Clock::time_point last_sent_;
  std::vector<zmq::message_t> frames_;  // of the message being received
  std::deque<v1::Task> tasks_;          // received, not yet evaluated
  std::vector<std::string> pending_;    // encoded results not yet sent
  Clock::time_point held_since_;        // when the first of pending_ began its evaluation
};

void sleep_unless_stopped(std::chrono::milliseconds d, const std::atomic<bool>* stop) {
  const auto end = Clock::now() + d;
  while (Clock::now() < end) {
    if (stop != nullptr && stop->load())
      return;
    std::this_thread::sleep_for(std::min(std::chrono::milliseconds(20),
                                         std::chrono::duration_cast<std::chrono::milliseconds>(
                                             end - Clock::now() + std::chrono::milliseconds(1))));
  }
}

}  // namespace

int run_worker(const WorkerOptions& options) {
  const v1::BuildFingerprint fingerprint = worker_fingerprint(options);
  spdlog::debug("build: {}", describe_fingerprint(fingerprint));
  zmq::context_t ctx(1);
  ScenarioCache cache;
  Watchdog watchdog;
  auto backoff = options.backoff_initial;
  Handshakes handshakes;
  spdlog::info("worker {} connecting to {}", options.id, options.endpoint);
  while (options.stop == nullptr || !options.stop->load()) {
    SessionEnd end;
    bool was_welcomed = false;
    {
      Session session(ctx, options, cache, watchdog, handshakes, fingerprint);
      end = session.run();
      was_welcomed = session.welcomed();
    }
    if (end == SessionEnd::kStopped)
      break;
    if (end == SessionEnd::kRejected)
      return 1;
    if (was_welcomed)
      backoff = options.backoff_initial;  // it was there: retry soon
    sleep_unless_stopped(backoff, options.stop);
    backoff = std::min(backoff * 2, options.backoff_max);
  }
  spdlog::info("worker {} stopped", options.id);
  return 0;
}

}  // namespace sinew::worker
