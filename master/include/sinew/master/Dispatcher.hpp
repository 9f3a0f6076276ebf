#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "sinew/master/BatchEvaluator.hpp"
#include "sinew/v1/config.pb.h"

namespace zmq {
class context_t;
class socket_t;
}  // namespace zmq

namespace sinew::master {

class ZapHandler;

struct DispatcherOptions {
  std::string bind = "tcp://127.0.0.1:5555";  // "tcp://127.0.0.1:*" picks a free port
  v1::DispatchConfig config;                  // heartbeats, credit, size limit, attempts
  std::string run_id;
  const std::atomic<bool>* stop = nullptr;  // set by a signal handler; checked every poll
  std::function<void()> on_tick;            // called every poll (e.g. to restart local workers)
  // Called with the host and pid a worker gave in its hello when its session
  // expires for silence (e.g. to kill a local worker that is stopped).
  std::function<void(const std::string& host, std::uint32_t pid)> on_silent_worker;
  // CURVE: encrypt, and admit only workers whose public key is allowed. The
  // authentication handler fails closed: any key not in the list is refused.
  bool curve = false;
  std::string curve_secret_key;              // the master's, Z85
  std::set<std::string> curve_allowed_keys;  // workers' public keys, Z85
};

// Counters of what peers did, for the log and reliability tests.
struct DispatcherStats {
  std::uint64_t tasks_sent = 0;
  std::uint64_t results_accepted = 0;
  std::uint64_t results_duplicate = 0;   // late or repeated results, dropped
  std::uint64_t results_invalid = 0;     // unknown task, wrong worker, non-finite fitness
  std::uint64_t messages_malformed = 0;  // bad header, oversized, unparsable
  std::uint64_t workers_joined = 0;
  std::uint64_t workers_rejected = 0;
  std::uint64_t workers_expired = 0;
  std::uint64_t tasks_requeued = 0;
  std::uint64_t tasks_failed = 0;      // gave up after max_attempts
  std::uint64_t deadlines_missed = 0;  // tasks sent again because the first went unanswered
};

// The load-balancing broker inside the master (DESIGN.md, "Master and worker
// protocol"): a ROUTER socket; workers say hello and get welcome or reject;
// each worker holds at most slots + prefetch tasks; results are matched to
// outstanding tasks by id, so late and duplicate ones are dropped; a silent
// worker expires after liveness heartbeat intervals and its tasks go back to
// the queue; a task that fails max_attempts times is scored failed.
//
// Single-threaded: all socket work happens inside evaluate() (and the
// constructor's bind). Never throws because of what a peer sends.
class Dispatcher final : public BatchEvaluator {
 public:
  // Binds at once so a bad address fails before a run starts (throws
  // sinew::Error naming the address). `scenario` is the compiled scenario
  // the tasks refer to by hash.
  Dispatcher(DispatcherOptions options, v1::ScenarioConfig scenario);
  ~Dispatcher() override;

  Dispatcher(const Dispatcher&) = delete;
  Dispatcher& operator=(const Dispatcher&) = delete;

  std::vector<v1::Result> evaluate(std::span<const v1::Task> tasks) override;
  int workers() const override;

  // The endpoint actually bound (with the port chosen if '*' was asked).
  const std::string& endpoint() const { return endpoint_; }
  std::uint64_t scenario_hash() const { return scenario_hash_; }
  const DispatcherStats& stats() const { return stats_; }

  // Processes messages for up to `duration` without a batch (to let workers
  // join before the first generation, or in tests).
  void serve_for(std::chrono::milliseconds duration);

  // Tells every known worker the run is over.
  void say_goodbye(const std::string& reason);

 private:
  using Clock = std::chrono::steady_clock;

  enum class SessionState { kReady, kExpired };

  struct Session {
    SessionState state = SessionState::kReady;
    std::string worker_id;
    std::string host;
    std::uint32_t pid = 0;
    std::uint32_t slots = 1;
    bool has_scenario = false;
    std::uint64_t results_ok = 0;       // valid results delivered; 0 means on probation
    std::set<std::size_t> outstanding;  // task indices in the current batch
    Clock::time_point last_seen;
    Clock::time_point last_sent;
  };

  struct Batch {
    std::span<const v1::Task> tasks;
    std::vector<std::optional<v1::Result>> results;
    std::vector<std::uint32_t> attempts;            // attempts started per task
    std::vector<std::string> assigned_to;           // session identity, empty if queued
    std::vector<Clock::time_point> sent_at;         // when the current attempt went out
    std::vector<std::vector<std::string>> holders;  // every session sent each task
    std::vector<std::uint32_t> unproven_losses;     // times lost by workers on probation
    std::deque<std::size_t> queue;                  // task indices waiting for a worker
    // Lost with other tasks by a worker that died: which of them killed it
    // is unknown, so from then on it goes out alone (see expire()).
    std::vector<char> suspect;
    std::size_t done = 0;
    // Tasks per individual (trials), when every individual's trials sit
    // together in order: task individual x stride + trial. 0 otherwise.
    std::size_t stride = 0;
  };

  void poll_once(std::chrono::milliseconds timeout);
  void handle_message(const std::string& identity, std::string_view header, std::string_view body);
  void on_hello(const std::string& identity, const v1::Hello& hello);
  void on_result(const std::string& identity, Session& session, const v1::Result& result);
  void assign_work();
  void check_liveness();
  void check_deadlines();
  Clock::duration task_deadline() const;
  void expire(const std::string& identity, Session& session, const char* why);
  // Puts a task back in the queue; `charge` counts the lost attempt, and a
  // task out of attempts is scored failed instead.
  void requeue(std::size_t index, const std::string& why, bool charge = true);
  bool send(const std::string& identity, const v1::Envelope& envelope);
  void send_reject(const std::string& identity, const std::string& reason, bool retry = false);
  bool reject_budget();       // at most 200 rejects a second
  bool session_log_budget();  // at most 50 join/leave log lines a second
  void log_peer_problem(const std::string& identity, const std::string& what);
  std::size_t credit(const Session& session) const;
  // Whether losing `index` with this session counts as a failed attempt.
  bool charges(const Session& session, std::size_t index, const char* why);
  bool holds_suspect(const Session& session) const;  // holds a task marked suspect
  // Logs once when an evaluation took over half the liveness window.
  void warn_if_near_liveness(const Session& session, double wall_seconds);
  bool any_proven() const;

  DispatcherOptions options_;
  v1::ScenarioConfig scenario_;
  std::uint64_t scenario_hash_ = 0;
  std::unique_ptr<zmq::context_t> context_;
  std::unique_ptr<zmq::socket_t> socket_;
  std::unique_ptr<ZapHandler> zap_;  // CURVE authentication, started before bind
  std::string endpoint_;
  std::map<std::string, Session> sessions_;
  std::optional<Batch> batch_;
  DispatcherStats stats_;
  Clock::time_point last_problem_log_{};
  std::uint64_t problems_suppressed_ = 0;
  Clock::time_point reject_window_start_{};
  Clock::time_point session_log_window_start_{};
  int session_logs_in_window_ = 0;
  int rejects_in_window_ = 0;
  double mean_turnaround_s_ = 0.0;  // running mean of send-to-result time
  std::uint64_t turnarounds_ = 0;
  bool warned_near_liveness_ = false;
};

}  // namespace sinew::master
