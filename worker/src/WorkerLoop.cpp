#include "sinew/worker/WorkerLoop.hpp"

#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "Evaluator.hpp"
#include "Handshake.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Fingerprint.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/worker/Simulation.hpp"

namespace sinew::worker {
namespace {

using Clock = std::chrono::steady_clock;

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

// An eventfd the evaluation thread writes to wake the session's poll.
class Wakeup {
 public:
  Wakeup() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
    if (fd_ < 0)
      throw Error(std::string("cannot make an eventfd: ") + std::strerror(errno));
  }
  ~Wakeup() { ::close(fd_); }
  Wakeup(const Wakeup&) = delete;
  Wakeup& operator=(const Wakeup&) = delete;

  int fd() const { return fd_; }
  void signal() const {
    const std::uint64_t one = 1;
    (void)!::write(fd_, &one, sizeof one);
  }
  void clear() const {
    std::uint64_t count = 0;
    (void)!::read(fd_, &count, sizeof count);
  }

 private:
  int fd_;
};

enum class SessionEnd { kStopped, kReconnect, kRejected, kHung };

// One master session: hello, then tasks in and results out, on the thread
// that owns the socket, while the Evaluator evaluates. Each session has a
// number of its own: results of an earlier session's tasks are dropped, as
// the master no longer holds that session's claims.
class Session {
 public:
  Session(zmq::context_t& ctx, const WorkerOptions& opts, Evaluator& evaluator,
          const Wakeup& wakeup, Handshakes& handshakes, const v1::BuildFingerprint& fingerprint,
          std::optional<WorkerOptions::Predecessor>& predecessor)
      : opts_(opts),
        fingerprint_(fingerprint),
        evaluator_(evaluator),
        wakeup_(wakeup),
        socket_(ctx, zmq::socket_type::dealer),
        monitor_(ctx, zmq::socket_type::pair),
        handshakes_(handshakes),
        predecessor_(predecessor) {
    static std::atomic<std::uint64_t> sessions{0};
    number_ = ++sessions;
    // Handshake failures are told only to a socket monitor: without it a
    // refused worker would see a master that is silent for ever.
    const std::string monitor_address = "inproc://sinew-worker-monitor-" + std::to_string(number_);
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

  ~Session() {
    evaluator_.drop_queued(number_);
    zmq_socket_monitor(socket_.handle(), nullptr, 0);
  }

  bool welcomed() const { return welcomed_; }

  SessionEnd run() {
    send_hello();
    last_heard_ = Clock::now();
    while (!stopped()) {
      if (!wait())
        continue;  // a signal: the loop condition checks the stop flag
      if (auto end = check_handshakes())
        return *end;
      if (auto end = receive())
        return *end;
      send_results(evaluator_.take_due());
      if (const auto hung = evaluator_.hung()) {
        abandon(*hung);
        return SessionEnd::kHung;
      }
      const auto now = Clock::now();
      // Silence counts only while this worker holds none of the master's
      // tasks: one that holds tasks answers them first, and a master busy
      // breeding is not a master gone.
      if (evaluator_.outstanding(number_) == 0 && now - last_heard_ > interval_ * liveness_) {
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
      if (welcomed_ && now - last_sent_ >= interval_)
        send_heartbeat();
    }
    finish_in_hand();
    if (welcomed_) {
      v1::Envelope bye;
      bye.mutable_goodbye()->set_reason("worker stopping");
      send(bye);
    }
    return SessionEnd::kStopped;
  }

 private:
  bool stopped() const { return opts_.stop != nullptr && opts_.stop->load(); }

  // Waits up to a quarter heartbeat (at most 100 ms) for the master, the
  // socket monitor or the evaluation thread; false if a signal cut it short.
  bool wait() {
    std::array<zmq::pollitem_t, 3> items = {zmq::pollitem_t{socket_.handle(), 0, ZMQ_POLLIN, 0},
                                            zmq::pollitem_t{monitor_.handle(), 0, ZMQ_POLLIN, 0},
                                            zmq::pollitem_t{nullptr, wakeup_.fd(), ZMQ_POLLIN, 0}};
    try {
      zmq::poll(items.data(), items.size(),
                std::min(interval_ / 4, std::chrono::milliseconds(100)));
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR)
        throw;
      return false;
    }
    if (items[2].revents & ZMQ_POLLIN)
      wakeup_.clear();
    return true;
  }

  // Stopping: the evaluation in hand finishes and its result goes out; the
  // tasks queued behind it are dropped (the master gives them to others).
  void finish_in_hand() {
    evaluator_.drop_queued(number_);
    while (evaluator_.outstanding(number_) > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      send_results(evaluator_.take_due(true));
      if (welcomed_ && Clock::now() - last_sent_ >= interval_)
        send_heartbeat();
    }
  }

  void send_results(const std::vector<Evaluated>& done) {
    for (const Evaluated& e : done) {
      if (e.session == number_)
        send_body(e.body);  // else an earlier session's: the master no longer holds its claims
    }
  }

  void send_heartbeat() {
    v1::Envelope env;
    v1::Heartbeat* beat = env.mutable_heartbeat();
    if (const auto task = evaluator_.evaluating(number_))
      *beat->mutable_evaluating() = *task;
    send(env);
  }

  // The watchdog found an evaluation over its CPU limit: tell the master
  // which task it was, so the task (not this worker) is charged.
  void abandon(const v1::TaskId& task) {
    if (!welcomed_)
      return;
    v1::Envelope bye;
    auto* g = bye.mutable_goodbye();
    g->set_reason("the evaluation of generation " + std::to_string(task.generation()) +
                  " individual " + std::to_string(task.individual()) +
                  " used more CPU time than its limit; this process stops");
    *g->mutable_abandoned() = task;
    send(bye);
    socket_.set(zmq::sockopt::linger, 1000);  // the context's end waits for it to go out
  }

  // Takes every message the socket holds: tasks go to the evaluator, the
  // rest is handled at once (a goodbye or a rejection ends the session).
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

  void send_hello() {
    v1::Envelope env;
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
    if (predecessor_) {
      h->mutable_predecessor()->set_pid(predecessor_->pid);
      h->mutable_predecessor()->set_ended(predecessor_->ended);
    }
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
        predecessor_.reset();  // told
        const auto& w = env.welcome();
        if (w.heartbeat_interval_ms() > 0)
          interval_ = std::chrono::milliseconds(w.heartbeat_interval_ms());
        if (w.liveness() > 0)
          liveness_ = static_cast<int>(w.liveness());
        evaluator_.set_cpu_limit(w.evaluation_cpu_limit_ms() > 0
                                     ? std::chrono::milliseconds(w.evaluation_cpu_limit_ms())
                                     : opts_.evaluation_cpu_limit);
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
        evaluator_.push(number_, std::move(*env.mutable_task()));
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

  const WorkerOptions& opts_;
  const v1::BuildFingerprint& fingerprint_;
  Evaluator& evaluator_;
  const Wakeup& wakeup_;
  zmq::socket_t socket_;
  zmq::socket_t monitor_;  // handshake events of socket_
  Handshakes& handshakes_;
  std::optional<WorkerOptions::Predecessor>& predecessor_;  // told until a master welcomes us
  std::uint64_t number_ = 0;
  bool told_no_master_ = false;  // that a relay closed connections, in this session's log
  std::string header_;
  std::chrono::milliseconds interval_;
  int liveness_;
  bool welcomed_ = false;
  Clock::time_point last_heard_;
  Clock::time_point last_sent_;
  std::vector<zmq::message_t> frames_;  // of the message being received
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
  Wakeup wakeup;
  Evaluator evaluator(options, [&wakeup] { wakeup.signal(); });
  auto backoff = options.backoff_initial;
  Handshakes handshakes;
  std::optional<WorkerOptions::Predecessor> predecessor = options.predecessor;
  spdlog::info("worker {} connecting to {}", options.id, options.endpoint);
  while (options.stop == nullptr || !options.stop->load()) {
    SessionEnd end;
    bool was_welcomed = false;
    {
      Session session(ctx, options, evaluator, wakeup, handshakes, fingerprint, predecessor);
      end = session.run();
      was_welcomed = session.welcomed();
    }
    if (end == SessionEnd::kHung) {
      // The evaluation thread cannot be stopped: the goodbye goes out (the
      // context waits for it, up to its linger), then the process ends.
      ctx.close();
      spdlog::default_logger()->flush();
      std::_Exit(kExitEvaluationHung);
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
