// Checkpoints and --resume with real processes: a run stopped by SIGINT, or
// killed with SIGKILL, and resumed, ends byte-identical to one never stopped.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <thread>

#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

std::vector<std::string> run_args(const fs::path& out) {
  return {sinew(),
          "run",
          (source_dir() / "configs" / "quickstart.yaml").string(),
          "--generations",
          "8",
          "--set",
          "ga.population=16",
          "--set",
          "checkpoint_every=2",
          "--workers",
          "2",
          "--out",
          out.string(),
          "--quiet"};
}

// Waits until the run has recorded at least `n` generations.
bool wait_for_rows(const fs::path& csv, int n, std::chrono::seconds limit = 60s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (fs::exists(csv) && csv_rows(csv) >= n)
      return true;
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

class Resume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    reference_ = new fs::path(scratch_dir("resume-reference") / "run");
    const auto r = run_program(run_args(*reference_));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(csv_rows(*reference_ / "generations.csv"), 8);
  }
  static void TearDownTestSuite() { delete reference_; }
  static fs::path* reference_;
};
fs::path* Resume::reference_ = nullptr;

TEST_F(Resume, AfterSigintContinuesExactly) {
  const fs::path dir = scratch_dir("resume-sigint") / "run";
  Background master(run_args(dir), dir.parent_path() / "master.log");
  ASSERT_TRUE(wait_for_rows(dir / "generations.csv", 3));
  master.signal(SIGINT);
  EXPECT_EQ(master.wait(30s), 130) << read_file(dir.parent_path() / "master.log");
  ASSERT_TRUE(fs::exists(dir / "checkpoint.pb"));
  EXPECT_LT(csv_rows(dir / "generations.csv"), 8);

  const auto resumed = run_program({sinew(), "run", "--resume", dir.string(), "--quiet"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(expect_same_outputs(*reference_, dir), 2 + 9);
  EXPECT_EQ(read_file(*reference_ / "checkpoint.pb"), read_file(dir / "checkpoint.pb"));
}

TEST_F(Resume, AfterSigkillContinuesExactly) {
  const fs::path dir = scratch_dir("resume-sigkill") / "run";
  {
    Background master(run_args(dir), dir.parent_path() / "master.log");
    // Past a checkpoint (every 2 generations), before the end.
    ASSERT_TRUE(wait_for_rows(dir / "generations.csv", 5));
    master.signal(SIGKILL);
    EXPECT_EQ(master.wait(10s), 128 + SIGKILL);
  }
  ASSERT_TRUE(fs::exists(dir / "checkpoint.pb"));
  const auto resumed = run_program({sinew(), "run", "--resume", dir.string(), "--quiet"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(expect_same_outputs(*reference_, dir), 2 + 9);
}

TEST_F(Resume, ExternalWorkerServesTheRestartedMaster) {
  const fs::path dir = scratch_dir("resume-external") / "run";
  const std::string endpoint = loopback_endpoint(__LINE__);
  auto args = run_args(dir);
  args[std::find(args.begin(), args.end(), "--workers") - args.begin() + 1] = "0";
  args.insert(args.end(), {"--bind", endpoint});
  // One worker for both masters: it must notice the first is gone and say
  // hello to the second.
  Background w({worker(), "--connect", endpoint, "--id", "survivor", "--heartbeat-ms", "100"},
               dir.parent_path() / "worker.log");
  {
    Background master(args, dir.parent_path() / "master1.log");
    ASSERT_TRUE(wait_for_rows(dir / "generations.csv", 3));
    master.signal(SIGKILL);
    EXPECT_EQ(master.wait(10s), 128 + SIGKILL);
  }
  std::vector<std::string> resume = {sinew(), "run",    "--resume", dir.string(), "--workers",
                                     "0",     "--bind", endpoint,   "--quiet"};
  const auto resumed = run_program(resume, 120s);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err << read_file(dir.parent_path() / "worker.log");
  expect_same_outputs(*reference_, dir);
  const std::string log = read_file(dir / "log.txt");
  ASSERT_NE(log.find("worker survivor joined"), std::string::npos);
  EXPECT_NE(log.find("worker survivor joined"), log.rfind("worker survivor joined"))
      << "the worker should have joined both masters";
  w.signal(SIGTERM);
  EXPECT_EQ(w.wait(10s), 0);
}

TEST_F(Resume, RefusesWhatItCannotResume) {
  const fs::path dir = scratch_dir("resume-bad");
  const auto none = run_program({sinew(), "run", "--resume", (dir / "missing").string()});
  EXPECT_NE(none.exit_code, 0);
  EXPECT_THAT(none.err, HasSubstr("no checkpoint.pb to resume from"));
  const auto mixed = run_program({sinew(), "run", "--resume", reference_->string(), "--seed", "4"});
  EXPECT_EQ(mixed.exit_code, 2);
  EXPECT_THAT(mixed.err, HasSubstr("--resume takes the run's own config"));
}

// The chapter 5 GA (ring selection, single-point crossover) with the hopper,
// whose shape follows the genome: stopped after its second generation and
// resumed, it ends as a run never stopped, and as one with two workers.
TEST(ResumeHopper, RingSelectionResumesExactly) {
  const fs::path dir = scratch_dir("resume-hopper");
  auto args = [](const fs::path& out, int workers) {
    return std::vector<std::string>{
        sinew(),
        "run",
        (source_dir() / "configs" / "chapter5" / "hopper_evolved_tail.yaml").string(),
        "--generations",
        "8",
        "--set",
        "ga.population=12",
        "--set",
        "ga.ring_radius=2",
        "--set",
        "scenario.duration=0.3",
        "--set",
        "checkpoint_every=1",
        "--workers",
        std::to_string(workers),
        "--out",
        out.string(),
        "--quiet"};
  };
  const auto whole = run_program(args(dir / "whole", 1));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  Background master(args(dir / "cut", 1), dir / "cut.log");
  ASSERT_TRUE(wait_for_rows(dir / "cut" / "generations.csv", 2));
  master.signal(SIGINT);
  ASSERT_EQ(master.wait(60s), 130) << read_file(dir / "cut.log");
  ASSERT_LT(csv_rows(dir / "cut" / "generations.csv"), 8);
  const auto resumed = run_program({sinew(), "run", "--resume", (dir / "cut").string(), "--quiet"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(expect_same_outputs(dir / "whole", dir / "cut"), 2 + 9);
  const auto two = run_program(args(dir / "two", 2));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(expect_same_outputs(dir / "whole", dir / "two"), 2 + 9);
}

}  // namespace
}  // namespace sinew::test
