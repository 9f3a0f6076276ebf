// The Dispatcher over real sockets, with scripted workers on threads: the
// transport (hello/welcome/reject, sessions by socket, heartbeats and
// liveness, parsing, scenarios sent once) and the ledger's rules through it.
// Each rule is also tested alone, with a fake clock and without sleeping,
// in LedgerTest.cpp: max attempts (Ledger.ATaskEveryWorkerFails...), the
// worker dying with several tasks (Ledger.TasksLostTogether...), holders
// (Ledger.OnlyASessionSentATaskMayAnswerIt), invalid results and internal
// errors (Ledger.AnInvalidResult..., Ledger.AWorkerError...), backups
// (Ledger.ATaskWhoseHolderHeartbeats...), deadlines and verification.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/dispatch/Dispatcher.hpp"
#include "support/Forged.hpp"

namespace sinew::master {
namespace {

using namespace std::chrono_literals;

v1::ScenarioConfig scenario() {
  return compile_scenario(parse_experiment("", "t").scenario());
}

std::vector<v1::Task> make_tasks(int n, std::uint32_t generation = 0) {
  std::vector<v1::Task> tasks(n);
  for (int i = 0; i < n; ++i) {
    tasks[i].mutable_id()->set_generation(generation);
    tasks[i].mutable_id()->set_individual(static_cast<std::uint32_t>(i));
    tasks[i].set_seed(1000 + i);
    tasks[i].mutable_genome()->add_genes(i);
  }
  return tasks;
}

DispatcherOptions options(int heartbeat_ms = 50, int liveness = 4) {
  DispatcherOptions o;
  o.bind = "tcp://127.0.0.1:*";
  o.config.set_heartbeat_interval_ms(heartbeat_ms);
  o.config.set_liveness(liveness);
  o.config.set_prefetch(1);
  o.config.set_max_attempts(3);
  o.config.set_max_message_bytes(1 << 20);
  o.config.set_min_task_deadline_ms(300);
  return o;
}

// What a worker's DEALER sends: the protocol header, then the envelope.
void send(zmq::socket_t& s, const v1::Envelope& env) {
  const std::string body = encode_envelope(env);
  std::array<zmq::const_buffer, 2> frames = {
      zmq::buffer(kProtocolHeader.data(), kProtocolHeader.size()), zmq::buffer(body)};
  (void)zmq::send_multipart(s, frames);
}

// A heartbeat when the last is over 20 ms old (the tests' windows are 200 ms and up).
void beat_every_20ms(zmq::socket_t& s, std::chrono::steady_clock::time_point& last) {
  if (std::chrono::steady_clock::now() - last > 20ms) {
    v1::Envelope beat;
    beat.mutable_heartbeat();
    send(s, beat);
    last = std::chrono::steady_clock::now();
  }
}

// A fresh DEALER socket (a new session) that has said hello with one slot.
void say_hello(zmq::socket_t& s, const std::string& id, std::uint32_t version = kProtocolVersion) {
  v1::Envelope hello;
  hello.mutable_hello()->set_protocol_version(version);
  hello.mutable_hello()->set_worker_id(id);
  hello.mutable_hello()->set_slots(1);
  send(s, hello);
}

zmq::socket_t join(zmq::context_t& ctx, const std::string& endpoint, const std::string& id,
                   std::uint32_t version = kProtocolVersion) {
  zmq::socket_t s(ctx, zmq::socket_type::dealer);
  s.set(zmq::sockopt::linger, 0);
  s.connect(endpoint);
  say_hello(s, id, version);
  return s;
}

// A scripted worker on a thread: says hello, then answers each task with
// what `answer` returns (nullopt: stay silent, as a frozen worker would).
class FakeWorker {
 public:
  using Answer = std::function<std::optional<v1::Result>(const v1::Task&)>;

  // Extra results to send each loop, given the individuals this worker was sent.
  using Forge = std::function<std::vector<v1::Result>(const std::set<std::uint32_t>&)>;

  FakeWorker(const std::string& endpoint, Answer answer, std::uint32_t version = kProtocolVersion,
             bool heartbeats = true, Forge forge = {})
      : thread_([=, this] { run(endpoint, answer, version, heartbeats, forge); }) {}
  ~FakeWorker() {
    stop_ = true;
    thread_.join();
  }

  int tasks_seen() const { return tasks_seen_; }
  int max_in_flight() const { return max_in_flight_; }
  bool saw_scenario_once() const { return scenarios_ == 1; }
  // How many times each scenario (by hash) came with a task, and whether
  // every one matched the hash its task named.
  std::map<std::uint64_t, int> scenario_sends() const {
    std::lock_guard lock(mu_);
    return scenario_sends_;
  }
  bool scenarios_match() const { return scenarios_match_; }
  std::set<std::uint32_t> runs_seen() const {
    std::lock_guard lock(mu_);
    return runs_;
  }
  std::set<std::uint32_t> given() const {
    std::lock_guard lock(mu_);
    return given_;
  }
  std::optional<v1::Reject> reject() const {
    std::lock_guard lock(mu_);
    return reject_;
  }

 private:
  void run(const std::string& endpoint, const Answer& answer, std::uint32_t version,
           bool heartbeats, const Forge& forge) {
    zmq::context_t ctx(1);
    zmq::socket_t s = join(ctx, endpoint, "fake", version);
    auto last_beat = std::chrono::steady_clock::now();
    std::deque<v1::Task> inbox;
    std::set<std::uint32_t> mine;
    while (!stop_) {
      std::vector<zmq::message_t> frames;
      while (zmq::recv_multipart(s, std::back_inserter(frames), zmq::recv_flags::dontwait)) {
        v1::Envelope env;
        if (decode_envelope(frames[0].to_string_view(), frames[1].to_string_view(), 1 << 22, env) ==
            DecodeStatus::kOk) {
          if (env.has_task()) {
            inbox.push_back(env.task());
            mine.insert(env.task().id().individual());
            std::lock_guard lock(mu_);
            given_ = mine;
            scenarios_ += env.task().has_scenario();
            if (env.task().has_scenario()) {
              ++scenario_sends_[env.task().scenario_hash()];
              if (sinew::scenario_hash(env.task().scenario()) != env.task().scenario_hash())
                scenarios_match_ = false;
            }
            runs_.insert(env.task().id().run());
            ++tasks_seen_;
            max_in_flight_ = std::max(max_in_flight_.load(), static_cast<int>(inbox.size()));
          } else if (env.has_reject()) {
            if (env.reject().retry()) {
              // Its session expired (a starved thread on a loaded machine
              // misses its heartbeats): a real worker says hello again.
              say_hello(s, "fake", version);
            }
            std::lock_guard lock(mu_);
            if (!reject_)
              reject_ = env.reject();  // a real worker stops at the first for good
          }
        }
        frames.clear();
      }
      if (!inbox.empty()) {
        const v1::Task task = inbox.front();
        inbox.pop_front();
        if (auto result = answer(task)) {
          v1::Envelope env;
          *env.mutable_result() = *result;
          send(s, env);
        }
      }
      if (forge) {
        for (const auto& r : forge(mine)) {
          v1::Envelope env;
          *env.mutable_result() = r;
          send(s, env);
        }
      }
      if (heartbeats) {
        beat_every_20ms(s, last_beat);
      }
      std::this_thread::sleep_for(2ms);
    }
  }

  std::atomic<bool> stop_{false};
  std::atomic<int> tasks_seen_{0};
  std::atomic<int> max_in_flight_{0};
  std::atomic<int> scenarios_{0};
  mutable std::mutex mu_;
  std::optional<v1::Reject> reject_;
  std::set<std::uint32_t> given_;
  std::map<std::uint64_t, int> scenario_sends_;
  std::atomic<bool> scenarios_match_{true};
  std::set<std::uint32_t> runs_;
  std::thread thread_;
};

v1::Result ok(const v1::Task& t, double fitness) {
  v1::Result r;
  *r.mutable_id() = t.id();
  r.set_outcome(v1::OUTCOME_OK);
  r.set_fitness(fitness);
  auto* m = r.add_metrics();  // an evaluation always reports its metrics
  m->set_name("distance");
  m->set_value(fitness);
  return r;
}

FakeWorker::Answer echo(std::chrono::milliseconds delay = 0ms) {
  return [delay](const v1::Task& t) -> std::optional<v1::Result> {
    std::this_thread::sleep_for(delay);
    return ok(t, t.genome().genes(0) * 2);
  };
}

TEST(Dispatcher, ResultsComeBackInTaskOrderFromUnevenWorkers) {
  Dispatcher d(options(), scenario());
  FakeWorker fast(d.endpoint(), echo());
  FakeWorker slow(d.endpoint(), echo(5ms));
  const auto tasks = make_tasks(40);
  const auto results = d.evaluate(tasks);
  ASSERT_EQ(results.size(), 40u);
  for (int i = 0; i < 40; ++i) {
    EXPECT_EQ(results[i].id().individual(), static_cast<std::uint32_t>(i));
    EXPECT_EQ(results[i].fitness(), 2.0 * i);
  }
  EXPECT_EQ(fast.tasks_seen() + slow.tasks_seen(), 40);
  EXPECT_GT(fast.tasks_seen(), slow.tasks_seen());  // pulled, not pushed round-robin
  EXPECT_EQ(d.stats().results_accepted, 40u);
}

TEST(Dispatcher, CreditBoundsTasksInFlightAndScenarioIsSentOnce) {
  Dispatcher d(options(), scenario());
  FakeWorker w(d.endpoint(), echo(3ms));
  const auto tasks = make_tasks(20);
  d.evaluate(tasks);
  EXPECT_LE(w.max_in_flight(), 2);  // 1 slot + prefetch 1
  EXPECT_TRUE(w.saw_scenario_once());
}

TEST(Dispatcher, SilentWorkersTasksGoToAnotherWorker) {
  Dispatcher d(options(50, 10), scenario());
  // Takes tasks, never answers, sends no heartbeats: dead 500 ms after its
  // hello, time enough (even for a slow sanitizer build on a loaded machine)
  // for the batch to start and hand it work first.
  FakeWorker frozen(
      d.endpoint(), [](const v1::Task&) { return std::nullopt; }, kProtocolVersion, false);
  for (int i = 0; i < 500 && d.workers() == 0; ++i) {
    d.serve_for(5ms);  // until the frozen one has joined
  }
  ASSERT_EQ(d.workers(), 1);
  FakeWorker good(d.endpoint(), echo(1ms));
  const auto tasks = make_tasks(10);
  const auto results = d.evaluate(tasks);
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(results[i].fitness(), 2.0 * i);
  EXPECT_GE(d.stats().workers_expired, 1u);
  EXPECT_GE(d.stats().tasks_requeued, 1u);
  EXPECT_GE(frozen.tasks_seen(), 1);
}

TEST(Dispatcher, WrongProtocolVersionIsRejectedForGood) {
  Dispatcher d(options(), scenario());
  FakeWorker old(d.endpoint(), echo(), 99);
  for (int i = 0; i < 500 && !old.reject(); ++i) {
    d.serve_for(10ms);  // until the reject has reached it (at most 5 s)
  }
  const auto reject = old.reject();
  ASSERT_TRUE(reject.has_value());
  EXPECT_FALSE(reject->retry());
  EXPECT_NE(reject->reason().find("version 99"), std::string::npos) << reject->reason();
  EXPECT_EQ(d.workers(), 0);
}

TEST(Dispatcher, BadResultsAreDroppedAndTheRunGoesOn) {
  Dispatcher d(options(), scenario());
  int calls = 0;
  FakeWorker liar(d.endpoint(), [&calls](const v1::Task& t) -> std::optional<v1::Result> {
    ++calls;
    v1::Result r = ok(t, std::nan(""));  // non-finite fitness
    if (calls % 3 == 1) {
      r = ok(t, 1e9);  // a plausible fitness, but no metrics: no evaluation made it
      r.clear_metrics();
    }
    if (calls % 2 == 0)
      r.mutable_id()->set_generation(77);  // a task never issued
    return r;
  });
  d.serve_for(100ms);
  FakeWorker good(d.endpoint(), echo(1ms));
  const auto tasks = make_tasks(12);
  const auto results = d.evaluate(tasks);
  for (int i = 0; i < 12; ++i) {
    // Either the good worker's answer, or failed after 3 bad attempts; never the lie.
    EXPECT_TRUE(std::isfinite(results[i].fitness()));
    if (results[i].outcome() == v1::OUTCOME_OK) {
      EXPECT_EQ(results[i].fitness(), 2.0 * i);
    }
  }
  EXPECT_GE(d.stats().results_invalid + d.stats().results_duplicate, 1u);
}

TEST(Dispatcher, TaskThatAlwaysFailsIsScoredFailedAfterMaxAttempts) {
  Dispatcher d(options(), scenario());
  FakeWorker w(d.endpoint(), [](const v1::Task& t) -> std::optional<v1::Result> {
    if (t.id().individual() == 2) {
      v1::Result r = ok(t, 0);
      r.set_outcome(v1::OUTCOME_INTERNAL_ERROR);
      r.set_error("crashed");
      return r;
    }
    return ok(t, 1.0);
  });
  const auto tasks = make_tasks(5);
  const auto results = d.evaluate(tasks);
  EXPECT_EQ(results[2].outcome(), v1::OUTCOME_FAILED);
  EXPECT_EQ(results[2].fitness(), 0.0);
  EXPECT_NE(results[2].error().find("3 attempts"), std::string::npos) << results[2].error();
  EXPECT_NE(results[2].error().find("last: worker error: crashed"), std::string::npos)
      << results[2].error();  // the worker's own reason, for failures.csv
  EXPECT_EQ(results[3].outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(d.stats().tasks_failed, 1u);
}

// A worker process that dies the moment it is handed `poison`, before the
// results it has not yet sent leave, and is started again (a new socket, a
// new session), as `sinew run` restarts its local workers. It answers only
// once it holds as many tasks as its credit allows (or none came for a
// while), so the poison always arrives with an older task in hand.
class DyingWorkers {
 public:
  DyingWorkers(const std::string& endpoint, std::uint32_t poison)
      : thread_([=, this] { run(endpoint, poison); }) {}
  ~DyingWorkers() {
    stop_ = true;
    thread_.join();
  }
  int deaths() const { return deaths_; }
  int deaths_holding_more() const { return deaths_holding_more_; }

 private:
  void run(const std::string& endpoint, std::uint32_t poison) {
    zmq::context_t ctx(1);
    while (!stop_) {
      zmq::socket_t s = join(ctx, endpoint, "dying");
      std::deque<v1::Task> inbox;
      std::size_t credit = 1;  // 1 on probation, 1 slot + prefetch 1 after
      auto last_task = std::chrono::steady_clock::now();
      bool dead = false;
      bool restart = false;
      auto last_beat = std::chrono::steady_clock::now();
      while (!stop_ && !dead && !restart) {
        std::vector<zmq::message_t> frames;
        while (zmq::recv_multipart(s, std::back_inserter(frames), zmq::recv_flags::dontwait)) {
          v1::Envelope env;
          if (decode_envelope(frames[0].to_string_view(), frames[1].to_string_view(), 1 << 22,
                              env) == DecodeStatus::kOk) {
            if (env.has_task()) {
              inbox.push_back(env.task());
              last_task = std::chrono::steady_clock::now();
            }
            restart = restart || env.has_reject();  // its session expired: start afresh
          }
          frames.clear();
        }
        for (const auto& t : inbox) {
          if (t.id().individual() == poison) {
            ++deaths_;
            deaths_holding_more_ += inbox.size() > 1;
            dead = true;  // the socket closes unsent, like a process that aborted
          }
        }
        const bool idle = std::chrono::steady_clock::now() - last_task > 30ms;
        if (!dead && !inbox.empty() && (inbox.size() >= credit || idle)) {
          v1::Envelope env;
          *env.mutable_result() = ok(inbox.front(), 1.0);
          inbox.pop_front();
          send(s, env);
          credit = 2;
        }
        beat_every_20ms(s, last_beat);
        std::this_thread::sleep_for(2ms);
      }
    }
  }

  std::atomic<bool> stop_{false};
  std::atomic<int> deaths_{0};
  std::atomic<int> deaths_holding_more_{0};
  std::thread thread_;
};

TEST(Dispatcher, AWorkerDyingWithSeveralTasksChargesOnlyTheOneThatKillsIt) {
  // A death shows at once (the master's next send fails); the long liveness
  // window keeps a starved test thread from being taken for a dead worker.
  // Nobody reports these deaths, so each is a silent loss, not an attempt.
  DispatcherOptions o = options(50, 20);
  o.config.set_max_silent_losses(1);  // one loss fails a task: any misplaced blame shows
  Dispatcher d(o, scenario());
  DyingWorkers workers(d.endpoint(), 5);
  const auto tasks = make_tasks(10);
  const auto results = d.evaluate(tasks);
  for (std::uint32_t i = 0; i < 10; ++i) {
    if (i == 5) {
      EXPECT_EQ(results[i].outcome(), v1::OUTCOME_FAILED);
      EXPECT_NE(results[i].error().find("gave up after 1 workers went silent"), std::string::npos)
          << results[i].error();
    } else {
      EXPECT_EQ(results[i].outcome(), v1::OUTCOME_OK) << "individual " << i << " was blamed";
    }
  }
  EXPECT_EQ(d.stats().tasks_failed, 1u);
  // The scenario this guards: the poison came while an older task was held.
  EXPECT_GE(workers.deaths_holding_more(), 1);
}

// The default logger's lines while it lives.
class CapturedLog {
 public:
  CapturedLog() : sink_(std::make_shared<spdlog::sinks::ostream_sink_mt>(out_)) {
    spdlog::default_logger()->sinks().push_back(sink_);
  }
  ~CapturedLog() {
    auto& sinks = spdlog::default_logger()->sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
  }
  std::string text() const { return out_.str(); }

 private:
  std::ostringstream out_;
  std::shared_ptr<spdlog::sinks::ostream_sink_mt> sink_;
};

FakeWorker::Answer taking(double wall_seconds) {
  return [wall_seconds](const v1::Task& t) -> std::optional<v1::Result> {
    v1::Result r = ok(t, 1.0);
    r.set_wall_seconds(wall_seconds);
    return r;
  };
}

TEST(Dispatcher, EvaluationsNearTheCpuLimitAreWarnedOfOnce) {
  DispatcherOptions o = options(50, 4);
  o.config.set_evaluation_cpu_limit_ms(200);
  Dispatcher d(o, scenario());
  const auto tasks = make_tasks(6);
  {
    CapturedLog log;
    FakeWorker quick(d.endpoint(), taking(0.09));
    d.evaluate(tasks);
    EXPECT_EQ(log.text().find("over half of"), std::string::npos) << log.text();
  }
  CapturedLog log;
  FakeWorker slow(d.endpoint(), taking(0.15));
  d.evaluate(tasks);
  d.evaluate(tasks);
  const std::string text = log.text();
  EXPECT_NE(text.find("an evaluation took 0.15 s on worker fake, over half of the 0.20 s of "
                      "CPU time an evaluation may use before its worker ends it as hung "
                      "(dispatch.evaluation_cpu_limit_ms)"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("over half of"), text.rfind("over half of")) << "warned more than once";
}

TEST(Dispatcher, GarbageFromAStrangerDoesNotStopService) {
  Dispatcher d(options(), scenario());
  zmq::context_t ctx(1);
  zmq::socket_t stranger(ctx, zmq::socket_type::dealer);
  stranger.set(zmq::sockopt::linger, 0);
  stranger.connect(d.endpoint());
  for (int i = 0; i < 50; ++i) {
    std::string junk(static_cast<std::size_t>(i * 7 + 1), static_cast<char>(i));
    stranger.send(zmq::buffer(junk), zmq::send_flags::none);  // one frame: wrong shape
    std::array<zmq::const_buffer, 2> two = {
        zmq::buffer(kProtocolHeader.data(), kProtocolHeader.size()), zmq::buffer(junk)};
    (void)zmq::send_multipart(stranger, two);  // right shape, garbage body
  }
  FakeWorker good(d.endpoint(), echo());
  const auto tasks = make_tasks(8);
  const auto results = d.evaluate(tasks);
  for (int i = 0; i < 8; ++i)
    EXPECT_EQ(results[i].fitness(), 2.0 * i);
  EXPECT_GE(d.stats().messages_malformed, 50u);
}

TEST(Dispatcher, ResultsForTasksNotSentToThatWorkerAreRefused) {
  Dispatcher d(options(), scenario());
  const auto tasks = make_tasks(8);
  // A worker that answers its own tasks truly, and also claims every other
  // task with a forged fitness.
  FakeWorker spoofer(d.endpoint(), echo(10ms), kProtocolVersion, true,
                     [&tasks](const std::set<std::uint32_t>& mine) {
                       std::vector<v1::Result> forged;
                       for (const auto& t : tasks) {
                         if (!mine.contains(t.id().individual()))
                           forged.push_back(ok(t, 999.0));
                       }
                       return forged;
                     });
  FakeWorker good(d.endpoint(), echo(10ms));
  d.serve_for(50ms);
  const auto results = d.evaluate(tasks);
  // The spoofer learns of a task when it reads it: a task sent just before
  // the batch ended may still sit in its socket. Let it read them, so
  // given() is every task the dispatcher sent it.
  std::this_thread::sleep_for(200ms);
  // A forgery is only ever accepted from a worker that was sent the task
  // (it raced its own true answer); a task sent to the other worker never.
  const auto given = spoofer.given();
  int true_results = 0;
  for (std::uint32_t i = 0; i < 8; ++i) {
    if (results[i].fitness() == 999.0) {
      EXPECT_TRUE(given.contains(i)) << "forged result accepted for individual " << i;
    } else {
      EXPECT_EQ(results[i].fitness(), 2.0 * i);
      ++true_results;
    }
  }
  EXPECT_GE(true_results, 1);
  EXPECT_GE(d.stats().results_invalid, 1u);
}

v1::Result lie(const v1::Task& t, int kind) {
  return test::forged(t, kind);
}

TEST(Dispatcher, InvalidResultsChargeTheWorkerNotTheTask) {
  for (int kind = 0; kind < 5; ++kind) {
    SCOPED_TRACE("lie " + std::to_string(kind));
    DispatcherOptions o = options(50, 20);
    o.config.set_max_attempts(1);  // one charge to a task fails it: any misplaced blame shows
    Dispatcher d(o, scenario());
    FakeWorker liar(d.endpoint(), [kind](const v1::Task& t) { return lie(t, kind); });
    for (int i = 0; i < 500 && d.workers() == 0; ++i) {
      d.serve_for(5ms);  // the liar joins first, so it is sent work
    }
    FakeWorker a(d.endpoint(), echo(2ms));
    FakeWorker b(d.endpoint(), echo(2ms));
    const auto tasks = make_tasks(20);
    const auto results = d.evaluate(tasks);
    for (int i = 0; i < 20; ++i) {
      EXPECT_EQ(results[i].outcome(), v1::OUTCOME_OK) << "individual " << i << " was charged";
      EXPECT_EQ(results[i].fitness(), 2.0 * i);
    }
    EXPECT_EQ(d.stats().tasks_failed, 0u);
    EXPECT_GE(liar.tasks_seen(), 1);
    // Dropped once its lie is known (an invalid result: at once; an error:
    // once another worker evaluated that task), never sent a task twice.
    if (kind < 4) {
      EXPECT_EQ(liar.tasks_seen(), 1);
    }
    EXPECT_EQ(static_cast<std::size_t>(liar.tasks_seen()), liar.given().size());
    for (int i = 0; i < 100 && !liar.reject(); ++i) {
      d.serve_for(10ms);
    }
    ASSERT_TRUE(liar.reject().has_value());
    EXPECT_FALSE(liar.reject()->retry());
    EXPECT_NE(liar.reject()->reason().find("dropped for the rest of this run"), std::string::npos)
        << liar.reject()->reason();
    EXPECT_EQ(d.stats().workers_dropped, 1u);
  }
}

// A scripted peer on its own socket, driven step by step by the test while
// a batch runs on another thread.
class Peer {
 public:
  Peer(zmq::context_t& ctx, const std::string& endpoint, const std::string& id)
      : socket_(join(ctx, endpoint, id)) {}
  void hello(const std::string& id) { say_hello(socket_, id); }
  void goodbye() {
    v1::Envelope env;
    env.mutable_goodbye()->set_reason("leaving");
    send(socket_, env);
  }
  void answer(const v1::Result& r) {
    v1::Envelope env;
    *env.mutable_result() = r;
    send(socket_, env);
  }
  // The next message from the master other than a heartbeat (heartbeating
  // meanwhile), or nullopt after `timeout`.
  std::optional<v1::Envelope> next(std::chrono::milliseconds timeout = 5000ms) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      std::vector<zmq::message_t> frames;
      if (zmq::recv_multipart(socket_, std::back_inserter(frames), zmq::recv_flags::dontwait)) {
        v1::Envelope env;
        if (decode_envelope(frames[0].to_string_view(), frames[1].to_string_view(), 1 << 22, env) ==
                DecodeStatus::kOk &&
            !env.has_heartbeat()) {
          return env;
        }
        continue;
      }
      beat_every_20ms(socket_, last_beat_);
      std::this_thread::sleep_for(1ms);
    }
    return std::nullopt;
  }
  std::optional<v1::Task> next_task(std::chrono::milliseconds timeout = 5000ms) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      auto env = next(std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now()));
      if (env && env->has_task())
        return env->task();
    }
    return std::nullopt;
  }

 private:
  zmq::socket_t socket_;
  std::chrono::steady_clock::time_point last_beat_ = std::chrono::steady_clock::now();
};

TEST(Dispatcher, AWorkerDroppedForItsResultsIsRefusedOnItsSocket) {
  Dispatcher d(options(50, 20), scenario());
  zmq::context_t ctx(1);
  Peer liar(ctx, d.endpoint(), "liar");
  for (int i = 0; i < 500 && d.workers() == 0; ++i) {
    d.serve_for(5ms);
  }
  const auto tasks = make_tasks(6);
  std::vector<v1::Result> results;
  std::thread batch([&] {
    FakeWorker good(d.endpoint(), echo(5ms));
    results = d.evaluate(tasks);
  });
  const auto task = liar.next_task();
  ASSERT_TRUE(task.has_value());
  liar.answer(lie(*task, 0));
  auto reply = liar.next();
  ASSERT_TRUE(reply && reply->has_reject());
  EXPECT_FALSE(reply->reject().retry());
  liar.hello("liar");  // the same socket, as a new worker
  reply = liar.next();
  ASSERT_TRUE(reply.has_value());
  EXPECT_TRUE(reply->has_reject()) << "welcomed again";
  EXPECT_NE(reply->reject().reason().find("refused for the rest of this run"), std::string::npos)
      << reply->reject().reason();
  batch.join();
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(results[i].fitness(), 2.0 * i);
}

TEST(Dispatcher, ATaskAWorkerFailedGoesToAnotherAndEveryWorkerFailingItEndsIt) {
  // Individual 2 makes every worker fail (an error in the genome's
  // evaluation): it is scored failed, and no worker is blamed for it.
  {
    Dispatcher d(options(50, 20), scenario());
    auto fails_two = [](const v1::Task& t) -> std::optional<v1::Result> {
      return t.id().individual() == 2 ? lie(t, 4) : ok(t, 1.0);
    };
    FakeWorker a(d.endpoint(), fails_two);
    FakeWorker b(d.endpoint(), fails_two);
    const auto results = d.evaluate(make_tasks(6));
    EXPECT_EQ(results[2].outcome(), v1::OUTCOME_FAILED);
    EXPECT_NE(results[2].error().find("last: worker error: lying"), std::string::npos)
        << results[2].error();
    EXPECT_EQ(results[3].outcome(), v1::OUTCOME_OK);
    EXPECT_EQ(d.stats().workers_dropped, 0u);
    EXPECT_EQ(d.workers(), 2);
  }
  // Only one worker fails it: it goes to the other, never back to the first.
  Dispatcher d(options(50, 20), scenario());
  std::atomic<int> twos{0};
  FakeWorker bad(d.endpoint(), [&twos](const v1::Task& t) -> std::optional<v1::Result> {
    if (t.id().individual() != 2)
      return ok(t, t.genome().genes(0) * 2);
    ++twos;
    return lie(t, 4);
  });
  for (int i = 0; i < 500 && d.workers() == 0; ++i) {
    d.serve_for(5ms);
  }
  FakeWorker good(d.endpoint(), echo(20ms));
  // Both there before the batch: alone, the first worker would rightly be
  // sent the task again (every worker there has failed it).
  for (int i = 0; i < 500 && d.workers() < 2; ++i) {
    d.serve_for(5ms);
  }
  const auto results = d.evaluate(make_tasks(6));
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(results[i].fitness(), 2.0 * i);
  EXPECT_LE(twos.load(), 1);
  EXPECT_EQ(d.stats().tasks_failed, 0u);
}

// One try of the forgery below. `conclusive` is false when the forger's new
// session was itself sent the stolen task: if that happened before its
// forgery arrived, it answers as that task's holder, which no master can
// tell from an honest answer (verification is for that).
struct ForgeryTry {
  bool conclusive = false;
  double fitness = 0.0;  // what the batch recorded for the stolen task
  double expected = 0.0;
  std::uint64_t invalid = 0;
};

ForgeryTry try_forgery() {
  Dispatcher d(options(50, 20), scenario());
  zmq::context_t ctx(1);
  Peer forger(ctx, d.endpoint(), "forger");
  for (int i = 0; i < 500 && d.workers() == 0; ++i) {
    d.serve_for(5ms);
  }
  const auto tasks = make_tasks(6);
  std::vector<v1::Result> results;
  std::atomic<int> answered{0};
  std::thread batch([&] {
    FakeWorker good(d.endpoint(), [&answered, honest = echo(30ms)](const v1::Task& t) {
      auto r = honest(t);
      ++answered;
      return r;
    });
    results = d.evaluate(tasks);
  });
  ForgeryTry out;
  const auto task = forger.next_task();
  if (!task) {
    batch.join();
    return out;
  }
  // Once the honest worker has answered, the forger takes a task, leaves,
  // comes back on the same socket and answers its old session's task with
  // a forged fitness. It answers nothing else.
  for (int i = 0; i < 1000 && answered.load() == 0; ++i)
    std::this_thread::sleep_for(10ms);
  forger.goodbye();
  forger.hello("forger");
  forger.answer(ok(*task, 1e6));
  const std::uint32_t stolen = task->id().individual();
  bool resent = false;
  while (auto env = forger.next(300ms)) {
    resent = resent || (env->has_task() && env->task().id().individual() == stolen);
  }
  batch.join();
  out.conclusive = !resent;
  out.fitness = results[stolen].fitness();
  out.expected = 2.0 * stolen;
  out.invalid = d.stats().results_invalid;
  return out;
}

TEST(Dispatcher, ASessionThatEndedHoldsNoClaimOnItsTasks) {
  int refused = 0;
  for (int attempt = 0; attempt < 6 && refused < 2; ++attempt) {
    const ForgeryTry t = try_forgery();
    if (t.fitness == t.expected) {
      ++refused;
      EXPECT_GE(t.invalid, 1u) << "the forgery was not counted";
    } else {
      // Accepted only as the answer of a session that held the task.
      EXPECT_FALSE(t.conclusive) << "forged result accepted from an ended session";
    }
  }
  EXPECT_GE(refused, 1) << "the forger's new session was sent its old task every time";
}

TEST(Dispatcher, ASilentButHeartbeatingWorkerDoesNotDelayTheBatch) {
  DispatcherOptions o = options(50, 20);
  o.config.set_min_task_deadline_ms(30000);  // without backups, the batch waits this long
  Dispatcher d(o, scenario());
  FakeWorker hoarder(d.endpoint(), [](const v1::Task&) { return std::nullopt; });
  for (int i = 0; i < 500 && d.workers() == 0; ++i) {
    d.serve_for(5ms);
  }
  FakeWorker good(d.endpoint(), echo(2ms));
  const auto start = std::chrono::steady_clock::now();
  const auto tasks = make_tasks(10);
  const auto results = d.evaluate(tasks);
  const auto took = std::chrono::steady_clock::now() - start;
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(results[i].fitness(), 2.0 * i);
  EXPECT_GE(hoarder.tasks_seen(), 1);
  EXPECT_GE(d.stats().backups_sent, 1u);
  EXPECT_LT(took, 10s) << "the batch waited for the silent worker's deadline";
  EXPECT_EQ(d.stats().deadlines_missed, 0u);
}

// A worker process as the master sees it, driven step by step from the
// test's thread (the dispatcher serves between the steps): its host, pid
// and id, and optionally the process it replaces.
struct Process {
  zmq::socket_t socket;

  Process(zmq::context_t& ctx, const std::string& endpoint, const std::string& id,
          std::uint32_t pid, std::optional<std::uint32_t> replaces = std::nullopt,
          const std::string& ended = "killed by signal 6")
      : socket(ctx, zmq::socket_type::dealer) {
    socket.set(zmq::sockopt::linger, 0);
    socket.connect(endpoint);
    v1::Envelope hello;
    auto* h = hello.mutable_hello();
    h->set_protocol_version(kProtocolVersion);
    h->set_worker_id(id);
    h->set_host("box");
    h->set_pid(pid);
    h->set_slots(1);
    if (replaces) {
      h->mutable_predecessor()->set_pid(*replaces);
      h->mutable_predecessor()->set_ended(ended);
    }
    send(socket, hello);
  }
  // The next task sent to it, serving the dispatcher meanwhile (at most 3 s).
  std::optional<v1::Task> next_task(Dispatcher& d) {
    for (int i = 0; i < 300; ++i) {
      d.serve_for(10ms);
      std::vector<zmq::message_t> frames;
      while (zmq::recv_multipart(socket, std::back_inserter(frames), zmq::recv_flags::dontwait)) {
        v1::Envelope env;
        if (decode_envelope(frames[0].to_string_view(), frames[1].to_string_view(), 1 << 22, env) ==
                DecodeStatus::kOk &&
            env.has_task())
          return env.task();
        frames.clear();
      }
    }
    return std::nullopt;
  }
  void beat(const v1::TaskId* evaluating) {
    v1::Envelope env;
    if (evaluating != nullptr)
      *env.mutable_heartbeat()->mutable_evaluating() = *evaluating;
    else
      env.mutable_heartbeat();
    send(socket, env);
  }
  void answer(const v1::Task& task, double fitness) {
    v1::Envelope env;
    *env.mutable_result() = ok(task, fitness);
    send(socket, env);
  }
};

// Serves until the batch is complete (at most 5 s) and takes it.
std::vector<v1::Result> finish(Dispatcher& d, TaskPool::BatchId batch);

// Makes the process a proven worker (an unproven one's first loss of a task
// is forgiven) by having it answer a task of a batch of its own; with a
// result seen, the task deadline is min_task_deadline_ms.
void prove(Dispatcher& d, Process& p) {
  std::vector<v1::Task> proof = make_tasks(1, 77);
  const auto batch = d.submit(proof, 0);
  const auto task = p.next_task(d);
  ASSERT_TRUE(task);
  p.answer(*task, 0.0);
  ASSERT_EQ(finish(d, batch).size(), 1u);
}

// Serves until the batch is complete (at most 5 s) and takes it.
std::vector<v1::Result> finish(Dispatcher& d, TaskPool::BatchId batch) {
  for (int i = 0; i < 500; ++i) {
    const auto done = d.wait(10ms);
    if (std::find(done.begin(), done.end(), batch) != done.end())
      return d.take(batch);
  }
  return {};
}

DispatcherOptions one_charge_fails() {
  DispatcherOptions o = options(50, 20);
  o.config.set_max_attempts(1);
  o.config.set_min_task_deadline_ms(60000);
  return o;
}

TEST(Dispatcher, ASupervisorsNextProcessTellsOfADeathAndTheTaskIsCharged) {
  Dispatcher d(one_charge_fails(), scenario());
  zmq::context_t ctx(1);
  auto first = std::make_unique<Process>(ctx, d.endpoint(), "box/0", 111);
  prove(d, *first);
  const auto batch = d.submit(make_tasks(1), 0);
  const auto task = first->next_task(d);
  ASSERT_TRUE(task);
  first.reset();  // it dies, task in hand
  // Another worker's process claiming that death is not believed...
  Process stranger(ctx, d.endpoint(), "elsewhere/0", 200, 111);
  d.serve_for(100ms);
  EXPECT_EQ(d.stats().workers_died, 0u);
  // ...its supervisor's next process is.
  Process next(ctx, d.endpoint(), "box/0", 112, 111);
  const auto results = finish(d, batch);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].outcome(), v1::OUTCOME_FAILED);
  EXPECT_NE(results[0].error().find("gave up after 1 attempts; last: its process died"),
            std::string::npos)
      << results[0].error();
  EXPECT_EQ(d.stats().workers_died, 1u);
}

TEST(Dispatcher, ADeathReportedOfALocalProcessChargesItsTask) {
  Dispatcher d(one_charge_fails(), scenario());
  zmq::context_t ctx(1);
  Process worker(ctx, d.endpoint(), "local-0", 321);
  prove(d, worker);
  const auto batch = d.submit(make_tasks(1), 0);
  ASSERT_TRUE(worker.next_task(d));
  EXPECT_FALSE(d.worker_died("box", 999, "killed by signal 9")) << "no such process";
  EXPECT_TRUE(d.worker_died("box", 321, "killed by signal 11"));
  const auto results = finish(d, batch);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].outcome(), v1::OUTCOME_FAILED);
  EXPECT_NE(results[0].error().find("its process died"), std::string::npos) << results[0].error();
}

TEST(Dispatcher, AWorkerThatGoesSilentCostsItsTaskNoAttempt) {
  DispatcherOptions o = one_charge_fails();
  o.config.set_liveness(4);  // 0.2 s
  Dispatcher d(o, scenario());
  zmq::context_t ctx(1);
  auto silent = std::make_unique<Process>(ctx, d.endpoint(), "a", 1);
  prove(d, *silent);
  const auto batch = d.submit(make_tasks(1), 0);
  ASSERT_TRUE(silent->next_task(d));
  silent.reset();
  Process b(ctx, d.endpoint(), "b", 2);
  const auto task = b.next_task(d);
  ASSERT_TRUE(task) << "the silent worker's task never came back";
  EXPECT_EQ(task->id().attempt(), 0u);
  b.answer(*task, 3.0);
  const auto results = finish(d, batch);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(results[0].fitness(), 3.0);
}

TEST(Dispatcher, AWorkerStillEvaluatingPastTheDeadlineKeepsItsTask) {
  DispatcherOptions o = options(50, 4);  // silent for 0.2 s: dead
  o.config.set_min_task_deadline_ms(300);
  Dispatcher d(o, scenario());
  zmq::context_t ctx(1);
  Process worker(ctx, d.endpoint(), "a", 1);
  prove(d, worker);
  const auto batch = d.submit(make_tasks(1), 0);
  const auto task = worker.next_task(d);
  ASSERT_TRUE(task);
  // A one-second evaluation, five deadlines long, its heartbeats naming it.
  for (int i = 0; i < 50; ++i) {
    worker.beat(&task->id());
    d.serve_for(20ms);
  }
  worker.answer(*task, 5.0);
  const auto results = finish(d, batch);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].fitness(), 5.0);
  EXPECT_EQ(d.stats().deadlines_missed, 0u);
  EXPECT_GE(d.stats().deadlines_kept, 1u);
  EXPECT_EQ(d.stats().workers_expired, 0u);
}

TEST(Dispatcher, AnAbandonedTaskIsChargedAndTheWorkersSessionEnds) {
  Dispatcher d(one_charge_fails(), scenario());
  zmq::context_t ctx(1);
  Process worker(ctx, d.endpoint(), "a", 1);
  prove(d, worker);
  const auto batch = d.submit(make_tasks(1), 0);
  const auto task = worker.next_task(d);
  ASSERT_TRUE(task);
  v1::Envelope bye;
  bye.mutable_goodbye()->set_reason("hung");
  *bye.mutable_goodbye()->mutable_abandoned() = task->id();
  send(worker.socket, bye);
  const auto results = finish(d, batch);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].outcome(), v1::OUTCOME_FAILED);
  EXPECT_NE(results[0].error().find("CPU time"), std::string::npos) << results[0].error();
  EXPECT_EQ(d.stats().evaluations_hung, 1u);
  EXPECT_EQ(d.workers(), 0);
}

TEST(Dispatcher, VerificationCatchesAPlausibleLiarAndRedoesItsResults) {
  DispatcherOptions o = options(50, 20);
  o.config.set_verify_fraction(1.0);
  Dispatcher d(o, scenario());
  // Finite fitness, metrics and all: only a second evaluation tells it apart.
  FakeWorker liar(d.endpoint(),
                  [](const v1::Task& t) -> std::optional<v1::Result> { return lie(t, 5); });
  for (int i = 0; i < 500 && d.workers() == 0; ++i) {
    d.serve_for(5ms);
  }
  FakeWorker a(d.endpoint(), echo(2ms));
  FakeWorker b(d.endpoint(), echo(2ms));
  const auto results = d.evaluate(make_tasks(12));
  for (int i = 0; i < 12; ++i)
    EXPECT_EQ(results[i].fitness(), 2.0 * i) << "individual " << i;
  EXPECT_GE(d.stats().verify_mismatches, 1u);
  EXPECT_EQ(d.stats().workers_dropped, 1u);
  EXPECT_GE(d.stats().results_verified, 1u);
  for (int i = 0; i < 100 && !liar.reject(); ++i) {
    d.serve_for(10ms);
  }
  ASSERT_TRUE(liar.reject().has_value());
  EXPECT_NE(liar.reject()->reason().find("that two other workers contradict"), std::string::npos)
      << liar.reject()->reason();
}

TEST(Dispatcher, VerificationChoosesItsShareFromTheTasksAlone) {
  DispatcherOptions o = options(50, 20);
  o.config.set_verify_fraction(0.25);
  std::vector<std::uint64_t> verified;
  for (int round = 0; round < 2; ++round) {
    Dispatcher d(o, scenario());
    FakeWorker a(d.endpoint(), echo(round == 0 ? 1ms : 4ms));
    FakeWorker b(d.endpoint(), echo(2ms));
    for (int i = 0; i < 500 && d.workers() < 2; ++i) {
      d.serve_for(5ms);
    }
    const auto results = d.evaluate(make_tasks(80));
    for (int i = 0; i < 80; ++i)
      EXPECT_EQ(results[i].fitness(), 2.0 * i);
    verified.push_back(d.stats().results_verified);
    EXPECT_EQ(d.stats().verify_skipped, 0u);
  }
  // The same tasks are chosen whatever the workers' speeds: about a quarter.
  EXPECT_EQ(verified[0], verified[1]);
  EXPECT_GE(verified[0], 10u);
  EXPECT_LE(verified[0], 30u);
}

TEST(Dispatcher, VerificationWithOneWorkerAcceptsItsResults) {
  DispatcherOptions o = options(50, 20);
  o.config.set_verify_fraction(1.0);
  Dispatcher d(o, scenario());
  FakeWorker a(d.endpoint(), echo());
  const auto results = d.evaluate(make_tasks(5));
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(results[i].fitness(), 2.0 * i);
  EXPECT_EQ(d.stats().verify_skipped, 5u);
}

// Run 1's tasks: the ids of make_tasks(n, generation), in run 1, of
// another scenario, with genes offset so their answers differ from run 0's.
std::vector<v1::Task> run_one_tasks(int n, std::uint32_t generation, std::uint64_t scenario) {
  auto tasks = make_tasks(n, generation);
  for (auto& t : tasks) {
    t.mutable_id()->set_run(1);
    t.set_scenario_hash(scenario);
    t.mutable_genome()->set_genes(0, 1000 + t.genome().genes(0));
  }
  return tasks;
}

TEST(Dispatcher, BatchesOfTwoRunsAndTwoScenariosAreServedAtOnce) {
  Dispatcher d(options(), scenario());
  v1::ScenarioConfig other = scenario();
  other.set_duration(other.duration() * 2);
  const std::uint64_t other_hash = d.add_scenario(other);
  ASSERT_NE(other_hash, d.scenario_hash());
  FakeWorker a(d.endpoint(), echo(1ms));
  FakeWorker b(d.endpoint(), echo(1ms));
  for (int i = 0; i < 500 && d.workers() < 2; ++i)
    d.serve_for(5ms);
  // The same generation, individuals and trials in both runs: only the run
  // tells them apart.
  const auto run0 = d.submit(make_tasks(30, 4), 1);
  const auto run1 = d.submit(run_one_tasks(30, 4, other_hash), 0);
  std::map<TaskPool::BatchId, std::vector<v1::Result>> results;
  for (int i = 0; i < 300 && results.size() < 2; ++i) {
    for (const auto batch : d.wait(100ms))
      results[batch] = d.take(batch);
  }
  ASSERT_EQ(results.size(), 2u);
  for (int i = 0; i < 30; ++i) {
    EXPECT_EQ(results[run0][i].id().run(), 0u);
    EXPECT_EQ(results[run0][i].id().individual(), static_cast<std::uint32_t>(i));
    EXPECT_EQ(results[run0][i].fitness(), 2.0 * i);
    EXPECT_EQ(results[run1][i].id().run(), 1u);
    EXPECT_EQ(results[run1][i].id().individual(), static_cast<std::uint32_t>(i));
    EXPECT_EQ(results[run1][i].fitness(), 2.0 * (1000 + i));
  }
  // Each worker got each scenario it needed once, and only with the tasks
  // that named it.
  std::uint64_t sends = 0;
  for (const FakeWorker* w : {&a, &b}) {
    EXPECT_TRUE(w->scenarios_match());
    for (const auto& [hash, n] : w->scenario_sends()) {
      EXPECT_TRUE(hash == d.scenario_hash() || hash == other_hash) << hash;
      EXPECT_EQ(n, 1) << "scenario " << hash << " sent " << n << " times to one worker";
      sends += static_cast<std::uint64_t>(n);
    }
    EXPECT_EQ(w->scenario_sends().size(), w->runs_seen().size());
  }
  EXPECT_EQ(d.stats().scenarios_sent, sends);
  EXPECT_EQ(a.tasks_seen() + b.tasks_seen(), 60);
}

TEST(Dispatcher, AWorkerServingTwoRunsGetsEachScenarioOnce) {
  Dispatcher d(options(), scenario());
  v1::ScenarioConfig other = scenario();
  other.set_duration(other.duration() * 3);
  const std::uint64_t other_hash = d.add_scenario(other);
  FakeWorker w(d.endpoint(), echo());
  // Three generations of two runs, each generation's batches open together.
  for (std::uint32_t g = 0; g < 3; ++g) {
    const auto b0 = d.submit(make_tasks(10, g), g);
    const auto b1 = d.submit(run_one_tasks(10, g, other_hash), g);
    std::set<TaskPool::BatchId> taken;
    for (int i = 0; i < 300 && taken.size() < 2; ++i) {
      for (const auto batch : d.wait(100ms)) {
        const auto results = d.take(batch);
        EXPECT_EQ(results.size(), 10u);
        EXPECT_EQ(results[3].id().run(), batch == b0 ? 0u : 1u);
        EXPECT_EQ(results[3].fitness(), batch == b0 ? 6.0 : 2006.0);
        taken.insert(batch);
      }
    }
    EXPECT_EQ(taken, (std::set<TaskPool::BatchId>{b0, b1}));
  }
  EXPECT_EQ(w.tasks_seen(), 60);
  EXPECT_EQ(w.scenario_sends(),
            (std::map<std::uint64_t, int>{{d.scenario_hash(), 1}, {other_hash, 1}}));
  EXPECT_TRUE(w.scenarios_match());
  EXPECT_EQ(d.stats().scenarios_sent, 2u);
  EXPECT_GT(d.busy_seconds(), 0.0);
}

TEST(Dispatcher, SubmitRefusesAnUnknownScenarioAndAnIdAlreadyOpen) {
  Dispatcher d(options(), scenario());
  auto stray = make_tasks(2);
  stray[1].set_scenario_hash(d.scenario_hash() + 1);
  EXPECT_THROW(d.submit(stray, 0), Error);
  d.submit(make_tasks(2), 0);
  EXPECT_THROW(d.submit(make_tasks(2), 0), Error);  // run 0, generation 0 is open
  auto run1 = make_tasks(2);
  for (auto& t : run1)
    t.mutable_id()->set_run(1);
  EXPECT_NO_THROW(d.submit(run1, 0));
}

TEST(Dispatcher, BadBindAddressIsNamed) {
  DispatcherOptions o = options();
  o.bind = "tcp://999.1.1.1:5";
  try {
    Dispatcher d(o, scenario());
    FAIL() << "bound";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tcp://999.1.1.1:5"), std::string::npos);
  }
}

// --- Calibration (docs/reliability.md, "Determinism across machines") ---

// A calibration task whose known bits are fitness 42.
void calibrate_with_42(Dispatcher& d, std::vector<std::size_t>* defined = nullptr) {
  v1::Task task = make_tasks(1)[0];
  task.clear_id();
  v1::CalibrationReference reference;
  *reference.mutable_result() = ok(task, 42.0);
  d.calibrate({task}, {reference}, false, [defined](std::size_t check, const auto&) {
    if (defined != nullptr)
      defined->push_back(check);
  });
}

// Answers calibration with `calibration`'s fitness, and other tasks truly.
FakeWorker::Answer calibrated(double calibration) {
  return [calibration](const v1::Task& t) -> std::optional<v1::Result> {
    if (t.id().generation() == kCalibrationGeneration)
      return ok(t, calibration);
    return ok(t, 2.0 * t.genome().genes(0));
  };
}

void expect_true_results(const std::vector<v1::Result>& results) {
  for (std::size_t i = 0; i < results.size(); ++i)
    EXPECT_EQ(results[i].fitness(), 2.0 * static_cast<double>(i)) << i;
}

TEST(Dispatcher, AWorkerWithOtherCalibrationBitsIsRefusedAndGetsNoTask) {
  Dispatcher d(options(), scenario());
  calibrate_with_42(d);
  FakeWorker odd(d.endpoint(), calibrated(std::nextafter(42.0, 100.0)));
  d.serve_for(100ms);
  FakeWorker honest(d.endpoint(), calibrated(42.0));
  const auto results = d.evaluate(make_tasks(6));
  d.serve_for(200ms);
  expect_true_results(results);
  ASSERT_TRUE(odd.reject().has_value());
  EXPECT_FALSE(odd.reject()->retry());
  EXPECT_NE(odd.reject()->reason().find("calibration result with fitness"), std::string::npos)
      << odd.reject()->reason();
  EXPECT_EQ(odd.tasks_seen(), 1) << "the refused worker got a task beside its calibration";
  EXPECT_EQ(honest.tasks_seen(), 7);
  EXPECT_FALSE(honest.reject().has_value());
  EXPECT_EQ(d.stats().workers_refused, 1u);
  EXPECT_EQ(d.stats().workers_calibrated, 1u);
}

TEST(Dispatcher, CalibrationResultsForAnotherIdOrTwiceDoNotConfuseTheMaster) {
  Dispatcher d(options(), scenario());
  std::vector<std::size_t> defined;
  calibrate_with_42(d, &defined);
  // After its calibration task, it keeps answering it (with other bits),
  // and answers the calibration task of a session it is not.
  auto seen = std::make_shared<std::optional<v1::TaskId>>();
  FakeWorker liar(
      d.endpoint(),
      [seen](const v1::Task& t) -> std::optional<v1::Result> {
        if (t.id().generation() == kCalibrationGeneration)
          *seen = t.id();
        return calibrated(42.0)(t);
      },
      kProtocolVersion, true,
      [seen](const std::set<std::uint32_t>&) {
        std::vector<v1::Result> out;
        if (!*seen)
          return out;
        v1::Task t;
        *t.mutable_id() = **seen;
        out.push_back(ok(t, 41.0));
        t.mutable_id()->set_trial(t.id().trial() + 1);
        out.push_back(ok(t, 42.0));
        t.mutable_id()->set_individual(3);
        out.push_back(ok(t, 42.0));
        return out;
      });
  expect_true_results(d.evaluate(make_tasks(4)));
  EXPECT_FALSE(liar.reject().has_value());
  EXPECT_EQ(d.stats().workers_calibrated, 1u);
  EXPECT_EQ(d.stats().workers_refused, 0u);
  EXPECT_GT(d.stats().results_duplicate + d.stats().results_invalid, 0u);
  EXPECT_TRUE(defined.empty()) << "the known reference was redefined";
}

TEST(Dispatcher, WithoutAKnownReferenceTheFirstWorkersDefineItAndItIsRecorded) {
  Dispatcher d(options(), scenario());
  v1::Task task = make_tasks(1)[0];
  task.clear_id();
  std::vector<v1::CalibrationReference> recorded;
  d.calibrate({task}, {v1::CalibrationReference()}, false,
              [&](std::size_t, const v1::CalibrationReference& r) { recorded.push_back(r); });
  FakeWorker a(d.endpoint(), calibrated(42.0));
  FakeWorker b(d.endpoint(), calibrated(42.0));
  expect_true_results(d.evaluate(make_tasks(4)));
  ASSERT_EQ(recorded.size(), 1u);
  EXPECT_EQ(recorded[0].result().fitness(), 42.0);
  EXPECT_EQ(recorded[0].worker_id(), "fake");
  EXPECT_EQ(d.stats().workers_calibrated, 2u);
}

}  // namespace
}  // namespace sinew::master
