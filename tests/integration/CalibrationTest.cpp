// Workers that prove they compute the same bits (docs/reliability.md,
// "Determinism across machines"): before its first task a worker evaluates
// the run's calibration task, and one whose bits differ is refused for the
// run. Real processes: the master, its local worker (whose bits are the
// reference) and external workers made to differ with test-only flags.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <thread>

#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;

std::vector<std::string> run_args(const fs::path& out, int workers,
                                  const std::vector<std::string>& extra = {}) {
  return quick_run(out, 4, workers, extra);
}

// The lines of `text` that contain `what`.
std::vector<std::string> lines_with(const std::string& text, const std::string& what) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string line = text.substr(start, end - start);
    if (line.find(what) != std::string::npos)
      out.push_back(line);
    start = end + 1;
  }
  return out;
}

TEST(Calibration, AWorkerOneBitOffIsRefusedAndOneOfAnotherBuildWithTheSameBitsIsAdmitted) {
  const fs::path dir = scratch_dir("calibration");
  const auto reference = run_program(run_args(dir / "reference", 2));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;

  const std::string endpoint = loopback_endpoint(71);
  auto args = run_args(dir / "mixed", 1, {"--bind", endpoint, "--log-level", "debug"});
  Background master(args, dir / "master.log");
  // Every fitness it computes is one bit off, as a worker with another
  // libm or other compiler flags might compute.
  Background odd({worker(), "--connect", endpoint, "--id", "odd", "--test-flip-fitness-bit"},
                 dir / "odd.log");
  // Claims another compiler, but computes this build's bits.
  Background other({worker(), "--connect", endpoint, "--id", "other", "--test-fingerprint",
                    "compiler=gcc 0.0-test"},
                   dir / "other.log");
  EXPECT_EQ(odd.wait(60s), 1) << "the odd worker was not refused for good\n"
                              << read_file(dir / "odd.log");
  ASSERT_EQ(master.wait(120s), 0) << read_file(dir / "master.log");
  expect_same_outputs(dir / "reference", dir / "mixed");

  const std::string log = read_file(dir / "mixed" / "log.txt");
  // One line names the worker, what differs in its bits, and its build
  // against the reference's (here the same: only the bits tell).
  const auto refused = lines_with(log, "refused for the rest of the run");
  ASSERT_EQ(refused.size(), 1u) << log;
  EXPECT_THAT(refused[0], HasSubstr("worker odd (host "));
  EXPECT_THAT(refused[0], HasSubstr("it sent a calibration result with fitness"));
  EXPECT_THAT(refused[0], HasSubstr("its build fingerprint equals the reference worker"));
  EXPECT_THAT(read_file(dir / "odd.log"), HasSubstr("refused for the rest of this run"));
  // The other build: admitted, with a warning naming the field.
  const auto admitted = lines_with(log, "computes the reference's bits and is admitted");
  ASSERT_EQ(admitted.size(), 1u) << log;
  EXPECT_THAT(admitted[0], HasSubstr("worker other (host "));
  EXPECT_THAT(admitted[0], HasSubstr("its build differs from the reference worker"));
  EXPECT_THAT(admitted[0], HasSubstr("compiler (gcc 0.0-test vs "));
  EXPECT_THAT(log, HasSubstr("2 workers calibrated, 1 refused"));
  // The reference is recorded in the run directory, from the local worker.
  const std::string recorded = read_file(dir / "mixed" / "calibration.json");
  EXPECT_THAT(recorded, HasSubstr("\"worker_id\""));
  EXPECT_THAT(recorded, Not(HasSubstr("\"odd\"")));
  EXPECT_THAT(recorded, Not(HasSubstr("\"other\"")));
  // The admitted worker is still serving (waiting for the next master).
  other.signal(SIGTERM);
  EXPECT_EQ(other.wait(10s), 0) << read_file(dir / "other.log");
}

TEST(Calibration, AResumedRunChecksNewWorkersAgainstTheRecordedBits) {
  const fs::path dir = scratch_dir("calibration-resume");
  const fs::path run = dir / "run";
  const auto first = run_program(run_args(run, 1));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::string recorded = read_file(run / "calibration.json");
  ASSERT_THAT(recorded, HasSubstr("fitness"));
  // Extended after a restart: the workers are checked against the file.
  const auto more = run_program({sinew(), "run", "--resume", run.string(), "--generations", "5",
                                 "--workers", "1", "--quiet"});
  ASSERT_EQ(more.exit_code, 0) << more.err;
  const std::string log = read_file(run / "log.txt");
  EXPECT_THAT(log, HasSubstr("the reference bits are those recorded in"));
  EXPECT_EQ(read_file(run / "calibration.json"), recorded) << "the reference was redefined";
}

TEST(Calibration, RecordedBitsOfAnotherBuildStopTheRunWithWhatToDo) {
  const fs::path dir = scratch_dir("calibration-other-build");
  const fs::path run = dir / "run";
  ASSERT_EQ(run_program(run_args(run, 1)).exit_code, 0);
  // The bits another build recorded: the same task, another fitness.
  std::string recorded = read_file(run / "calibration.json");
  const auto at = recorded.find("\"fitness\": ");
  ASSERT_NE(at, std::string::npos);
  const auto end = recorded.find_first_of(",\n", at);
  recorded.replace(at, end - at, "\"fitness\": 0.5");
  std::ofstream(run / "calibration.json", std::ios::binary) << recorded;
  const std::string rows = read_file(run / "generations.csv");

  const auto more = run_program(
      {sinew(), "run", "--resume", run.string(), "--generations", "6", "--workers", "1", "--quiet"},
      std::chrono::seconds(60));
  EXPECT_EQ(more.exit_code, 1) << "the master's own workers would be refused for ever";
  EXPECT_THAT(more.err, HasSubstr("this master's own worker"));
  EXPECT_THAT(more.err, HasSubstr("remove calibration.json to take this build's bits"));
  EXPECT_EQ(read_file(run / "generations.csv"), rows);
}

TEST(Calibration, ChangesNoOutputOfTheRun) {
  // Its task draws from a stream of its own and its result enters nothing:
  // a run with calibration off has the same generations and champions.
  const fs::path dir = scratch_dir("calibration-off");
  const auto on = run_program(run_args(dir / "on", 1));
  ASSERT_EQ(on.exit_code, 0) << on.err;
  const auto off = run_program(run_args(dir / "off", 1, {"--set", "dispatch.calibrate=false"}));
  ASSERT_EQ(off.exit_code, 0) << off.err;
  EXPECT_TRUE(fs::exists(dir / "on" / "calibration.json"));
  EXPECT_FALSE(fs::exists(dir / "off" / "calibration.json"));
  EXPECT_EQ(read_file(dir / "on" / "generations.csv"), read_file(dir / "off" / "generations.csv"));
  for (const char* name : {"best.json", "gen_00000.json", "gen_00003.json"}) {
    EXPECT_EQ(read_file(dir / "on" / "champions" / name),
              read_file(dir / "off" / "champions" / name))
        << name;
  }
  EXPECT_THAT(read_file(dir / "on" / "log.txt"), HasSubstr("1 workers calibrated, 0 refused"));
}

}  // namespace
}  // namespace sinew::test
