// Whole runs with real processes on loopback: the sinew master, sinew-worker
// processes and sinew-eval, as a user starts them.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <charconv>
#include <fstream>
#include <thread>

#include "sinew/v1/wire.pb.h"
#include "support/Champions.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

// Three short generations of the quick-start experiment.
std::vector<std::string> short_run(const fs::path& out, int workers) {
  return {sinew(),
          "run",
          quickstart(),
          "--generations",
          "3",
          "--set",
          "ga.population=16",
          "--workers",
          std::to_string(workers),
          "--out",
          out.string(),
          "--quiet"};
}

TEST(Run, TwoWorkersGiveByteIdenticalOutputsToOneWorker) {
  const fs::path dir = scratch_dir("two-vs-one");
  const auto one = run_program(short_run(dir / "one", 1));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = run_program(short_run(dir / "two", 2));
  ASSERT_EQ(two.exit_code, 0) << two.err;

  EXPECT_EQ(csv_rows(dir / "one" / "generations.csv"), 3);
  EXPECT_TRUE(fs::exists(dir / "one" / "champions" / "gen_00002.json"));
  EXPECT_EQ(expect_same_outputs(dir / "one", dir / "two"), 2 + 4);  // 3 generations + best
  // The run did real work: somebody walked.
  EXPECT_GT(read_champion(dir / "one" / "champions" / "best.json").fitness(), 0.0);
  EXPECT_THAT(one.out, HasSubstr("results: " + (dir / "one").string()));
  // Timing-dependent facts live apart from the compared outputs.
  EXPECT_EQ(csv_rows(dir / "two" / "timings.csv"), 3);
  EXPECT_TRUE(fs::exists(dir / "two" / "log.txt"));
}

TEST(Run, ExternalWorkersJoinAMasterThatWaits) {
  const fs::path dir = scratch_dir("external");
  const auto reference = run_program(short_run(dir / "local", 1));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;

  const std::string endpoint = loopback_endpoint(__LINE__);
  auto args = short_run(dir / "remote", 0);
  args.insert(args.end(), {"--bind", endpoint});
  Background master(args, dir / "master.log");
  std::this_thread::sleep_for(300ms);
  Background w1({worker(), "--connect", endpoint, "--id", "ext-1"}, dir / "w1.log");
  Background w2({worker(), "--connect", endpoint, "--id", "ext-2"}, dir / "w2.log");
  ASSERT_EQ(master.wait(120s), 0) << read_file(dir / "master.log");
  expect_same_outputs(dir / "local", dir / "remote");

  // Workers outlive a run (they wait for the next master) and stop cleanly.
  w1.signal(SIGTERM);
  w2.signal(SIGTERM);
  EXPECT_EQ(w1.wait(10s), 0) << read_file(dir / "w1.log");
  EXPECT_EQ(w2.wait(10s), 0) << read_file(dir / "w2.log");
}

TEST(Run, WorkersStartedBeforeTheirMasterJoinItOnce) {
  const fs::path dir = scratch_dir("early-worker");
  const std::string endpoint = loopback_endpoint(__LINE__);
  Background w1({worker(), "--connect", endpoint, "--id", "early-1"}, dir / "w1.log");
  Background w2({worker(), "--connect", endpoint, "--id", "early-2"}, dir / "w2.log");
  // Past two heartbeat intervals of waiting: each used to queue a hello,
  // and every hello joined the master afresh.
  std::this_thread::sleep_for(2500ms);
  auto args = short_run(dir / "run", 0);
  args.insert(args.end(), {"--bind", endpoint});
  const auto run = run_program(args, 120s);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(csv_rows(dir / "run" / "generations.csv"), 3);
  const std::string log = read_file(dir / "run" / "log.txt");
  EXPECT_THAT(log, HasSubstr(", 2 workers joined"));
  EXPECT_EQ(log.find("said hello again"), std::string::npos) << log;
  for (const char* id : {"worker early-1 joined", "worker early-2 joined"}) {
    ASSERT_NE(log.find(id), std::string::npos) << log;
    EXPECT_EQ(log.find(id), log.rfind(id)) << id << " more than once:\n" << log;
  }
}

TEST(Run, TheLogNumbersGenerationsAsTheFilesDo) {
  const fs::path dir = scratch_dir("numbering");
  const auto r = run_program({sinew(), "run", quickstart(), "--generations", "2", "--set",
                              "ga.population=8", "--set", "scenario.duration=0.5", "--workers", "1",
                              "--out", (dir / "run").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Generation 0 is gen_00000.json and row 0 of generations.csv; the log
  // says "gen 0 (1/2)", then "gen 1 (2/2)".
  const std::string log = read_file(dir / "run" / "log.txt");
  EXPECT_THAT(log, HasSubstr("gen 0 (1/2)"));
  EXPECT_THAT(log, HasSubstr("gen 1 (2/2)"));
  EXPECT_EQ(log.find("gen 2"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(dir / "run" / "champions" / "gen_00001.json"));
  EXPECT_FALSE(fs::exists(dir / "run" / "champions" / "gen_00002.json"));
}

TEST(Run, ChampionReEvaluatesToItsRecordedFitness) {
  const fs::path dir = scratch_dir("champion");
  ASSERT_EQ(run_program(short_run(dir / "run", 2)).exit_code, 0);
  const fs::path best = dir / "run" / "champions" / "best.json";
  const auto record = read_champion(best);
  const auto eval = run_program({evaluator(), "--config", (dir / "run" / "config.yaml").string(),
                                 "--champion", best.string()});
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_EQ(printed_fitness(eval.out), record.fitness()) << eval.out;
}

TEST(Run, ConfigErrorsExitWithCode2AndWriteNothing) {
  const fs::path dir = scratch_dir("bad-config");
  const fs::path bad = dir / "bad.yaml";
  std::ofstream(bad) << "ga:\n  populaton: 10\n";
  const auto r = run_program({sinew(), "run", bad.string(), "--out", (dir / "run").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "sinew: " + bad.string() +
                       ": ga.populaton: unknown key; did you mean ga.population?\n");
  EXPECT_FALSE(fs::exists(dir / "run"));

  const auto missing = run_program({sinew(), "run", (dir / "nope.yaml").string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("nope.yaml: cannot open the config file"));

  const auto range = run_program({sinew(), "run", quickstart(), "--set", "ga.mutation_rate=2",
                                  "--out", (dir / "run").string()});
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_THAT(range.err, HasSubstr("ga.mutation_rate: 2 is above the maximum 1"));
  EXPECT_FALSE(fs::exists(dir / "run"));
}

TEST(Run, EndpointsThatCannotWorkAreUsageErrors) {
  const fs::path dir = scratch_dir("bad-endpoint");
  const auto bind = run_program(
      {sinew(), "run", quickstart(), "--bind", "127.0.0.1:5555", "--out", (dir / "run").string()});
  EXPECT_EQ(bind.exit_code, 2);
  EXPECT_THAT(bind.err, HasSubstr("--bind: not a ZeroMQ endpoint; expected tcp://ADDRESS:PORT"));
  EXPECT_FALSE(fs::exists(dir / "run"));
  // A worker told a port that cannot exist says so, rather than retrying for ever.
  const auto connect = run_program({worker(), "--connect", "tcp://127.0.0.1:99999"});
  EXPECT_EQ(connect.exit_code, 2);
  EXPECT_THAT(connect.err, HasSubstr("--connect: port '99999' is not a number from 1 to 65535"));
}

TEST(Run, AnExistingRunIsNeverOverwritten) {
  const fs::path dir = scratch_dir("no-overwrite");
  ASSERT_EQ(run_program(short_run(dir / "run", 1)).exit_code, 0);
  const std::string before = read_file(dir / "run" / "generations.csv");
  const auto again = run_program(short_run(dir / "run", 1));
  EXPECT_NE(again.exit_code, 0);
  EXPECT_THAT(again.err, HasSubstr("already holds a run"));
  EXPECT_EQ(read_file(dir / "run" / "generations.csv"), before);
}

TEST(Run, WorkerOfAnotherProtocolVersionIsRejectedAndExitsNonZero) {
  const fs::path dir = scratch_dir("version");
  const std::string endpoint = loopback_endpoint(__LINE__);
  auto args = short_run(dir / "run", 0);
  args.insert(args.end(), {"--bind", endpoint});
  Background master(args, dir / "master.log");
  std::this_thread::sleep_for(300ms);
  const auto w = run_program({worker(), "--connect", endpoint, "--protocol-version", "9"}, 30s);
  EXPECT_EQ(w.exit_code, 1);
  EXPECT_THAT(w.err, HasSubstr("rejected by the master"));
  EXPECT_THAT(w.err, HasSubstr("protocol version 9"));
  master.signal(SIGINT);
  EXPECT_EQ(master.wait(10s), 130);
}

TEST(Run, HelpExplainsTheCommands) {
  const auto help = run_program({sinew(), "run", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("--workers"));
  EXPECT_THAT(help.out, HasSubstr("--bind"));
  const auto whelp = run_program({worker(), "--help"});
  EXPECT_EQ(whelp.exit_code, 0);
  EXPECT_THAT(whelp.out, HasSubstr("--connect"));
  const auto none = run_program({worker()});
  EXPECT_EQ(none.exit_code, 2);
}

}  // namespace
}  // namespace sinew::test
