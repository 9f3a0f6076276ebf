// Fault injection with real processes on loopback: workers killed at random
// moments, frozen mid-task, and genomes that crash or hang their worker every time.
// A run's outputs must not change, and no evaluation may be lost.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <thread>

#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

// Short runs with fast heartbeats, so dead workers are noticed in 0.5 s.
std::vector<std::string> run_args(const fs::path& out, int workers, int generations = 6,
                                  std::vector<std::string> extra = {}) {
  extra.insert(extra.begin(), {"--set", "dispatch.min_task_deadline_ms=2000"});
  return quick_run(out, generations, workers, extra);
}

// Random kills are not poison genomes: a task whose worker dies
// max_attempts times is scored failed (tested on its own below), and on a
// slow or loaded machine the kills below can hit one task three times.
// Give every task room for that.
const std::vector<std::string> kRoomForKills = {"--set", "dispatch.max_attempts=100"};

// The same, for a NEAT hybrid run (the chapter 7 hexapod, SC).
std::vector<std::string> neat_run_args(const fs::path& out, int workers) {
  auto a = run_args(out, workers, 6, kRoomForKills);
  a[2] = (source_dir() / "configs" / "chapter7" / "hexapod_sc.yaml").string();
  a[6] = "neat.population=24";
  return a;
}

// A master that waits for external workers on loopback, and one
// `sinew-worker --processes N` serving it; their logs go in `dir`.
std::pair<std::unique_ptr<Background>, std::unique_ptr<Background>> master_and_supervisor(
    const fs::path& dir, std::vector<std::string> master_args, int processes) {
  const std::string endpoint = loopback_endpoint(7 + processes);
  master_args.insert(master_args.end(), {"--bind", endpoint});
  auto master = std::make_unique<Background>(master_args, dir / "master.log");
  auto supervisor = std::make_unique<Background>(
      std::vector<std::string>{worker(), "--connect", endpoint, "--processes",
                               std::to_string(processes), "--id", "box"},
      dir / "supervisor.log");
  return {std::move(master), std::move(supervisor)};
}

int column_sum(const fs::path& csv, const std::string& column) {
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  int index = 0;
  for (std::size_t start = 0, comma;; start = comma + 1, ++index) {
    comma = header.find(',', start);
    if (header.substr(start, comma - start) == column)
      break;
    if (comma == std::string::npos)
      return -1;
  }
  int sum = 0;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    for (int i = 0; i <= index; ++i)
      std::getline(row, cell, ',');
    sum += std::stoi(cell);
  }
  return sum;
}

void kill_workers_at_random(
    const std::string& name,
    const std::function<std::vector<std::string>(const fs::path&, int)>& args) {
  const fs::path dir = scratch_dir(name);
  const auto reference = run_program(args(dir / "reference", 2));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;

  Background master(args(dir / "killed", 2), dir / "master.log");
  std::mt19937 rng(12345);
  int kills = 0;
  int code = -1;
  while ((code = master.wait(std::chrono::milliseconds(100 + rng() % 300))) == -1) {
    const auto workers = children_of(master.pid());
    if (!workers.empty()) {
      ::kill(workers[rng() % workers.size()], SIGKILL);
      ++kills;
    }
  }
  EXPECT_EQ(code, 0) << read_file(dir / "master.log");
  EXPECT_GE(kills, 3);
  expect_same_outputs(dir / "reference", dir / "killed");
  EXPECT_THAT(read_file(dir / "killed" / "log.txt"), HasSubstr("starting it again"));
  std::cout << "[ faults ] " << kills << " workers killed, outputs identical\n";
}

TEST(Faults, WorkersKilledAtRandomMomentsChangeNothing) {
  kill_workers_at_random("sigkill-workers", [](const fs::path& out, int w) {
    return run_args(out, w, 6, kRoomForKills);
  });
}

TEST(Faults, WorkersKilledDuringANeatHybridRunChangeNothing) {
  kill_workers_at_random("sigkill-neat", neat_run_args);
}

TEST(Faults, FrozenWorkerIsNotWaitedFor) {
  const fs::path dir = scratch_dir("sigstop");
  const auto reference = run_program(run_args(dir / "reference", 1));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;

  const std::string endpoint = loopback_endpoint(0);
  auto args = run_args(dir / "frozen", 0);
  args.insert(args.end(), {"--bind", endpoint});
  Background master(args, dir / "master.log");
  Background a({worker(), "--connect", endpoint, "--id", "a"}, dir / "a.log");
  Background b({worker(), "--connect", endpoint, "--id", "b"}, dir / "b.log");
  // Freeze one worker in the middle of the run, task in hand.
  while (!fs::exists(dir / "frozen" / "generations.csv") ||
         read_file(dir / "frozen" / "generations.csv").find("\n1,") == std::string::npos) {
    std::this_thread::sleep_for(5ms);
  }
  a.signal(SIGSTOP);
  EXPECT_EQ(master.wait(60s), 0) << read_file(dir / "master.log");
  expect_same_outputs(dir / "reference", dir / "frozen");
  EXPECT_THAT(read_file(dir / "frozen" / "log.txt"), HasSubstr("worker a left"));
  a.signal(SIGCONT);
  a.signal(SIGTERM);
  b.signal(SIGTERM);
  EXPECT_EQ(a.wait(10s), 0);
  EXPECT_EQ(b.wait(10s), 0);
}

TEST(Faults, StoppedLocalWorkerIsReplaced) {
  const fs::path dir = scratch_dir("stopped-local");
  const auto reference = run_program(run_args(dir / "reference", 1));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  // The run's one local worker stops (SIGSTOP) in the middle of the run: it
  // uses no CPU time, so its own watchdog cannot end it. The master, finding
  // it silent past its liveness, kills it, and a fresh one finishes the run.
  Background master(run_args(dir / "run", 1), dir / "master.log");
  while (!fs::exists(dir / "run" / "generations.csv") ||
         read_file(dir / "run" / "generations.csv").find("\n1,") == std::string::npos) {
    std::this_thread::sleep_for(5ms);
  }
  const auto local = children_of(master.pid());
  ASSERT_EQ(local.size(), 1u);
  ::kill(local[0], SIGSTOP);
  ASSERT_EQ(master.wait(60s), 0) << read_file(dir / "master.log");
  expect_same_outputs(dir / "reference", dir / "run");
  EXPECT_THAT(
      read_file(dir / "run" / "log.txt"),
      HasSubstr("(pid " + std::to_string(local[0]) + ") is silent past its liveness; killing it"));
}

TEST(Faults, GenomeThatCrashesItsWorkerIsScoredFailedAndTheRunGoesOn) {
  const fs::path dir = scratch_dir("crash-genome");
  // First genes are uniform in [-1, 1]: about one in ten genomes kills its worker.
  const std::vector<std::string> crash = {"--set", "scenario.fault_injection.crash_worker=true",
                                          "--set", "scenario.fault_injection.crash_gene_above=0.8"};
  const auto two = run_program(run_args(dir / "two", 2, 3, crash));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const int failed = column_sum(dir / "two" / "generations.csv", "failed");
  EXPECT_GE(failed, 1);
  const std::string failures = read_file(dir / "two" / "failures.csv");
  EXPECT_THAT(failures, HasSubstr("gave up after 3 attempts"));
  EXPECT_EQ(static_cast<int>(std::count(failures.begin(), failures.end(), '\n')) - 1, failed);
  // Deterministic all the same: one worker gives the same outputs.
  const auto one = run_program(run_args(dir / "one", 1, 3, crash));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  expect_same_outputs(dir / "one", dir / "two");
  std::cout << "[ faults ] " << failed << " evaluations scored failed after crashing workers\n";
}

TEST(Faults, GenomeThatHangsItsWorkerIsScoredFailedAndTheRunGoesOn) {
  const fs::path dir = scratch_dir("hang-genome");
  // Two genomes of the first generation never finish their evaluation; an
  // evaluation may use 0.6 s of CPU time here.
  const std::vector<std::string> hang = {"--set", "scenario.fault_injection.hang_worker=true",
                                         "--set", "scenario.fault_injection.crash_gene_above=0.85",
                                         "--set", "dispatch.evaluation_cpu_limit_ms=600"};
  // `sinew run`'s one local worker: its watchdog abandons the hung
  // evaluation (telling the master which task it was) and ends the process,
  // and the master starts another.
  const auto local = run_program(run_args(dir / "local", 1, 1, hang), std::chrono::seconds(120));
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const int failed = column_sum(dir / "local" / "generations.csv", "failed");
  EXPECT_EQ(failed, 2);
  EXPECT_EQ(csv_rows(dir / "local" / "failures.csv"), failed);
  EXPECT_THAT(read_file(dir / "local" / "failures.csv"),
              HasSubstr("gave up after 3 attempts; last: its evaluation used more CPU time than "
                        "dispatch.evaluation_cpu_limit_ms"));
  EXPECT_THAT(read_file(dir / "local" / "log.txt"),
              HasSubstr("local worker 0 exited with status 3; starting it again"));
  // A worker elsewhere, the same way under its supervisor.
  auto [master, supervisor] = master_and_supervisor(dir, run_args(dir / "external", 0, 1, hang), 1);
  ASSERT_EQ(master->wait(120s), 0) << read_file(dir / "master.log");
  expect_same_outputs(dir / "local", dir / "external");
  const std::string log = read_file(dir / "supervisor.log");
  EXPECT_THAT(log, HasSubstr("more than its limit (dispatch.evaluation_cpu_limit_ms = 600); this "
                             "process stops"));
  EXPECT_THAT(log, HasSubstr("evaluation process 0 exited with status 3; starting it again"));
  supervisor->signal(SIGTERM);
  EXPECT_EQ(supervisor->wait(10s), 0) << log;
}

TEST(Faults, ARunWhoseEvaluationsAllFailStopsWithAnError) {
  const fs::path dir = scratch_dir("all-fail");
  // Every genome kills its worker: each task gives up after 3 attempts.
  const auto r = run_program(
      run_args(dir / "run", 2, 3,
               {"--set", "ga.population=6", "--set", "scenario.fault_injection.crash_worker=true",
                "--set", "scenario.fault_injection.crash_gene_above=-2"}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("sinew: generation 0: every evaluation failed, so the run stops"));
  EXPECT_THAT(r.err, HasSubstr("failures.csv"));
  EXPECT_EQ(csv_rows(dir / "run" / "failures.csv"), 6);
  EXPECT_EQ(csv_rows(dir / "run" / "generations.csv"), 0);  // nothing was selected from it
}

TEST(Faults, OneWorkerCommandRunsSeveralProcessesAndRestartsCrashedOnes) {
  const fs::path dir = scratch_dir("processes");
  const std::vector<std::string> crash = {"--set", "scenario.fault_injection.crash_worker=true",
                                          "--set", "scenario.fault_injection.crash_gene_above=0.8"};
  const auto reference = run_program(run_args(dir / "reference", 1, 3, crash));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;

  auto args = run_args(dir / "supervised", 0, 3, crash);
  auto [master, supervisor] = master_and_supervisor(dir, args, 2);
  ASSERT_EQ(master->wait(120s), 0) << read_file(dir / "master.log");
  expect_same_outputs(dir / "reference", dir / "supervised");
  EXPECT_THAT(read_file(dir / "supervisor.log"), HasSubstr("starting it again"));
  EXPECT_THAT(read_file(dir / "supervised" / "log.txt"), HasSubstr("worker box/1 joined"));
  // Both evaluation processes are up again (a restart takes 0.1 s).
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (children_of(supervisor->pid()).size() != 2 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(children_of(supervisor->pid()).size(), 2u);
  supervisor->signal(SIGTERM);
  EXPECT_EQ(supervisor->wait(10s), 0) << read_file(dir / "supervisor.log");
}

TEST(Faults, OneSupervisedProcessIsStartedAgainAfterACrash) {
  // `sinew-worker --processes 1`, as each docker-compose worker runs: a
  // genome that crashes the one evaluation process does not end the worker.
  const fs::path dir = scratch_dir("one-process");
  const std::vector<std::string> crash = {"--set", "scenario.fault_injection.crash_worker=true",
                                          "--set",
                                          "scenario.fault_injection.crash_gene_above=0.85"};
  auto [master, supervisor] = master_and_supervisor(dir, run_args(dir / "run", 0, 1, crash), 1);
  ASSERT_EQ(master->wait(120s), 0) << read_file(dir / "master.log");
  EXPECT_EQ(csv_rows(dir / "run" / "failures.csv"), 2);
  const std::string log = read_file(dir / "supervisor.log");
  EXPECT_THAT(log, HasSubstr("supervising 1 evaluation process\n"));
  EXPECT_THAT(log, HasSubstr("evaluation process 0 killed by signal 6; starting it again"));
  supervisor->signal(SIGTERM);
  EXPECT_EQ(supervisor->wait(10s), 0) << log;
}

}  // namespace
}  // namespace sinew::test
