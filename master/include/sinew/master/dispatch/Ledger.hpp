#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "sinew/master/pool/PoolSnapshot.hpp"
#include "sinew/v1/config.pb.h"
#include "sinew/v1/wire.pb.h"

namespace sinew::master {

// The generation of calibration tasks' ids (no run gets that far): their
// individual is the check's index and their trial the session's serial, so
// each session's calibration task has an id of its own.
inline constexpr std::uint32_t kCalibrationGeneration = 0xffffffffu;

// A calibration task and, if known, its bits (docs/reliability.md,
// "Determinism across machines").
struct CalibrationCheck {
  v1::Task task;                        // its id is set per session
  std::optional<v1::Result> reference;  // the known result; if none, the first workers define it
};

// A task's identity among every open batch of a pool: its run, generation,
// individual and trial (the attempt is not part of it).
struct TaskKey {
  std::uint32_t run = 0;
  std::uint32_t generation = 0;
  std::uint32_t individual = 0;
  std::uint32_t trial = 0;
  static TaskKey of(const v1::TaskId& id) {
    return {id.run(), id.generation(), id.individual(), id.trial()};
  }
  bool operator==(const TaskKey&) const = default;
};

struct TaskKeyHash {
  std::size_t operator()(const TaskKey& k) const noexcept;
};

struct LedgerOptions {
  // Evidence against a task (its worker died or hung evaluating it, or every
  // worker failed it) that scores it failed; and, apart, the times its
  // worker may go silent or be cut off while evaluating it.
  std::uint32_t max_attempts = 3;
  std::uint32_t max_silent_losses = 5;
  // Tasks a proven worker holds beyond its slots: enough for queue_s of its
  // evaluations (from the times it reports), at least 1 and at most
  // prefetch; queue_s 0 means always prefetch.
  std::uint32_t prefetch = 1;
  double queue_s = 0.0;
  double verify_fraction = 0.0;
  // How long a worker may stay silent (heartbeat interval x liveness): a
  // task a stranger alone failed waits this long for another worker.
  std::chrono::milliseconds liveness_window{10000};
  // The CPU time a worker's watchdog lets one evaluation use.
  std::chrono::milliseconds evaluation_cpu_limit{600000};
  std::chrono::milliseconds min_task_deadline{30000};
  // A task's deadline before any result has been seen (then ten times the
  // mean turnaround): one wall second per simulated second.
  double first_deadline_s = 1.0;

  static LedgerOptions from(const v1::DispatchConfig& config, double first_deadline_s);
};

// The dispatcher's fault ledger: every decision about tasks and the
// sessions holding them, apart from the transport that carries them. It
// knows no sockets and reads no clock: the transport reports what peers did
// (a session opened, a heartbeat, a result, a session ended) with the time
// it happened, and asks which task goes to which session next.
//
// The rules (docs/reliability.md):
// - Tasks go out lowest priority first, then in submission order; a task
//   put back keeps its place at the front of its priority.
// - A session holds at most slots + prefetch tasks, one while on probation
//   (before its first valid result); of the prefetch, only as many as its
//   evaluations take queue_s to run. Tasks are dealt one per session in
//   turn, so a short queue spreads over every worker.
// - Holders are sessions: only a session that was sent a task may answer
//   it, and an ended session's claims end with it.
// - Only evidence against a task costs it an attempt: its worker's process
//   died while evaluating it (its supervisor saw it: end(kDied), died()), or
//   the worker's CPU watchdog abandoned it (abandoned()), or every worker
//   there failed it. The task charged is the one the session last said it
//   was evaluating (heartbeats name it), else the one task it held; a
//   session lost holding several and naming none charges none and makes
//   each a suspect, which from then on goes out alone. An unproven
//   session's first loss of a task is forgiven. A task out of attempts is
//   scored failed.
// - A session that goes silent, is cut off or says hello again costs its
//   tasks nothing: they go back to the queue. The task it was evaluating (or
//   its one task) counts a silent loss; max_silent_losses of them score it
//   failed, so a task that silences every worker it touches still ends. A
//   death reported within two liveness windows of the silence turns that
//   silent loss into an attempt.
// - A task lost once by an unproven worker waits for a proven one while one
//   is there.
// - An invalid result drops its worker for the rest of the run, uncharged
//   to the task. OUTCOME_INTERNAL_ERROR charges the worker: the task goes to
//   a worker that has not failed it while one is there; a worker that
//   failed a task another evaluated is dropped.
// - A task unanswered past its deadline goes out again at no cost, unless a
//   holder's heartbeats say it is evaluating it: then it stays, and becomes
//   a candidate for a backup. When the queue is empty, such a task, or one
//   whose holder heartbeats twice without evaluating it, is copied to an
//   idle worker (a backup). The first valid result wins.
// - verify_fraction: a chosen share of tasks is evaluated by two sessions
//   (the second a proven one while one may still give its opinion); a
//   disagreement goes to a third; the outvoted worker is dropped and every
//   result it gave in the open batches is evaluated again. With no other
//   worker there, one of the master's own workers is taken at its word; a
//   stranger's result waits a liveness window for a second opinion (the
//   master's own workers may still be starting), then is accepted.
// - Calibration: a session opened after calibrate() gets no task until it
//   has answered every calibration task with the reference's bits; one
//   that answers other bits, an invalid result or an error, or that does
//   not answer within the task deadline, is dropped for the run. It is
//   then on probation as any new session is. A calibration task that
//   loses max_attempts workers (it kills them) is abandoned: passed by all.
//
// Each event costs O(log n) in the tasks and sessions it touches, not in
// the tasks or sessions there are.
class Ledger {
 public:
  using Clock = std::chrono::steady_clock;
  using TimePoint = Clock::time_point;
  using Serial = std::uint64_t;  // a session, unique for the pool's life
  using BatchId = std::uint64_t;

  // Why a session ended. Only kDied (its process died: a supervisor saw
  // it) is evidence against the task it was evaluating; silence, a lost
  // connection or a new hello count a silent loss; a goodbye or a drop
  // blames none of its tasks.
  enum class Ending { kGoodbye, kDropped, kHelloAgain, kSilent, kUnreachable, kDied };
  static const char* to_string(Ending why);

  // What a result did.
  enum class Verdict {
    kAccepted,     // the task's result
    kPending,      // a vote on a verified task: another worker evaluates it too
    kDuplicate,    // the task already had its result, or this session voted
    kStale,        // no open task has this id (a taken batch's, or never issued)
    kNotHolder,    // this session was never sent the task: refused
    kInvalid,      // unusable: the worker is dropped
    kWorkerError,  // OUTCOME_INTERNAL_ERROR: charged to the worker
    kCalibrated,   // a calibration result with the reference's bits
    kRefused,      // a calibration result with other bits: the worker is dropped
  };

  // A worker the ledger dropped for its results (its session has ended): the
  // transport refuses its socket and tells it why.
  struct Drop {
    Serial session = 0;
    std::string why;
    bool calibration = false;  // refused for its calibration result (or for not giving one)
  };

  // A calibration check's reference, defined by a session's result.
  struct NewReference {
    std::size_t check = 0;
    Serial session = 0;
    v1::Result result;
  };

  // Sends `task` (with this attempt number) to a session; false if it could
  // not be sent, and the ledger ends the session as unreachable.
  using Send =
      std::function<bool(Serial session, const v1::Task& task, std::uint32_t attempt, bool backup)>;

  explicit Ledger(LedgerOptions options);

  void set_first_deadline(double seconds) { options_.first_deadline_s = seconds; }

  // Sessions, as the transport sees them come and go.
  void open(Serial session, std::uint32_t slots, std::string worker_id, TimePoint now);
  // A heartbeat, naming the task the worker is evaluating (nullptr: none).
  void heartbeat(Serial session, const v1::TaskId* evaluating);
  void end(Serial session, Ending why, TimePoint now);
  // Evidence that the session's worker process died (`what`: how, as its
  // supervisor saw it): an open session ends as kDied; one that ended in
  // silence within two liveness windows has its silent loss made an
  // attempt. False if the session is unknown or long gone.
  bool died(Serial session, const std::string& what, TimePoint now);
  // The session's worker abandoned `task` (its CPU watchdog fired): the
  // task is charged an attempt; the session then ends (a goodbye).
  void abandoned(Serial session, const v1::TaskId& task, TimePoint now);
  bool has_session(Serial session) const { return sessions_.contains(session); }
  int sessions() const { return static_cast<int>(sessions_.size()); }

  // Queues a batch (ids unique among the open batches, else sinew::Error).
  BatchId submit(std::vector<v1::Task> tasks, std::uint64_t priority);
  // A result a session sent (moved in: the accepted one is kept). Never
  // throws because of what it holds. An error text goes into log lines and
  // failure reasons as it is: the transport makes it printable first.
  Verdict result(Serial session, v1::Result result, TimePoint now);
  // Gives queued tasks (then backups) to sessions with credit left.
  void assign(TimePoint now, const Send& send);
  // Puts back tasks unanswered past their deadline, and accepts a verified
  // task's lone result that has waited a liveness window for a second.
  void check_deadlines(TimePoint now);

  // Complete batches not yet taken, in submission order.
  std::vector<BatchId> complete() const { return {complete_.begin(), complete_.end()}; }
  bool any_complete() const { return !complete_.empty(); }
  // The results of a complete batch, in task order; forgets the batch.
  // Throws sinew::Error for a batch that is not complete.
  std::vector<v1::Result> take(BatchId batch, TimePoint now);
  // Workers dropped since the last call.
  std::vector<Drop> take_drops();
  // The session whose result each task of a complete batch has, [i] for
  // tasks[i] (0: none, as for a task scored failed). Throws sinew::Error for
  // a batch that is not complete.
  std::vector<Serial> answered_by(BatchId batch) const;
  // Sessions outvoted by two others (verify_fraction) since the last call:
  // their results in batches already taken are for the runs to undo.
  std::vector<Serial> take_liars();

  DispatcherStats& stats() { return stats_; }
  const DispatcherStats& stats() const { return stats_; }
  // Slot-seconds sessions have spent holding tasks (at most their slots each).
  double busy_seconds(TimePoint now) const;
  std::size_t queued() const { return queue_.size(); }
  std::size_t held(Serial session) const;
  // A session's slots, valid results so far and tasks held, for a live
  // view (the dashboard's workers table); nothing if it has ended.
  struct SessionInfo {
    std::uint32_t slots = 0;
    std::uint64_t results = 0;
    std::size_t held = 0;
    bool vetting = false;  // being calibrated: no tasks yet
  };
  std::optional<SessionInfo> session_info(Serial session) const;
  // The current deadline for a task's holders.
  Clock::duration task_deadline() const;

  // What makes a result unusable ("" if nothing): no honest worker sends it.
  static std::string invalid_reason(const v1::Result& result);
  // Two results of one task, equal bit for bit in what enters a run's
  // outputs (outcome, fitness, metrics, error): not the id, nor the wall time.
  static bool same_result(const v1::Result& a, const v1::Result& b);

  // --- Calibration (docs/reliability.md, "Determinism across machines") ---
  // Every session opened from now on is sent each check's task in turn
  // before any other, and is admitted (given tasks) once its results equal
  // the references bit for bit. A check without a reference takes the
  // first result of a trusted session (the master's own workers); else,
  // unless `trusted_only`, the first result two sessions agree on, or the
  // result of the only session there is, or the first result once a
  // liveness window has passed without agreement.
  // Sessions that answered meanwhile are then admitted or dropped by it.
  void calibrate(std::vector<CalibrationCheck> checks, bool trusted_only);
  const std::vector<CalibrationCheck>& calibration_checks() const { return checks_; }
  void trust(Serial session);  // one of the master's own workers
  bool calibrating(Serial session) const { return vetting_.contains(session); }
  // Sends each session being calibrated its next calibration task.
  void assign_calibrations(TimePoint now, const Send& send);
  // Drops sessions whose calibration task is past the task deadline, and
  // settles a lone answer that has waited a liveness window.
  void check_calibrations(TimePoint now);
  // Why the run cannot go on, if it cannot ("" if it can): one of the
  // master's own workers gave other bits than the reference (recorded by
  // another build, or the master's workers disagree among themselves), so
  // no worker of this build would ever be admitted.
  const std::string& calibration_impasse() const { return impasse_; }
  // References defined, and sessions admitted, since the last call.
  std::vector<NewReference> take_new_references();
  std::vector<Serial> take_admitted();

 private:
  struct Ref {
    BatchId batch = 0;
    std::uint32_t index = 0;
    auto operator<=>(const Ref&) const = default;
  };
  using QueuePos = std::pair<std::uint64_t, std::int64_t>;  // priority, sequence

  struct Holder {
    Serial session = 0;
    TimePoint sent_at;
    std::uint64_t heartbeats_before = 0;  // the session's heartbeats when it was sent the task
  };
  struct Vote {
    Serial session = 0;
    std::string worker_id;
    v1::Result result;
  };

  // Everything the ledger knows about one task.
  struct TaskState {
    std::uint32_t sends = 0;          // times sent (backups aside): numbers TaskId.attempt
    std::uint32_t charges = 0;        // evidence against it: max_attempts of it score it failed
    std::uint32_t silent_losses = 0;  // workers gone silent evaluating it
    std::string evidence;             // of the last charge, for the failure's reason
    bool overdue = false;             // past its deadline with a worker still evaluating it
    std::vector<Holder> active;       // sessions holding it now
    std::vector<Serial> holders;      // every session sent it
    std::vector<Serial> failed_by;    // sessions that answered it with an error
    TimePoint first_failure{};        // when a worker first failed it
    std::uint32_t unproven_losses = 0;
    bool suspect = false;  // lost with other tasks by a worker that died: goes out alone
    bool verify = false;   // chosen for verification
    std::vector<Vote> votes;
    Serial answered_by = 0;  // the session whose result was accepted
    std::optional<QueuePos> queued;
    std::optional<TimePoint> in_flight;  // the latest send, while held (the deadline index)
  };

  struct Batch {
    std::vector<v1::Task> tasks;
    std::vector<TaskState> state;
    std::vector<std::optional<v1::Result>> results;
    std::uint64_t priority = 0;
    std::size_t done = 0;
    // The tasks each session was sent, to redo an outvoted worker's results.
    std::unordered_map<Serial, std::vector<std::uint32_t>> sent_to;
  };

  struct Session {
    std::uint32_t slots = 1;
    std::string worker_id;
    std::uint64_t results_ok = 0;         // valid results delivered; 0 means on probation
    std::uint64_t heartbeats = 0;         // received
    std::optional<Ref> evaluating;        // the held task its last heartbeat named
    bool evaluating_calibration = false;  // its last heartbeat named its calibration task
    std::set<Ref> outstanding;            // tasks it holds
    std::set<Ref> suspects;     // the suspect ones among them: it gets no more until it answers
    std::size_t busy = 0;       // slots in use: min(outstanding, slots)
    double evaluation_s = 0.0;  // moving average of the evaluation times it reports
    // Calibration: gets no task while vetting.
    bool vetting = false;
    bool trusted = false;
    std::size_t passed = 0;                     // checks passed
    std::optional<TimePoint> calibration_sent;  // its check's task is out
    bool calibration_voted = false;             // answered; waits for the reference
  };
  struct CalibrationVote {
    Serial session = 0;
    v1::Result result;
    TimePoint at;
  };

  Batch* batch_of(Ref ref);
  TaskState* state_of(Ref ref);
  std::string describe(Ref ref);
  std::size_t credit(const Session& s) const;
  static void note_evaluation_time(Session& s, double wall_seconds);
  void refresh(Serial serial, Session& s, TimePoint now);  // busy time, hungry set
  void hold(Serial serial, Session& s, Ref ref, TimePoint now);
  void unhold(Serial serial, Session& s, Ref ref, TimePoint now);
  void release(Ref ref, Serial serial);  // the session no longer holds it
  void reindex(Ref ref);                 // after a change to its holders
  void enqueue(Ref ref, bool front);
  void dequeue(Ref ref);
  // What a loss costs the task put back.
  enum class Cost { kNothing, kAttempt, kSilentLoss };
  void requeue(Ref ref, const std::string& why, Cost cost);
  // Whether a session's loss of a task counts against it (an unproven
  // session's first loss of a task is forgiven).
  bool counts(const Session& s, Ref ref);
  // The task a session lost when it ended holding `held`: the one its last
  // heartbeat named, else its only one.
  std::optional<Ref> lost_task(const Session& s, const std::vector<Ref>& held) const;
  void charge_after_silence(Ref ref, const std::string& what);
  bool ready_proven(Serial serial) const;
  bool someone_else_ready(const std::vector<Serial>& excluded) const;
  bool error_charges(Ref ref, const Session& s, TimePoint now);
  bool may_give(Ref ref, Serial serial, const Session& s, TimePoint now);
  bool voted(Ref ref, Serial serial);
  // The sessions that failed the task or voted on it.
  static std::vector<Serial> opinions_given(const TaskState& t);
  bool proven_for(Ref ref, TimePoint now);
  bool eligible(Ref ref, Serial serial, const Session& s, TimePoint now);
  bool give(Serial serial, Session& s, Ref ref, bool backup, TimePoint now, const Send& send);
  bool take_one(Serial serial, TimePoint now, const Send& send);  // false: out of the turn
  void assign_backups(TimePoint now, const Send& send);
  void accept(Ref ref, Serial serial, Session& s, v1::Result result, TimePoint now);
  void on_worker_error(Ref ref, Serial serial, Session& s, const v1::Result& result, TimePoint now);
  bool settle_vote(Ref ref, Serial serial, const Session& s, v1::Result& result, TimePoint now);
  void punish_liar(Serial serial, const std::string& worker_id, Ref ref, TimePoint now);
  void settle_lone_vote(Ref ref, TimePoint now);
  void drop(Serial serial, const std::string& why, TimePoint now);
  void prune_obituaries(TimePoint now);
  void warn_if_near_cpu_limit(const Session& s, double wall_seconds);
  void finish(Ref ref);  // a task got its result (or was scored failed)
  bool log_budget(TimePoint now);
  void begin_vetting(Serial serial, Session& s);
  void forget_calibration(Serial serial, const Session& s, Ending why);
  Verdict calibration_result(Serial serial, Session& s, v1::Result result, TimePoint now);
  void settle_reference(std::size_t check, v1::Result reference, Serial by, TimePoint now);
  void pass_calibration(Serial serial, Session& s, TimePoint now);
  void refuse(Serial serial, const std::string& why, TimePoint now);

  LedgerOptions options_;
  std::map<BatchId, Batch> batches_;
  std::unordered_map<TaskKey, Ref, TaskKeyHash> keys_;
  std::map<QueuePos, Ref> queue_;
  std::int64_t next_back_ = 0;
  std::int64_t next_front_ = -1;
  std::set<std::pair<TimePoint, Ref>> in_flight_;   // held tasks by their latest send
  std::set<std::pair<TimePoint, Ref>> lone_votes_;  // verified tasks with one vote, nobody to ask
  std::map<Serial, Session> sessions_;
  std::set<Serial> hungry_;   // sessions with credit left
  std::vector<Serial> turn_;  // assign's sessions still taking (kept for its capacity)
  std::size_t proven_ = 0;    // sessions with a valid result behind them
  std::set<BatchId> complete_;
  std::vector<Drop> drops_;
  std::vector<Serial> liars_;  // proven since take_liars()
  // Sessions that ended in silence, for a while: a death reported late
  // turns the silent loss of the task they were evaluating into an attempt.
  struct Obituary {
    TimePoint ended;
    std::optional<Ref> lost;
  };
  std::map<Serial, Obituary> obituaries_;
  BatchId next_batch_ = 1;
  DispatcherStats stats_;
  double mean_turnaround_s_ = 0.0;  // running mean of send-to-result time
  std::uint64_t turnarounds_ = 0;
  bool warned_near_cpu_limit_ = false;
  // Busy slot-seconds: integrated at every change of the slots in use.
  double busy_s_ = 0.0;
  std::size_t busy_slots_ = 0;
  TimePoint busy_since_{};
  TimePoint log_window_{};
  int logs_in_window_ = 0;
  // Calibration.
  std::vector<CalibrationCheck> checks_;
  std::vector<std::vector<CalibrationVote>> check_votes_;  // per check, until its reference
  std::string impasse_;
  std::vector<std::uint32_t> check_losses_;  // workers lost while evaluating each check
  std::vector<bool> abandoned_;              // checks that lost max_attempts workers: passed by all
  bool trusted_only_ = false;
  std::set<Serial> vetting_;  // sessions not yet admitted
  std::vector<NewReference> new_references_;
  std::vector<Serial> admitted_;
};

}  // namespace sinew::master
