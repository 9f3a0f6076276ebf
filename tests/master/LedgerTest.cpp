// The fault ledger's rules, without sockets and without sleeping: the
// clock is a time point the test moves, and "sending" records what the
// ledger decided. The socket-level tests are in DispatcherTest.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>

#include "sinew/common/Error.hpp"
#include "sinew/master/dispatch/Ledger.hpp"

namespace sinew::master {
namespace {

using namespace std::chrono_literals;
using Serial = Ledger::Serial;

LedgerOptions options(double verify_fraction = 0.0) {
  LedgerOptions o;
  o.max_attempts = 3;
  o.prefetch = 1;
  o.verify_fraction = verify_fraction;
  o.liveness_window = 1000ms;
  o.min_task_deadline = 500ms;
  o.first_deadline_s = 1.0;
  return o;
}

std::vector<v1::Task> tasks(std::uint32_t run, std::uint32_t generation, int n) {
  std::vector<v1::Task> out(n);
  for (int i = 0; i < n; ++i) {
    out[i].mutable_id()->set_run(run);
    out[i].mutable_id()->set_generation(generation);
    out[i].mutable_id()->set_individual(static_cast<std::uint32_t>(i));
    out[i].set_seed(1000 + i);
    out[i].mutable_genome()->add_genes(100.0 * run + i);
  }
  return out;
}

// The right answer to a task: twice its gene.
double truth(const v1::Task& t) {
  return 2.0 * t.genome().genes(0);
}

v1::Result answer(const v1::Task& t, double fitness) {
  v1::Result r;
  *r.mutable_id() = t.id();
  r.set_outcome(v1::OUTCOME_OK);
  r.set_fitness(fitness);
  auto* m = r.add_metrics();
  m->set_name("distance");
  m->set_value(fitness);
  return r;
}

struct Sent {
  Serial session = 0;
  v1::Task task;
  std::uint32_t attempt = 0;
  bool backup = false;
};

// A ledger, a fake clock and a record of what it sent to whom.
struct Pool {
  explicit Pool(LedgerOptions o = options()) : ledger(o) {}

  Ledger ledger;
  Ledger::TimePoint now = Ledger::TimePoint{} + 1h;
  std::deque<Sent> sent;
  std::set<Serial> unreachable;

  void open(Serial s, std::uint32_t slots = 1) {
    ledger.open(s, slots, "w" + std::to_string(s), now);
  }
  void assign() {
    ledger.assign(now, [this](Serial s, const v1::Task& t, std::uint32_t attempt, bool backup) {
      if (unreachable.contains(s))
        return false;
      sent.push_back({s, t, attempt, backup});
      return true;
    });
  }
  // Gives out work and returns the one task session `s` was sent.
  Sent one_to(Serial s) {
    assign();
    const auto out = sent_to(s);
    if (out.size() != 1)
      throw std::runtime_error("session " + std::to_string(s) + " was sent " +
                               std::to_string(out.size()) + " tasks, not 1");
    return out[0];
  }
  // The tasks sent to session `s` so far, in order, taken off the record.
  std::vector<Sent> sent_to(Serial s) {
    std::vector<Sent> out;
    for (auto it = sent.begin(); it != sent.end();) {
      if (it->session == s) {
        out.push_back(*it);
        it = sent.erase(it);
      } else {
        ++it;
      }
    }
    return out;
  }
  Ledger::Verdict reply(Serial s, const v1::Task& t, double fitness) {
    return ledger.result(s, answer(t, fitness), now);
  }
  // Every session answers everything it was sent with `fitness_of`, until
  // nothing is left to send; returns the number of rounds.
  int serve(const std::function<double(Serial, const v1::Task&)>& fitness_of, int rounds = 100) {
    for (int round = 0; round < rounds; ++round) {
      assign();
      if (sent.empty())
        return round;
      std::deque<Sent> batch;
      batch.swap(sent);
      for (const Sent& s : batch) {
        if (ledger.has_session(s.session))
          reply(s.session, s.task, fitness_of(s.session, s.task));
      }
      now += 10ms;
    }
    return rounds;
  }
  // Makes a new session proven: it evaluates a one-task batch of its own
  // run, ahead of every other batch (priority 0; the tests' batches that
  // wait meanwhile have priority 1 and up).
  void prove(Serial s, std::uint32_t run) {
    const auto batch = ledger.submit(tasks(run, 999 + proofs++, 1), 0);
    assign();
    const auto to_s = sent_to(s);
    ASSERT_EQ(to_s.size(), 1u);
    reply(s, to_s[0].task, truth(to_s[0].task));
    ASSERT_EQ(ledger.complete(), std::vector<Ledger::BatchId>{batch});
    ledger.take(batch, now);
  }
  std::uint32_t proofs = 0;
  // Sends each session being calibrated its calibration task.
  void assign_calibrations() {
    ledger.assign_calibrations(
        now, [this](Serial s, const v1::Task& t, std::uint32_t attempt, bool backup) {
          sent.push_back({s, t, attempt, backup});
          return true;
        });
  }
};

std::vector<std::uint32_t> individuals(const std::vector<Sent>& sent) {
  std::vector<std::uint32_t> out;
  for (const Sent& s : sent)
    out.push_back(s.task.id().individual());
  return out;
}

TEST(Ledger, TasksGoLowestPriorityFirstThenInSubmissionOrder) {
  Pool p;
  const auto late = p.ledger.submit(tasks(0, 7, 2), 7);
  const auto first = p.ledger.submit(tasks(1, 2, 2), 2);
  const auto second = p.ledger.submit(tasks(2, 2, 2), 2);
  p.open(1);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> order;  // run, individual
  p.serve([&](Serial, const v1::Task& t) {
    order.emplace_back(t.id().run(), t.id().individual());
    return truth(t);
  });
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> expected = {{1, 0}, {1, 1}, {2, 0},
                                                                         {2, 1}, {0, 0}, {0, 1}};
  EXPECT_EQ(order, expected);
  EXPECT_EQ(p.ledger.complete(), (std::vector<Ledger::BatchId>{late, first, second}));
}

TEST(Ledger, ATaskPutBackKeepsItsPlaceAtTheFrontOfItsPriority) {
  Pool p;
  p.ledger.submit(tasks(0, 0, 3), 1);
  p.open(1);
  p.assign();
  ASSERT_EQ(individuals(p.sent_to(1)), (std::vector<std::uint32_t>{0}));
  p.ledger.submit(tasks(1, 0, 2), 0);  // a run further behind
  p.ledger.end(1, Ledger::Ending::kSilent, p.now);
  p.open(2);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> order;
  p.serve([&](Serial, const v1::Task& t) {
    order.emplace_back(t.id().run(), t.id().individual());
    return truth(t);
  });
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> expected = {
      {1, 0}, {1, 1}, {0, 0}, {0, 1}, {0, 2}};
  EXPECT_EQ(order, expected);
}

TEST(Ledger, TwoRunsBatchesInterleaveAndEachCompletesOnItsOwn) {
  Pool p;
  const auto run0 = p.ledger.submit(tasks(0, 4, 3), 0);
  const auto run1 = p.ledger.submit(tasks(1, 2, 3), 0);
  p.open(1);
  p.open(2);
  // Session 1 keeps the first task it gets (run 0's individual 0) and
  // answers nothing; session 2 does every other task, of both runs.
  const Sent kept = p.one_to(1);
  ASSERT_EQ(kept.task.id().run(), 0u);
  std::set<std::uint32_t> runs_served;
  for (int round = 0; round < 10; ++round) {
    p.assign();
    for (const Sent& s : p.sent_to(2)) {
      runs_served.insert(s.task.id().run());
      p.reply(2, s.task, truth(s.task));
    }
  }
  EXPECT_EQ(runs_served, (std::set<std::uint32_t>{0, 1}));
  ASSERT_EQ(p.ledger.complete(), (std::vector<Ledger::BatchId>{run1}));
  const auto r1 = p.ledger.take(run1, p.now);
  p.reply(1, kept.task, truth(kept.task));
  ASSERT_EQ(p.ledger.complete(), (std::vector<Ledger::BatchId>{run0}));
  const auto r0 = p.ledger.take(run0, p.now);
  for (std::uint32_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r1[i].id().run(), 1u);
    EXPECT_EQ(r1[i].id().individual(), i);
    EXPECT_EQ(r1[i].fitness(), 2.0 * (100 + i));
    EXPECT_EQ(r0[i].id().run(), 0u);
    EXPECT_EQ(r0[i].id().generation(), 4u);
    EXPECT_EQ(r0[i].fitness(), 2.0 * i);
  }
}

TEST(Ledger, ABatchOfRunOneCompletesWhileRunZerosIsStillOut) {
  Pool p;
  p.open(1, 4);
  p.prove(1, 9);
  const auto run0 = p.ledger.submit(tasks(0, 0, 2), 0);
  const auto run1 = p.ledger.submit(tasks(1, 0, 2), 0);
  p.assign();
  std::map<std::pair<std::uint32_t, std::uint32_t>, v1::Task> out;
  for (const Sent& s : p.sent_to(1))
    out[{s.task.id().run(), s.task.id().individual()}] = s.task;
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(p.reply(1, out[{1, 1}], 1.0), Ledger::Verdict::kAccepted);
  EXPECT_EQ(p.reply(1, out[{1, 0}], 2.0), Ledger::Verdict::kAccepted);
  EXPECT_EQ(p.ledger.complete(), (std::vector<Ledger::BatchId>{run1}));
  const auto results = p.ledger.take(run1, p.now);
  EXPECT_EQ(results[0].fitness(), 2.0);
  EXPECT_EQ(results[1].fitness(), 1.0);
  EXPECT_TRUE(p.ledger.complete().empty());
  // Run 1's next generation may reuse nothing of run 0's: its ids differ by run.
  EXPECT_EQ(p.reply(1, out[{0, 0}], 3.0), Ledger::Verdict::kAccepted);
  EXPECT_TRUE(p.ledger.complete().empty());
  EXPECT_EQ(p.reply(1, out[{0, 1}], 4.0), Ledger::Verdict::kAccepted);
  EXPECT_EQ(p.ledger.complete(), (std::vector<Ledger::BatchId>{run0}));
}

TEST(Ledger, AResultIsMatchedToTheRunItNames) {
  Pool p;
  p.open(1, 2);
  p.prove(1, 9);
  const auto run0 = p.ledger.submit(tasks(0, 3, 1), 0);
  const auto run1 = p.ledger.submit(tasks(1, 3, 1), 0);  // same generation, individual, trial
  p.assign();
  const auto sent = p.sent_to(1);
  ASSERT_EQ(sent.size(), 2u);
  const v1::Task& of_run1 = sent[0].task.id().run() == 1 ? sent[0].task : sent[1].task;
  EXPECT_EQ(p.reply(1, of_run1, 42.0), Ledger::Verdict::kAccepted);
  EXPECT_EQ(p.ledger.complete(), (std::vector<Ledger::BatchId>{run1}));
  EXPECT_EQ(p.ledger.take(run1, p.now)[0].fitness(), 42.0);
  // Run 1's answer again is stale now, and did not complete run 0.
  EXPECT_EQ(p.reply(1, of_run1, 42.0), Ledger::Verdict::kStale);
  EXPECT_TRUE(p.ledger.complete().empty());
  (void)run0;
}

TEST(Ledger, ATaskIdTwiceAmongOpenBatchesIsAnError) {
  Pool p;
  const auto first = p.ledger.submit(tasks(0, 0, 2), 0);
  auto again = tasks(1, 0, 2);
  again[1].mutable_id()->set_run(0);  // run 0 individual 1 is open already
  EXPECT_THROW(p.ledger.submit(again, 0), Error);
  EXPECT_EQ(p.ledger.queued(), 2u);  // nothing of the refused batch stays
  p.open(1);
  p.serve([](Serial, const v1::Task& t) { return truth(t); });
  p.ledger.take(first, p.now);
  EXPECT_NO_THROW(p.ledger.submit(tasks(0, 0, 2), 0));  // taken: its ids are free again
}

TEST(Ledger, ANewWorkerIsOnProbationUntilItsFirstValidResult) {
  Pool p;
  p.ledger.submit(tasks(0, 0, 10), 0);
  p.open(1, 4);
  const Sent first = p.one_to(1);
  p.assign();
  EXPECT_TRUE(p.sent.empty()) << "a worker on probation holds one task";
  p.reply(1, first.task, truth(first.task));
  p.assign();
  EXPECT_EQ(p.sent_to(1).size(), 5u);  // 4 slots + prefetch 1
}

// Queues of at most `prefetch` tasks holding `queue_s` of evaluations.
LedgerOptions queueing(std::uint32_t prefetch, double queue_s) {
  LedgerOptions o = options();
  o.prefetch = prefetch;
  o.queue_s = queue_s;
  return o;
}

// Answers the one task session `s` holds, reporting `seconds` of evaluation.
void prove(Pool& p, Serial s, double seconds) {
  const Sent task = p.one_to(s);
  v1::Result r = answer(task.task, truth(task.task));
  r.set_wall_seconds(seconds);
  ASSERT_EQ(p.ledger.result(s, std::move(r), p.now), Ledger::Verdict::kAccepted);
}

TEST(Ledger, TasksAreDealtOnePerWorkerInTurnSoAShortQueueReachesEveryWorker) {
  Pool p(queueing(16, 0.0));
  p.ledger.submit(tasks(0, 0, 3), 0);
  for (Serial s : {1, 2, 3})
    p.open(s);
  for (Serial s : {1, 2, 3})
    prove(p, s, 0.001);
  p.ledger.submit(tasks(0, 1, 12), 1);
  p.assign();
  // Each could hold 17; filling one worker's credit before the next's
  // would give one of them all 12.
  for (Serial s : {1, 2, 3})
    EXPECT_EQ(p.sent_to(s).size(), 4u) << "session " << s;
}

TEST(Ledger, AWorkersQueueHoldsQueueSecondsOfItsEvaluationsWithinOneAndPrefetch) {
  Pool p(queueing(256, 0.020));
  p.ledger.submit(tasks(0, 0, 4), 0);
  p.open(1);     // 10 ms evaluations, one slot: 2 queued
  p.open(2);     // 1 s evaluations: at least 1 queued
  p.open(3, 2);  // 1 ms evaluations on 2 slots: 40 queued
  p.open(4);     // reports no time at all: the most, prefetch
  prove(p, 1, 0.010);
  prove(p, 2, 1.0);
  prove(p, 3, 0.001);
  prove(p, 4, 0.0);
  p.ledger.submit(tasks(0, 1, 2000), 1);
  p.assign();
  EXPECT_EQ(p.sent_to(1).size(), 3u);
  EXPECT_EQ(p.sent_to(2).size(), 2u);
  EXPECT_EQ(p.sent_to(3).size(), 42u);
  EXPECT_EQ(p.sent_to(4).size(), 257u);
}

TEST(Ledger, EvaluationTimesThatMakeNoSenseChangeNoQueue) {
  Pool p(queueing(256, 0.020));
  p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  prove(p, 1, 0.010);  // 2 queued
  for (double nonsense : {std::nan(""), -1.0, std::numeric_limits<double>::infinity()}) {
    p.ledger.submit(tasks(0, static_cast<std::uint32_t>(1 + p.ledger.stats().tasks_sent), 1), 0);
    const Sent t = p.one_to(1);
    v1::Result r = answer(t.task, truth(t.task));
    r.set_wall_seconds(nonsense);
    p.ledger.result(1, std::move(r), p.now);
  }
  p.ledger.submit(tasks(0, 100, 50), 1);
  p.assign();
  EXPECT_EQ(p.sent_to(1).size(), 3u) << "1 slot and 20 ms of 10 ms evaluations";
}

TEST(Ledger, QueueSecondsZeroAlwaysQueuesPrefetch) {
  Pool p(queueing(8, 0.0));
  p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  prove(p, 1, 10.0);
  p.ledger.submit(tasks(0, 1, 50), 1);
  p.assign();
  EXPECT_EQ(p.sent_to(1).size(), 9u);
}

TEST(Ledger, APassedDeadlineSendsTheTaskAgainAndTheFirstResultWins) {
  Pool p;
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  p.open(2);
  const Sent to1 = p.one_to(1);
  p.now += 900ms;  // the deadline before any result: max(500 ms, 1 s)
  p.ledger.check_deadlines(p.now);
  EXPECT_EQ(p.ledger.stats().deadlines_missed, 0u);
  p.now += 200ms;
  p.ledger.check_deadlines(p.now);
  EXPECT_EQ(p.ledger.stats().deadlines_missed, 1u);
  p.assign();
  ASSERT_EQ(p.sent.size(), 1u);
  const Sent again = p.sent.front();
  EXPECT_EQ(again.attempt, 0u);  // a missed deadline is no evidence against the task
  // The first worker was late, not lost: its answer still counts.
  EXPECT_EQ(p.reply(1, to1.task, 5.0), Ledger::Verdict::kAccepted);
  EXPECT_EQ(p.reply(again.session, again.task, 5.0), Ledger::Verdict::kDuplicate);
  EXPECT_EQ(p.ledger.take(batch, p.now)[0].fitness(), 5.0);
}

TEST(Ledger, ATaskWhoseHolderHeartbeatsInsteadOfAnsweringGetsABackup) {
  Pool p;
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  const Sent to1 = p.one_to(1);
  p.open(2);
  p.assign();
  EXPECT_TRUE(p.sent.empty()) << "a silent holder is presumed to be evaluating";
  p.ledger.heartbeat(1, nullptr);
  p.ledger.heartbeat(1, nullptr);
  p.now += 100ms;  // well before the deadline
  const Sent to2 = p.one_to(2);
  EXPECT_TRUE(to2.backup);
  EXPECT_EQ(to2.attempt, 0u);
  EXPECT_EQ(p.ledger.stats().backups_sent, 1u);
  EXPECT_EQ(p.reply(2, to2.task, 8.0), Ledger::Verdict::kAccepted);
  EXPECT_EQ(p.reply(1, to1.task, 9.0), Ledger::Verdict::kDuplicate);
  EXPECT_EQ(p.ledger.take(batch, p.now)[0].fitness(), 8.0);
}

TEST(Ledger, AWorkerThatSaysItIsEvaluatingATaskKeepsItPastItsDeadline) {
  Pool p;
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  const Sent to1 = p.one_to(1);
  p.open(2);
  p.prove(2, 9);
  p.assign();
  // A long evaluation: its heartbeats name it, well past the deadline.
  for (int beat = 0; beat < 10; ++beat) {
    p.ledger.heartbeat(1, &to1.task.id());
    p.now += 500ms;
    p.ledger.check_deadlines(p.now);
  }
  EXPECT_EQ(p.ledger.stats().deadlines_missed, 0u);
  EXPECT_GE(p.ledger.stats().deadlines_kept, 1u);
  p.assign();
  // Not lost work: it is still the holder's, at no cost. The idle worker
  // was given a copy (a backup), the same attempt.
  const auto to2 = p.sent_to(2);
  ASSERT_EQ(to2.size(), 1u);
  EXPECT_TRUE(to2[0].backup);
  EXPECT_EQ(to2[0].attempt, 0u);
  EXPECT_EQ(p.reply(1, to1.task, 4.0), Ledger::Verdict::kAccepted);
  EXPECT_EQ(p.reply(2, to2[0].task, 4.0), Ledger::Verdict::kDuplicate);
  EXPECT_EQ(p.ledger.take(batch, p.now)[0].fitness(), 4.0);
}

TEST(Ledger, BeforeAnyTurnaroundIsMeasuredALongEvaluationGetsNoBackup) {
  Pool p;
  p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  const Sent to1 = p.one_to(1);
  p.open(2);  // idle, and would take a copy
  for (int beat = 0; beat < 10; ++beat) {
    p.ledger.heartbeat(1, &to1.task.id());
    p.now += 500ms;  // past the first deadline (1 s) five times
    p.ledger.check_deadlines(p.now);
    p.assign();
  }
  EXPECT_GE(p.ledger.stats().deadlines_kept, 1u);
  EXPECT_TRUE(p.sent.empty()) << "the first deadline is a guess: no copy of a task in hand";
}

TEST(Ledger, AHolderEvaluatingItsTaskGetsNoBackupBeforeTheDeadline) {
  Pool p;
  p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  const Sent to1 = p.one_to(1);
  p.open(2);
  for (int beat = 0; beat < 4; ++beat)
    p.ledger.heartbeat(1, &to1.task.id());
  p.now += 100ms;
  p.assign();
  EXPECT_TRUE(p.sent.empty()) << "a busy holder is not a straggler";
  EXPECT_EQ(p.ledger.stats().backups_sent, 0u);
}

TEST(Ledger, SilenceCostsATaskNoAttemptButEnoughSilentLossesEndIt) {
  LedgerOptions o = options();
  o.max_silent_losses = 4;
  Pool p(o);
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 1);
  Serial next = 1;
  // Four workers, one after another, go silent (or are cut off, or say
  // hello again) while evaluating it: each is a silent loss, none an attempt.
  const Ledger::Ending endings[] = {Ledger::Ending::kSilent, Ledger::Ending::kUnreachable,
                                    Ledger::Ending::kHelloAgain, Ledger::Ending::kSilent};
  for (int i = 0; i < 4; ++i) {
    const Serial s = next++;
    p.open(s);
    p.prove(s, 9);
    const Sent to = p.one_to(s);
    EXPECT_EQ(to.task.id().individual(), 0u);
    p.ledger.heartbeat(s, &to.task.id());
    p.ledger.end(s, endings[i], p.now);
    if (i < 3) {
      EXPECT_TRUE(p.ledger.complete().empty()) << "scored failed after " << i + 1 << " losses";
    }
  }
  ASSERT_EQ(p.ledger.complete(), std::vector<Ledger::BatchId>{batch});
  const auto results = p.ledger.take(batch, p.now);
  EXPECT_EQ(results[0].outcome(), v1::OUTCOME_FAILED);
  EXPECT_NE(results[0].error().find("gave up after 4 workers went silent while evaluating it"),
            std::string::npos)
      << results[0].error();
}

TEST(Ledger, ATaskLostToSilenceBeforeItsAttemptsRunOutIsEvaluatedNormally) {
  Pool p;  // max_attempts 3, max_silent_losses 5
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 1);
  for (Serial s = 1; s <= 4; ++s) {  // more losses than max_attempts
    p.open(s);
    p.prove(s, 9);
    (void)p.one_to(s);
    p.ledger.end(s, Ledger::Ending::kSilent, p.now);
  }
  p.open(5);
  p.prove(5, 9);
  const Sent to5 = p.one_to(5);
  EXPECT_EQ(to5.attempt, 0u);  // its fifth send, with nothing against it
  EXPECT_EQ(p.reply(5, to5.task, 7.0), Ledger::Verdict::kAccepted);
  EXPECT_EQ(p.ledger.take(batch, p.now)[0].fitness(), 7.0);
}

TEST(Ledger, ADeathChargesTheTaskItsHeartbeatNamedAndNoneOfTheOthers) {
  Pool p;
  p.open(1, 2);
  p.prove(1, 9);
  const auto batch = p.ledger.submit(tasks(0, 0, 3), 1);
  p.assign();
  const auto held = p.sent_to(1);
  ASSERT_EQ(held.size(), 3u);
  p.ledger.heartbeat(1, &held[1].task.id());
  p.ledger.end(1, Ledger::Ending::kDied, p.now);
  // The others are not suspects: a new worker with slots gets them together.
  p.open(2, 2);
  p.prove(2, 9);
  p.assign();
  EXPECT_EQ(p.sent_to(2).size(), 3u);
  p.ledger.end(2, Ledger::Ending::kGoodbye, p.now);
  // Two more deaths naming individual 1 score it failed; the rest pass.
  for (Serial s = 3; s <= 4; ++s) {
    p.open(s);
    p.prove(s, 9);
    for (int round = 0; round < 3; ++round) {
      p.assign();
      for (const Sent& sent : p.sent_to(s)) {
        if (sent.task.id().individual() == 1) {
          p.ledger.heartbeat(s, &sent.task.id());
          p.ledger.end(s, Ledger::Ending::kDied, p.now);
          break;
        }
        p.reply(s, sent.task, truth(sent.task));
      }
      if (!p.ledger.has_session(s))
        break;
    }
  }
  p.open(5);
  p.serve([](Serial, const v1::Task& t) { return truth(t); });
  ASSERT_EQ(p.ledger.complete(), std::vector<Ledger::BatchId>{batch});
  const auto results = p.ledger.take(batch, p.now);
  EXPECT_EQ(results[0].outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(results[1].outcome(), v1::OUTCOME_FAILED);
  EXPECT_NE(results[1].error().find("gave up after 3 attempts"), std::string::npos)
      << results[1].error();
  EXPECT_EQ(results[2].outcome(), v1::OUTCOME_OK);
}

TEST(Ledger, ADeathToldAfterTheSilenceTurnsTheSilentLossIntoAnAttempt) {
  Pool p;  // max_attempts 3
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 1);
  for (Serial s = 1; s <= 3; ++s) {
    p.open(s);
    p.prove(s, 9);
    (void)p.one_to(s);
    p.ledger.end(s, Ledger::Ending::kSilent, p.now);
    p.now += 100ms;  // its supervisor's next process says how it ended
    EXPECT_TRUE(p.ledger.died(s, "killed by signal 6", p.now));
  }
  ASSERT_EQ(p.ledger.complete(), std::vector<Ledger::BatchId>{batch});
  const auto results = p.ledger.take(batch, p.now);
  EXPECT_EQ(results[0].outcome(), v1::OUTCOME_FAILED);
  EXPECT_NE(results[0].error().find("gave up after 3 attempts; last: its process died (killed "
                                    "by signal 6)"),
            std::string::npos)
      << results[0].error();
  // Long after a silence, a death says nothing.
  p.open(9);
  p.now += 10s;
  EXPECT_FALSE(p.ledger.died(1, "killed by signal 9", p.now));
}

TEST(Ledger, AnAbandonedTaskIsChargedAndTheWorkersOtherTasksAreNot) {
  Pool p;
  p.open(1, 1);
  p.prove(1, 9);
  const auto batch = p.ledger.submit(tasks(0, 0, 2), 1);
  p.assign();
  const auto held = p.sent_to(1);
  ASSERT_EQ(held.size(), 2u);  // 1 slot + prefetch 1
  p.ledger.abandoned(1, held[0].task.id(), p.now);
  EXPECT_EQ(p.ledger.stats().evaluations_hung, 1u);
  p.ledger.end(1, Ledger::Ending::kGoodbye, p.now);
  p.open(2);
  p.prove(2, 9);
  // Two more hangs of individual 0 end it; individual 1 is evaluated.
  for (int hang = 0; hang < 2; ++hang) {
    for (int round = 0; round < 3; ++round) {
      p.assign();
      for (const Sent& sent : p.sent_to(2)) {
        if (sent.task.id().individual() == 0)
          p.ledger.abandoned(2, sent.task.id(), p.now);
        else
          p.reply(2, sent.task, truth(sent.task));
      }
    }
  }
  ASSERT_EQ(p.ledger.complete(), std::vector<Ledger::BatchId>{batch});
  const auto results = p.ledger.take(batch, p.now);
  EXPECT_EQ(results[0].outcome(), v1::OUTCOME_FAILED);
  EXPECT_NE(results[0].error().find("gave up after 3 attempts; last: its evaluation used more CPU "
                                    "time than dispatch.evaluation_cpu_limit_ms"),
            std::string::npos)
      << results[0].error();
  EXPECT_EQ(results[1].outcome(), v1::OUTCOME_OK);
}

TEST(Ledger, TasksLostTogetherGoOutAloneAndOnlyTheKillerIsCharged) {
  Pool p;
  p.open(1, 2);
  p.prove(1, 9);
  const auto batch = p.ledger.submit(tasks(0, 0, 3), 1);
  p.assign();
  ASSERT_EQ(p.sent_to(1).size(), 3u);  // 2 slots + prefetch 1
  p.ledger.end(1, Ledger::Ending::kDied, p.now);
  EXPECT_EQ(p.ledger.stats().tasks_requeued, 3u);
  p.open(2, 2);
  p.prove(2, 9);
  // Individual 1 kills every worker that runs it.
  int killed = 0;
  Serial next = 3;
  for (int round = 0; round < 20 && p.ledger.complete().empty(); ++round) {
    p.assign();
    std::deque<Sent> out;
    out.swap(p.sent);
    std::map<Serial, int> held;
    for (const Sent& s : out)
      ++held[s.session];
    for (const auto& [serial, n] : held)
      EXPECT_EQ(n, 1) << "a suspect went out with another task";
    for (const Sent& s : out) {
      if (s.task.id().individual() == 1) {
        p.ledger.end(s.session, Ledger::Ending::kDied, p.now);
        ++killed;
        p.open(next, 2);
        p.prove(next, 9);
        ++next;
      } else {
        p.reply(s.session, s.task, truth(s.task));
      }
    }
  }
  ASSERT_EQ(p.ledger.complete(), (std::vector<Ledger::BatchId>{batch}));
  EXPECT_EQ(killed, 3);  // charged each time it went out alone
  const auto results = p.ledger.take(batch, p.now);
  EXPECT_EQ(results[0].outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(results[1].outcome(), v1::OUTCOME_FAILED);
  EXPECT_NE(results[1].error().find("gave up after 3 attempts; last: its process died"),
            std::string::npos)
      << results[1].error();
  EXPECT_EQ(results[2].outcome(), v1::OUTCOME_OK);
}

TEST(Ledger, AStrangersLossIsForgivenOnceAndTheTaskThenWaitsForAProvenWorker) {
  Pool p;
  p.open(1);
  p.prove(1, 9);
  p.ledger.submit(tasks(0, 0, 1), 1);
  p.open(2);  // a stranger; the proven worker is busy below
  p.ledger.submit(tasks(1, 0, 2), 1);
  const Sent to2 = p.one_to(2);
  const v1::Task lost = to2.task;
  p.ledger.end(2, Ledger::Ending::kSilent, p.now);
  p.open(3);  // another stranger
  p.assign();
  for (const Sent& s : p.sent_to(3)) {
    EXPECT_FALSE(s.task.id().run() == lost.id().run() &&
                 s.task.id().individual() == lost.id().individual())
        << "a task a stranger lost went to another stranger";
  }
  // It reaches the proven worker with its attempt uncharged.
  bool reached = false;
  for (int round = 0; round < 5 && !reached; ++round) {
    for (const Sent& s : p.sent_to(1)) {
      if (s.task.id().run() == lost.id().run() &&
          s.task.id().individual() == lost.id().individual()) {
        reached = true;
        EXPECT_EQ(s.attempt, 0u);
      }
      p.reply(1, s.task, truth(s.task));
    }
    p.assign();
  }
  EXPECT_TRUE(reached);
}

TEST(Ledger, OnlyASessionSentATaskMayAnswerIt) {
  Pool p;
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  p.open(2);
  const Sent to1 = p.one_to(1);
  EXPECT_EQ(p.reply(2, to1.task, 1e6), Ledger::Verdict::kNotHolder);
  // The holder's session ends (it said hello again): its claim ends with it.
  p.ledger.end(1, Ledger::Ending::kHelloAgain, p.now);
  EXPECT_EQ(p.reply(1, to1.task, 1e6), Ledger::Verdict::kNotHolder);
  EXPECT_EQ(p.ledger.stats().results_invalid, 2u);
  p.serve([](Serial, const v1::Task& t) { return truth(t); });
  EXPECT_EQ(p.ledger.take(batch, p.now)[0].fitness(), 0.0);
}

TEST(Ledger, AnInvalidResultDropsTheWorkerAndCostsTheTaskNothing) {
  Pool p;
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  const Sent to1 = p.one_to(1);
  EXPECT_EQ(p.reply(1, to1.task, std::numeric_limits<double>::infinity()),
            Ledger::Verdict::kInvalid);
  const auto drops = p.ledger.take_drops();
  ASSERT_EQ(drops.size(), 1u);
  EXPECT_EQ(drops[0].session, 1u);
  EXPECT_NE(drops[0].why.find("a non-finite fitness for individual 0"), std::string::npos)
      << drops[0].why;
  EXPECT_FALSE(p.ledger.has_session(1));
  p.open(2);
  const Sent to2 = p.one_to(2);
  EXPECT_EQ(to2.attempt, 0u);
  p.reply(2, to2.task, 3.0);
  EXPECT_EQ(p.ledger.take(batch, p.now)[0].fitness(), 3.0);
}

TEST(Ledger, AWorkerErrorGoesToAnotherWorkerAndTheFailingWorkerIsDropped) {
  Pool p;
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  p.open(2);
  const Sent to1 = p.one_to(1);
  v1::Result error = answer(to1.task, 0.0);
  error.set_outcome(v1::OUTCOME_INTERNAL_ERROR);
  error.clear_metrics();
  error.set_error("out of memory");
  EXPECT_EQ(p.ledger.result(1, error, p.now), Ledger::Verdict::kWorkerError);
  p.assign();
  EXPECT_TRUE(p.sent_to(1).empty()) << "a task went back to the worker that failed it";
  const auto sent2 = p.sent_to(2);
  ASSERT_EQ(sent2.size(), 1u);
  const Sent& to2 = sent2[0];
  EXPECT_EQ(to2.attempt, 0u);  // the worker was charged, not the task
  EXPECT_EQ(p.reply(2, to2.task, 6.0), Ledger::Verdict::kAccepted);
  const auto drops = p.ledger.take_drops();
  ASSERT_EQ(drops.size(), 1u);
  EXPECT_EQ(drops[0].session, 1u);
  EXPECT_EQ(p.ledger.take(batch, p.now)[0].fitness(), 6.0);
}

TEST(Ledger, ATaskEveryWorkerFailsIsScoredFailedAfterItsAttempts) {
  Pool p;
  p.open(1);
  p.prove(1, 9);
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 0);
  for (int i = 0; i < 3; ++i) {
    const Sent to1 = p.one_to(1);
    v1::Result error = answer(to1.task, 0.0);
    error.set_outcome(v1::OUTCOME_INTERNAL_ERROR);
    error.set_error("crashed");
    p.ledger.result(1, error, p.now);
  }
  ASSERT_EQ(p.ledger.complete(), (std::vector<Ledger::BatchId>{batch}));
  const auto r = p.ledger.take(batch, p.now);
  EXPECT_EQ(r[0].outcome(), v1::OUTCOME_FAILED);
  EXPECT_NE(r[0].error().find("last: worker error: crashed"), std::string::npos);
}

TEST(Ledger, ALiarIsOutvotedDroppedAndItsOtherResultsAreRedone) {
  Pool p(options(1.0));  // every task verified
  const auto run0 = p.ledger.submit(tasks(0, 0, 6), 0);
  const auto run1 = p.ledger.submit(tasks(1, 0, 6), 1);
  p.open(1);
  p.open(2);
  p.open(3);  // the liar: plausible values, off by one
  p.serve([](Serial s, const v1::Task& t) { return truth(t) + (s == 3 ? 1.0 : 0.0); });
  ASSERT_EQ(p.ledger.complete(), (std::vector<Ledger::BatchId>{run0, run1}));
  EXPECT_FALSE(p.ledger.has_session(3));
  EXPECT_GE(p.ledger.stats().verify_mismatches, 1u);
  bool liar_dropped = false;
  for (const auto& d : p.ledger.take_drops())
    liar_dropped |=
        d.session == 3 && d.why.find("two other workers contradict") != std::string::npos;
  EXPECT_TRUE(liar_dropped);
  for (const auto batch : {run0, run1}) {
    const auto results = p.ledger.take(batch, p.now);
    for (const auto& r : results)
      EXPECT_EQ(r.fitness(), 2.0 * (100.0 * r.id().run() + r.id().individual()));
  }
}

// A stranger alone (a liar that joined before the master's own workers, as
// Impostor.VerificationOutvotesAPlausibleLiar once saw) cannot have its
// results accepted unverified at once: each waits a liveness window for a
// second opinion, which the workers that join meanwhile give.
TEST(Ledger, AStrangersLoneVerifiedResultWaitsForTheWorkersThatJoinMeanwhile) {
  Pool p(options(1.0));
  const auto batch = p.ledger.submit(tasks(0, 0, 2), 0);
  p.open(3);  // the liar, first and alone
  p.serve([](Serial, const v1::Task& t) { return truth(t) + 1.0; }, 3);
  EXPECT_TRUE(p.ledger.complete().empty());
  EXPECT_EQ(p.ledger.stats().verify_skipped, 0u);
  p.now += 900ms;  // within the liveness window
  p.ledger.check_deadlines(p.now);
  EXPECT_TRUE(p.ledger.complete().empty());
  p.open(1);  // the master's workers, late
  p.open(2);
  p.serve([](Serial s, const v1::Task& t) { return truth(t) + (s == 3 ? 1.0 : 0.0); });
  p.now += 2s;
  p.ledger.check_deadlines(p.now);
  ASSERT_EQ(p.ledger.complete(), std::vector<Ledger::BatchId>{batch});
  EXPECT_FALSE(p.ledger.has_session(3));
  EXPECT_EQ(p.ledger.stats().verify_skipped, 0u);
  for (const auto& r : p.ledger.take(batch, p.now))
    EXPECT_EQ(r.fitness(), 2.0 * r.id().individual());
}

// With nobody to compare with: a stranger's result after a liveness window,
// one of the master's own workers' at once.
TEST(Ledger, ALoneResultIsAcceptedUnverifiedAfterAWindowOrAtOnceFromTheMastersOwn) {
  Pool p(options(1.0));
  const auto first = p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  const Sent to1 = p.one_to(1);
  EXPECT_EQ(p.reply(1, to1.task, truth(to1.task)), Ledger::Verdict::kPending);
  p.now += 999ms;
  p.ledger.check_deadlines(p.now);
  EXPECT_TRUE(p.ledger.complete().empty());
  p.assign();
  EXPECT_TRUE(p.sent_to(1).empty());  // it has given its opinion
  p.now += 1ms;
  p.ledger.check_deadlines(p.now);
  ASSERT_EQ(p.ledger.complete(), std::vector<Ledger::BatchId>{first});
  EXPECT_EQ(p.ledger.take(first, p.now)[0].fitness(), truth(to1.task));
  EXPECT_EQ(p.ledger.stats().verify_skipped, 1u);

  const auto second = p.ledger.submit(tasks(0, 1, 1), 0);
  p.open(2);
  p.ledger.trust(2);
  p.ledger.end(1, Ledger::Ending::kGoodbye, p.now);
  const Sent to2 = p.one_to(2);
  EXPECT_EQ(p.reply(2, to2.task, truth(to2.task)), Ledger::Verdict::kAccepted);
  EXPECT_EQ(p.ledger.complete(), std::vector<Ledger::BatchId>{second});
  EXPECT_EQ(p.ledger.stats().verify_skipped, 2u);
}

TEST(Ledger, AVerifiedTaskWhoseOnlyProvenWorkerHasVotedGoesToANewcomer) {
  // The deadlock fixed in c9b71c9: a second opinion waits for a proven
  // worker only while one that has not given its opinion is there.
  Pool p(options(1.0));
  p.open(1);
  p.ledger.trust(1);  // one of the master's own workers
  p.prove(1, 9);      // alone: its result is accepted unverified
  EXPECT_EQ(p.ledger.stats().verify_skipped, 1u);
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(2);  // a second worker makes verification possible
  p.ledger.end(2, Ledger::Ending::kGoodbye, p.now);
  const Sent to1 = p.one_to(1);
  p.open(3);  // a newcomer, there when the proven worker votes
  EXPECT_EQ(p.reply(1, to1.task, truth(to1.task)), Ledger::Verdict::kPending);
  const Sent to3 = p.one_to(3);
  EXPECT_EQ(p.reply(3, to3.task, truth(to3.task)), Ledger::Verdict::kAccepted);
  EXPECT_EQ(p.ledger.stats().results_verified, 1u);
  EXPECT_EQ(p.ledger.take(batch, p.now)[0].fitness(), 0.0);
}

TEST(Ledger, BusyTimeCountsHeldSlotsNotPrefetchedTasks) {
  Pool p;
  p.open(1, 1);
  p.prove(1, 9);
  const double before = p.ledger.busy_seconds(p.now);
  p.ledger.submit(tasks(0, 0, 2), 0);
  p.assign();
  const auto to1 = p.sent_to(1);
  ASSERT_EQ(to1.size(), 2u);  // one slot, one prefetched
  p.now += 2s;
  EXPECT_DOUBLE_EQ(p.ledger.busy_seconds(p.now) - before, 2.0);
  p.reply(1, to1[0].task, 1.0);
  p.now += 1s;
  p.reply(1, to1[1].task, 1.0);
  p.now += 5s;  // idle
  EXPECT_DOUBLE_EQ(p.ledger.busy_seconds(p.now) - before, 3.0);
}

TEST(Ledger, AnUnreachableSessionEndsAndItsTaskGoesToAnother) {
  Pool p;
  const auto batch = p.ledger.submit(tasks(0, 0, 1), 0);
  p.open(1);
  p.open(2);
  p.unreachable.insert(1);
  p.assign();
  EXPECT_FALSE(p.ledger.has_session(1));
  const auto sent2 = p.sent_to(2);
  ASSERT_EQ(sent2.size(), 1u);
  const Sent& to2 = sent2[0];
  EXPECT_EQ(to2.attempt, 0u);
  p.reply(2, to2.task, 1.0);
  EXPECT_EQ(p.ledger.complete(), (std::vector<Ledger::BatchId>{batch}));
}

// --- Calibration -----------------------------------------------------------

// A calibration check whose right answer is truth(); with its reference
// known (`known`) or to be defined by the first workers.
std::vector<CalibrationCheck> check(bool known) {
  CalibrationCheck c;
  c.task = tasks(0, 0, 1)[0];
  c.task.clear_id();
  if (known)
    c.reference = answer(c.task, truth(c.task));
  return {c};
}

// One bit off: what a worker of another build might compute.
double one_bit_off(double x) {
  return std::nextafter(x, std::numeric_limits<double>::infinity());
}

// The calibration task session `s` was sent (and nothing else).
v1::Task calibration_of(Pool& p, Serial s) {
  p.assign_calibrations();
  const auto out = p.sent_to(s);
  if (out.size() != 1 || out[0].task.id().generation() != kCalibrationGeneration)
    throw std::runtime_error("session " + std::to_string(s) + " got no calibration task");
  return out[0].task;
}

// Sessions 1 and 2, each sent its calibration task.
std::pair<v1::Task, v1::Task> two_calibrating(Pool& p) {
  p.open(1);
  p.open(2);
  const v1::Task c1 = calibration_of(p, 1);
  return {c1, calibration_of(p, 2)};
}

TEST(Ledger, ANewWorkerGetsNoTaskUntilItsCalibrationBitsMatch) {
  Pool p;
  p.ledger.calibrate(check(true), false);
  p.ledger.submit(tasks(0, 0, 4), 0);
  p.open(1);
  p.assign();
  EXPECT_TRUE(p.sent_to(1).empty()) << "a task before calibration";
  EXPECT_TRUE(p.ledger.calibrating(1));
  const v1::Task c = calibration_of(p, 1);
  EXPECT_EQ(c.id().trial(), 1u) << "the id names the session";
  p.assign_calibrations();
  EXPECT_TRUE(p.sent_to(1).empty()) << "a second calibration task while the first is out";
  p.assign();
  EXPECT_TRUE(p.sent_to(1).empty());
  EXPECT_EQ(p.reply(1, c, truth(c)), Ledger::Verdict::kCalibrated);
  EXPECT_EQ(p.ledger.take_admitted(), std::vector<Serial>{1});
  EXPECT_FALSE(p.ledger.calibrating(1));
  // Admitted: then on probation, one task at a time.
  p.assign();
  EXPECT_EQ(p.sent_to(1).size(), 1u);
  EXPECT_EQ(p.ledger.stats().workers_calibrated, 1u);
}

TEST(Ledger, AWorkerWhoseCalibrationIsOneBitOffIsRefusedAndGetsNoTask) {
  Pool p;
  p.ledger.calibrate(check(true), false);
  const auto batch = p.ledger.submit(tasks(0, 0, 3), 0);
  const auto [c1, c2] = two_calibrating(p);
  EXPECT_EQ(p.reply(1, c1, one_bit_off(truth(c1))), Ledger::Verdict::kRefused);
  EXPECT_FALSE(p.ledger.has_session(1));
  const auto drops = p.ledger.take_drops();
  ASSERT_EQ(drops.size(), 1u);
  EXPECT_TRUE(drops[0].calibration);
  EXPECT_NE(drops[0].why.find("fitness"), std::string::npos) << drops[0].why;
  EXPECT_EQ(p.reply(2, c2, truth(c2)), Ledger::Verdict::kCalibrated);
  std::set<Serial> workers;
  p.serve([&](Serial s, const v1::Task& t) {
    workers.insert(s);
    return truth(t);
  });
  EXPECT_EQ(workers, std::set<Serial>{2});
  EXPECT_EQ(p.ledger.complete(), std::vector<Ledger::BatchId>{batch});
  EXPECT_EQ(p.ledger.stats().workers_refused, 1u);
}

TEST(Ledger, TheFirstTrustedWorkersAnswerDefinesTheReference) {
  Pool p;
  p.ledger.calibrate(check(false), false);
  p.open(1);
  p.open(2);
  p.ledger.trust(2);
  const v1::Task c1 = calibration_of(p, 1);
  const v1::Task c2 = calibration_of(p, 2);
  // A stranger answers first, one bit off: it waits for a second opinion.
  EXPECT_EQ(p.reply(1, c1, one_bit_off(truth(c1))), Ledger::Verdict::kPending);
  EXPECT_TRUE(p.ledger.take_new_references().empty());
  EXPECT_EQ(p.reply(2, c2, truth(c2)), Ledger::Verdict::kCalibrated);
  const auto refs = p.ledger.take_new_references();
  ASSERT_EQ(refs.size(), 1u);
  EXPECT_EQ(refs[0].session, 2u);
  EXPECT_EQ(refs[0].result.fitness(), truth(c2));
  EXPECT_FALSE(p.ledger.has_session(1)) << "the stranger's other bits are refused";
  EXPECT_EQ(p.ledger.take_admitted(), std::vector<Serial>{2});
  // A later worker is checked against the trusted worker's bits.
  p.open(3);
  const v1::Task c3 = calibration_of(p, 3);
  EXPECT_EQ(p.reply(3, c3, truth(c3)), Ledger::Verdict::kCalibrated);
}

TEST(Ledger, WithoutATrustedWorkerTwoAgreeingAnswersOrALoneOneAfterAWindowDefineIt) {
  {
    Pool p;
    p.ledger.calibrate(check(false), false);
    for (Serial s : {1, 2, 3})
      p.open(s);
    const v1::Task c1 = calibration_of(p, 1);
    const v1::Task c2 = calibration_of(p, 2);
    const v1::Task c3 = calibration_of(p, 3);
    // The odd one out answers first; the two that agree decide.
    EXPECT_EQ(p.reply(1, c1, one_bit_off(truth(c1))), Ledger::Verdict::kPending);
    EXPECT_EQ(p.reply(2, c2, truth(c2)), Ledger::Verdict::kPending);
    EXPECT_EQ(p.reply(3, c3, truth(c3)), Ledger::Verdict::kCalibrated);
    EXPECT_FALSE(p.ledger.has_session(1));
    EXPECT_EQ(p.ledger.take_admitted(), (std::vector<Serial>{2, 3}));
  }
  {
    Pool p;
    p.ledger.calibrate(check(false), false);
    p.open(1);
    p.open(2);  // answers nothing
    const v1::Task c1 = calibration_of(p, 1);
    EXPECT_EQ(p.reply(1, c1, truth(c1)), Ledger::Verdict::kPending);
    p.now += 999ms;
    p.ledger.check_calibrations(p.now);
    EXPECT_TRUE(p.ledger.calibrating(1)) << "settled before the liveness window";
    p.now += 1ms;
    p.ledger.check_calibrations(p.now);
    EXPECT_EQ(p.ledger.take_admitted(), std::vector<Serial>{1}) << "a lone answer";
  }
  {
    Pool p;  // a pool of one: nobody to wait for
    p.ledger.calibrate(check(false), false);
    p.open(1);
    const v1::Task c1 = calibration_of(p, 1);
    EXPECT_EQ(p.reply(1, c1, truth(c1)), Ledger::Verdict::kCalibrated);
  }
  {
    Pool p;  // the master has workers of its own: only they define it
    p.ledger.calibrate(check(false), true);
    const auto [c1, c2] = two_calibrating(p);
    EXPECT_EQ(p.reply(1, c1, truth(c1)), Ledger::Verdict::kPending);
    EXPECT_EQ(p.reply(2, c2, truth(c2)), Ledger::Verdict::kPending);
    p.now += 10s;
    p.ledger.check_calibrations(p.now);
    EXPECT_TRUE(p.ledger.calibrating(1));
    EXPECT_TRUE(p.ledger.calibrating(2));
    p.open(3);
    p.ledger.trust(3);
    const v1::Task c3 = calibration_of(p, 3);
    EXPECT_EQ(p.reply(3, c3, truth(c3)), Ledger::Verdict::kCalibrated);
    EXPECT_EQ(p.ledger.take_admitted(), (std::vector<Serial>{1, 2, 3}));
  }
}

TEST(Ledger, CalibrationResultsNotGivenOrGivenTwiceChangeNothing) {
  Pool p;
  p.ledger.calibrate(check(true), false);
  const auto [c1, c2] = two_calibrating(p);
  // Session 1 answers session 2's calibration task, and one never issued.
  EXPECT_EQ(p.reply(1, c2, truth(c2)), Ledger::Verdict::kNotHolder);
  v1::Task other = c1;
  other.mutable_id()->set_individual(7);
  EXPECT_EQ(p.reply(1, other, truth(c1)), Ledger::Verdict::kNotHolder);
  EXPECT_TRUE(p.ledger.calibrating(1));
  EXPECT_TRUE(p.ledger.calibrating(2));
  EXPECT_EQ(p.reply(1, c1, truth(c1)), Ledger::Verdict::kCalibrated);
  // Twice, even with other bits: the first answer stands.
  EXPECT_EQ(p.reply(1, c1, truth(c1)), Ledger::Verdict::kDuplicate);
  EXPECT_EQ(p.reply(1, c1, one_bit_off(truth(c1))), Ledger::Verdict::kDuplicate);
  EXPECT_TRUE(p.ledger.has_session(1));
  EXPECT_TRUE(p.ledger.take_drops().empty());
  EXPECT_EQ(p.reply(2, c2, truth(c2)), Ledger::Verdict::kCalibrated);
}

TEST(Ledger, AWorkerThatDoesNotAnswerItsCalibrationOrFailsItIsRefused) {
  Pool p;
  p.ledger.calibrate(check(true), false);
  const auto batch = p.ledger.submit(tasks(0, 0, 2), 0);
  p.open(1);
  p.open(2);
  p.open(3);
  const auto sent_at = p.now;
  const v1::Task c2 = calibration_of(p, 2);
  const v1::Task c3 = calibration_of(p, 3);
  (void)calibration_of(p, 1);  // never answered
  EXPECT_EQ(p.reply(2, c2, truth(c2)), Ledger::Verdict::kCalibrated);
  v1::Result error = answer(c3, 0.0);
  error.set_outcome(v1::OUTCOME_INTERNAL_ERROR);
  error.clear_metrics();
  error.set_error("cannot build the robot");
  EXPECT_EQ(p.ledger.result(3, error, p.now), Ledger::Verdict::kWorkerError);
  EXPECT_FALSE(p.ledger.has_session(3));
  p.serve([](Serial, const v1::Task& t) { return truth(t); });
  EXPECT_EQ(p.ledger.complete(), std::vector<Ledger::BatchId>{batch}) << "the run waited";
  // The task deadline, as for any task.
  p.now = sent_at + p.ledger.task_deadline() - 1ms;
  p.ledger.check_calibrations(p.now);
  EXPECT_TRUE(p.ledger.has_session(1));
  p.now += 1ms;
  p.ledger.check_calibrations(p.now);
  EXPECT_FALSE(p.ledger.has_session(1));
  std::vector<std::string> why;
  for (const auto& d : p.ledger.take_drops())
    why.push_back(d.why);
  ASSERT_EQ(why.size(), 2u);
  EXPECT_NE(why[0].find("internal error"), std::string::npos) << why[0];
  EXPECT_NE(why[1].find("no answer"), std::string::npos) << why[1];
}

TEST(Ledger, AWorkerThatLeavesBeforeTheReferenceIsSettledDoesNotDefineIt) {
  Pool p;
  p.ledger.calibrate(check(false), false);
  const auto [c1, c2] = two_calibrating(p);
  EXPECT_EQ(p.reply(1, c1, one_bit_off(truth(c1))), Ledger::Verdict::kPending);
  p.ledger.end(1, Ledger::Ending::kGoodbye, p.now);
  p.now += 500ms;
  p.ledger.check_calibrations(p.now);
  EXPECT_TRUE(p.ledger.take_new_references().empty());
  EXPECT_EQ(p.reply(2, c2, truth(c2)), Ledger::Verdict::kCalibrated) << "alone now";
  const auto refs = p.ledger.take_new_references();
  ASSERT_EQ(refs.size(), 1u);
  EXPECT_EQ(refs[0].result.fitness(), truth(c2));
}

TEST(Ledger, ACalibrationTaskThatKillsItsWorkersIsAbandonedAndTheRunGoesOn) {
  Pool p;  // max_attempts 3
  p.ledger.calibrate(check(true), false);
  const auto batch = p.ledger.submit(tasks(0, 0, 2), 0);
  for (Serial s : {1, 2, 3}) {
    p.open(s);
    (void)calibration_of(p, s);
    // A goodbye, or silence, is no death: not charged.
    p.ledger.end(s, s == 1 ? Ledger::Ending::kGoodbye : Ledger::Ending::kDied, p.now);
  }
  p.open(4);
  (void)calibration_of(p, 4);
  p.ledger.end(4, Ledger::Ending::kSilent, p.now);
  p.open(6);
  (void)calibration_of(p, 6);
  p.ledger.end(6, Ledger::Ending::kDied, p.now);  // the third death
  p.open(5);
  p.assign_calibrations();
  EXPECT_TRUE(p.sent_to(5).empty()) << "sent the abandoned calibration task";
  EXPECT_EQ(p.ledger.take_admitted(), std::vector<Serial>{5});
  p.serve([](Serial, const v1::Task& t) { return truth(t); });
  EXPECT_EQ(p.ledger.complete(), std::vector<Ledger::BatchId>{batch});
}

}  // namespace
}  // namespace sinew::master
