#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "sinew/master/dispatch/Ledger.hpp"
#include "sinew/master/pool/TaskPool.hpp"
#include "sinew/v1/config.pb.h"

namespace zmq {
class context_t;
class socket_t;
class message_t;
}  // namespace zmq

namespace sinew::master {

class ZapHandler;

struct DispatcherOptions {
  std::string bind = "tcp://127.0.0.1:5555";  // "tcp://127.0.0.1:*" picks a free port
  v1::DispatchConfig config;                  // heartbeats, credit, size limit, attempts
  std::string run_id;
  const std::atomic<bool>* stop = nullptr;  // set by a signal handler; checked every poll
  // CURVE: encrypt, and admit only workers whose public key is allowed. The
  // authentication handler fails closed: any key not in the list is refused.
  bool curve = false;
  std::string curve_secret_key;              // the master's, Z85
  std::set<std::string> curve_allowed_keys;  // workers' public keys, Z85
  // The key the master's own local workers share: never refused, since a
  // drop of one of them must not lock out the others.
  std::string curve_own_key;
};

// The load-balancing broker inside the master (docs/protocol.md), serving
// the open batches of every run of a study at once: a
// ROUTER socket; workers say hello and get welcome or reject; results are
// matched to open tasks by (run, generation, individual, trial), so late and
// duplicate ones are dropped; a silent worker expires after liveness
// heartbeat intervals. Which task goes to which session, and what a result
// or a lost session does to the tasks, is the Ledger's to decide: the
// Dispatcher is its transport (sockets, CURVE, hello/welcome/reject,
// heartbeats, parsing and size limits, each session's scenarios).
//
// Single-threaded: all socket work happens inside wait(), evaluate() and
// serve_for() (and the constructor's bind). Never throws because of what a
// peer sends.
class Dispatcher final : public TaskPool {
 public:
  // Binds at once so a bad address fails before a run starts (throws
  // sinew::Error naming the address). `scenario` is the pool's default
  // scenario: tasks without a scenario_hash are of it.
  Dispatcher(DispatcherOptions options, v1::ScenarioConfig scenario);
  ~Dispatcher() override;

  Dispatcher(const Dispatcher&) = delete;
  Dispatcher& operator=(const Dispatcher&) = delete;

  // TaskPool (evaluate(), one batch at a time, is built on these).
  std::uint64_t add_scenario(const v1::ScenarioConfig& compiled) override;
  BatchId submit(std::vector<v1::Task> tasks, std::uint64_t priority) override;
  std::vector<BatchId> wait(std::chrono::milliseconds timeout) override;
  std::vector<v1::Result> take(BatchId batch) override;
  std::vector<std::uint64_t> sources(BatchId batch) const override;
  std::vector<std::uint64_t> take_liars() override { return ledger_.take_liars(); }
  double busy_seconds() const override;
  int workers() const override;

  // The endpoint actually bound (with the port chosen if '*' was asked).
  const std::string& endpoint() const { return endpoint_; }
  std::uint64_t scenario_hash() const { return scenario_hash_; }
  const DispatcherStats& stats() const { return ledger_.stats(); }
  std::size_t queued() const { return ledger_.queued(); }

  // The workers serving now and the counters, as a live view shows them.
  PoolSnapshot snapshot() const;

  // Processes messages for up to `duration` (to let workers join before
  // the first generation, or in tests); serves open batches meanwhile.
  void serve_for(std::chrono::milliseconds duration);

  // Tells every known worker the run is over.
  void say_goodbye(const std::string& reason);

  // The master's own worker processes (`sinew run`'s local workers) on
  // `host`: a session whose hello names one of them is trusted (its
  // calibration result may define a reference at once; its losses count).
  void own_workers(std::string host, std::set<std::uint32_t> pids);
  // The processes (host, pid) whose sessions expired for silence since the
  // last call (a local one stopped, or blocked without using CPU time).
  std::vector<std::pair<std::string, std::uint32_t>> take_silent();

  // Evidence that the worker process `pid` on `host` died (`what`: how, as
  // its supervisor saw it, e.g. "killed by signal 6"): its session ends and
  // the task it was evaluating is charged an attempt (docs/protocol.md).
  // One that went silent shortly before has its silent loss made an attempt.
  // False if no session, open or recently ended, is of that process.
  bool worker_died(const std::string& host, std::uint32_t pid, const std::string& what);

  // Calibration (docs/reliability.md, "Determinism across machines"):
  // every worker that joins from now on first evaluates `tasks` (their
  // scenarios added to the pool) and is refused for the run if its bits
  // differ from the references. references[i] is tasks[i]'s: with a result
  // if its bits are known (calibration.json), else the first workers define
  // them (the master's own workers alone, if `local_only`) and
  // `on_reference` is called with the record to keep.
  using OnReference = std::function<void(std::size_t check, const v1::CalibrationReference&)>;
  void calibrate(std::vector<v1::Task> tasks, std::vector<v1::CalibrationReference> references,
                 bool local_only, OnReference on_reference);

 private:
  using Clock = std::chrono::steady_clock;

  // A worker's session as the transport sees it; what it holds is the
  // ledger's business.
  struct Session {
    std::uint64_t serial = 0;  // unique per session: the ledger's name for it
    std::string worker_id;
    std::string host;
    std::uint32_t pid = 0;
    Clock::time_point last_seen;
    Clock::time_point last_sent;
    std::set<std::uint64_t> scenarios;  // hashes of the scenarios it was sent
    v1::BuildFingerprint fingerprint;   // from its hello, printable
    std::string curve_key;              // Z85, the key its handshake proved (CURVE only)
  };

  // One round of service: give out tasks, read messages, check liveness
  // and deadlines.
  void serve_once(std::chrono::milliseconds timeout);
  void poll_once(std::chrono::milliseconds timeout);
  // The CURVE key a message's connection proved at its handshake ("" in
  // plaintext): the ZAP handler sets it as the connection's user id.
  std::string curve_user_id(const zmq::message_t& frame) const;
  void handle_message(const std::string& identity, std::string_view header, std::string_view body,
                      std::string curve_key);
  void on_hello(const std::string& identity, const v1::Hello& hello, std::string curve_key);
  void on_result(const std::string& identity, Session& session, v1::Result result);
  // Sends a task the ledger gave a session, with its scenario the first
  // time that session sees it.
  bool send_task(std::uint64_t serial, const v1::Task& task, std::uint32_t attempt);
  // Ends a session in the ledger and forgets it.
  void end_session(const std::string& identity, Ledger::Ending why);
  // The session, open or recently ended in silence, of a worker process;
  // with worker_id or curve_key given, only one of that id or key.
  std::optional<std::uint64_t> session_of_process(const std::string& host, std::uint32_t pid,
                                                  const std::string* worker_id,
                                                  const std::string* curve_key) const;
  void remember_ended(const Session& s, Clock::time_point now);
  // A death reported of a session: the ledger charges it; the transport forgets it.
  void on_death(std::uint64_t serial, const std::string& what);
  // Refuses the sockets of workers the ledger dropped, and tells them why.
  void act_on_drops();
  // Records references the ledger settled and logs the workers it admitted.
  void act_on_calibration();
  void log_refusal(const Session& s, const std::string& why);
  void note_fingerprint(const Session& s);  // at hello
  // What differs between a worker's build and the reference worker's, for a log line.
  std::string build_difference(const v1::BuildFingerprint& fingerprint) const;
  void forget(std::uint64_t serial);  // after the ledger ended a session
  void check_liveness();
  bool send(const std::string& identity, const v1::Envelope& envelope);
  void send_reject(const std::string& identity, const std::string& reason, bool retry = false);
  bool reject_budget();       // at most 200 rejects a second
  bool session_log_budget();  // at most 50 join/leave log lines a second
  bool drop_log_budget();     // at most 10 dropped-worker log lines a second
  void log_peer_problem(const std::string& identity, const std::string& what);

  DispatcherOptions options_;
  std::uint64_t scenario_hash_ = 0;
  std::map<std::uint64_t, v1::ScenarioConfig> scenarios_;  // by hash
  std::unique_ptr<zmq::context_t> context_;
  std::unique_ptr<zmq::socket_t> socket_;
  std::unique_ptr<ZapHandler> zap_;  // CURVE authentication, started before bind
  std::string endpoint_;
  Ledger ledger_;
  std::map<std::string, Session> sessions_;                    // by socket identity
  std::unordered_map<std::uint64_t, std::string> identities_;  // by serial
  std::set<std::string> refused_;  // sockets dropped for invalid results
  // Sessions that ended in silence, for two liveness windows (bounded).
  struct Ended {
    std::uint64_t serial = 0;
    std::string worker_id;
    std::string host;
    std::uint32_t pid = 0;
    std::string curve_key;
    Clock::time_point at;
  };
  std::vector<Ended> recently_ended_;
  std::string own_host_;
  std::set<std::uint32_t> own_pids_;                           // own_workers()
  std::vector<std::pair<std::string, std::uint32_t>> silent_;  // take_silent()
  std::uint64_t next_serial_ = 1;
  Clock::time_point last_liveness_check_{};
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
  std::vector<v1::CalibrationReference> references_;  // per calibration check
  OnReference on_reference_;
  std::optional<v1::BuildFingerprint> first_fingerprint_;  // without calibration
};

}  // namespace sinew::master
