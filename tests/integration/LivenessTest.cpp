// A busy worker is not a dead one: an evaluation far longer than the
// liveness window, with every timeout at its default, succeeds and gives the
// results of the same run without the wait (docs/reliability.md, "Liveness:
// busy is not dead"). Under load: tests/load/LoadTest.cpp.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;

TEST(Liveness, AnEvaluationOfThirtySecondsSucceedsWithTheDefaultTimeouts) {
  const fs::path dir = scratch_dir("thirty-seconds");
  // Default heartbeats (1 s), liveness (5 s) and task deadline (10 s): each
  // evaluation, the calibration task's too, takes 30 s of wall time.
  const auto args = [&](const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> a = {sinew(), "run",   quickstart(),      "--generations",
                                  "1",     "--set", "ga.population=2", "--workers",
                                  "2",     "--out", out.string(),      "--quiet"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const auto quick = run_program(args(dir / "quick", {}));
  ASSERT_EQ(quick.exit_code, 0) << quick.err;
  const auto slow = run_program(
      args(dir / "slow", {"--set", "scenario.fault_injection.slow_evaluation_ms=30000"}),
      std::chrono::seconds(200));
  ASSERT_EQ(slow.exit_code, 0) << slow.err;
  EXPECT_EQ(csv_rows(dir / "slow" / "failures.csv"), 0) << read_file(dir / "slow" / "failures.csv");
  // The same results as without the wait, and nothing lost on the way.
  EXPECT_EQ(read_file(dir / "slow" / "generations.csv"),
            read_file(dir / "quick" / "generations.csv"));
  EXPECT_EQ(read_file(dir / "slow" / "champions" / "best.json"),
            read_file(dir / "quick" / "champions" / "best.json"));
  const std::string log = read_file(dir / "slow" / "log.txt");
  EXPECT_THAT(log, ::testing::Not(::testing::HasSubstr("silent past its liveness")));
  EXPECT_THAT(log, ::testing::Not(::testing::HasSubstr("refused for the rest")));
  EXPECT_THAT(log, ::testing::HasSubstr("0 requeued, 0 failed"));
}

}  // namespace
}  // namespace sinew::test
