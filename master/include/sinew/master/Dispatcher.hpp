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
  std::uint64_t tasks_failed = 0;       // gave up after max_attempts
  std::uint64_t deadlines_missed = 0;   // tasks sent again because the first went unanswered
  std::uint64_t workers_dropped = 0;    // sent invalid results: refused for the rest of the run
  std::uint64_t worker_errors = 0;      // OUTCOME_INTERNAL_ERROR answers (charged to the worker)
  std::uint64_t backups_sent = 0;       // copies of a straggler's task sent to an idle worker
  std::uint64_t results_verified = 0;   // results evaluated again and found equal (verify_fraction)
  std::uint64_t verify_mismatches = 0;  // two workers disagreed: a third decided
  std::uint64_t verify_skipped = 0;     // no second worker was there to verify with
  std::uint64_t results_redone = 0;     // accepted results of an outvoted worker, evaluated again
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
    std::uint64_t serial = 0;  // unique per session: a claim on a task is the session's
    std::string worker_id;
    std::string host;
    std::uint32_t pid = 0;
    std::uint32_t slots = 1;
    bool has_scenario = false;
    std::uint64_t results_ok = 0;       // valid results delivered; 0 means on probation
    std::uint64_t heartbeats = 0;       // received: a worker is silent while it evaluates
    std::set<std::size_t> outstanding;  // task indices in the current batch
    Clock::time_point last_seen;
    Clock::time_point last_sent;
  };

  // A session holding a task now, and when it was sent the task.
  struct Holder {
    std::uint64_t session = 0;
    Clock::time_point sent_at;
    std::uint64_t heartbeats_before = 0;  // the session's heartbeats when it was sent the task
  };

  // A result given for a task chosen for verification, and its worker.
  struct Vote {
    std::uint64_t session = 0;
    std::string worker_id;
    v1::Result result;
  };

  struct Batch {
    std::span<const v1::Task> tasks;
    std::vector<std::optional<v1::Result>> results;
    std::vector<std::uint32_t> attempts;              // attempts started per task
    std::vector<std::vector<Holder>> active;          // sessions holding each task now
    std::vector<std::vector<std::uint64_t>> holders;  // every session sent each task
    // Sessions that answered a task with an error: it goes to another
    // worker while there is one (see on_worker_error()).
    std::vector<std::vector<std::uint64_t>> failed_by;
    std::vector<Clock::time_point> first_failure;  // when a worker first failed each task
    std::vector<std::uint32_t> unproven_losses;    // times lost by workers on probation
    // verify_fraction: tasks chosen to be evaluated by two workers, and the
    // results in hand for each (a third decides a disagreement).
    std::vector<char> verify;
    std::vector<std::vector<Vote>> votes;
    std::vector<std::uint64_t> answered_by;  // the session whose result was accepted
    std::deque<std::size_t> queue;           // task indices waiting for a worker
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
  std::size_t find_task(const v1::TaskId& id) const;  // tasks.size() if not in the batch
  // What makes a result unusable ("" if nothing): no honest worker sends it.
  static std::string invalid_reason(const v1::Result& result);
  // A worker answered `index` with OUTCOME_INTERNAL_ERROR.
  void on_worker_error(const std::string& identity, Session& session, std::size_t index,
                       const v1::Result& result);
  // Ends a session that sent an invalid result and refuses its socket for
  // the rest of the run; the tasks it held go back uncharged.
  void drop_worker(const std::string& identity, Session& session, const std::string& why);
  // Whether `index` may go (back) to session `s` given who failed it, and
  // whether a failure of it by `s` now costs an attempt: only when no
  // worker that has not failed it is there, and `s` is proven or the task
  // has waited a liveness window for another worker.
  bool may_give(std::size_t index, const Session& s) const;
  bool error_charges(std::size_t index, const Session& s) const;
  // Whether a ready session other than those in `excluded` can take work.
  bool someone_else_ready(const std::vector<std::uint64_t>& excluded) const;
  std::map<std::string, Session>::iterator find_serial(std::uint64_t serial);
  void release(std::size_t index, std::uint64_t serial);  // the session no longer holds it
  // Sends task `index` to a session; false (and the session expired) if it cannot.
  bool give(const std::string& identity, Session& s, std::size_t index, bool backup);
  // verify_fraction: records a valid result for a task chosen for
  // verification; true when the task's result is settled (two workers
  // agree, or no other worker is there to ask), with the result to accept.
  bool settle_vote(std::size_t index, const Session& session, v1::Result& result);
  // A worker outvoted on a verified task: dropped, its votes void, and every
  // result it gave in this batch evaluated again.
  void punish_liar(std::uint64_t serial, const std::string& worker_id, std::size_t index);
  bool voted(std::size_t index, std::uint64_t serial) const;
  void assign_work();
  // When the queue is empty, copies of tasks whose worker holds them but
  // is not evaluating them go to idle workers (backup tasks); the first
  // valid result wins.
  void assign_backups();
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
  bool drop_log_budget();     // at most 10 dropped-worker log lines a second
  void log_peer_problem(const std::string& identity, const std::string& what);
  std::size_t credit(const Session& session) const;
  // Whether losing `index` with this session counts as a failed attempt.
  bool charges(const Session& session, std::size_t index, const char* why);
  bool holds_suspect(const Session& session) const;  // holds a task marked suspect
  // Logs once when an evaluation took over half the liveness window.
  void warn_if_near_liveness(const Session& session, double wall_seconds);
  bool any_proven() const;  // a ready worker with a valid result behind it
  // A ready worker with a valid result behind it that may still give task
  // `index` its opinion (it has not voted on it, nor failed it).
  bool proven_for(std::size_t index) const;

  DispatcherOptions options_;
  v1::ScenarioConfig scenario_;
  std::uint64_t scenario_hash_ = 0;
  std::unique_ptr<zmq::context_t> context_;
  std::unique_ptr<zmq::socket_t> socket_;
  std::unique_ptr<ZapHandler> zap_;  // CURVE authentication, started before bind
  std::string endpoint_;
  std::map<std::string, Session> sessions_;
  std::set<std::string> refused_;  // sockets dropped for invalid results
  std::uint64_t next_serial_ = 1;
  std::optional<Batch> batch_;
  DispatcherStats stats_;
  Clock::time_point last_problem_log_{};
  std::uint64_t problems_suppressed_ = 0;
  // A budget of events per second (rejects, log lines) under a flood.
  struct PerSecond {
    Clock::time_point window_start{};
    int used = 0;
    bool allow(int limit);
  };
  PerSecond rejects_;
  PerSecond session_logs_;
  PerSecond drop_logs_;
  double mean_turnaround_s_ = 0.0;  // running mean of send-to-result time
  std::uint64_t turnarounds_ = 0;
  bool warned_near_liveness_ = false;
};

}  // namespace sinew::master
