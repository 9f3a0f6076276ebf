// A busy worker is not a dead one: an evaluation far longer than the
// liveness window, and a machine whose cores are four times overcommitted,
// leave a run's outputs as they are on a quiet machine (docs/reliability.md,
// "Liveness: busy is not dead"). A test binary of its own, whose tests ctest
// runs alone: the busy loops would slow any test beside them.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <thread>

#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Busy loops on every core, started by the test and stopped by pid when it
// ends (and by themselves after `bound`, should the test die first).
class BusyLoops {
 public:
  BusyLoops(int count, std::chrono::seconds bound) {
    for (int i = 0; i < count; ++i) {
      const pid_t pid = ::fork();
      if (pid == 0) {
        ::alarm(static_cast<unsigned>(bound.count()));  // SIGALRM ends it
        volatile std::uint64_t spin = 0;
        while (true)
          spin = spin + 1;
      }
      if (pid > 0)
        pids_.push_back(pid);
    }
  }
  ~BusyLoops() {
    for (pid_t pid : pids_) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  BusyLoops(const BusyLoops&) = delete;
  BusyLoops& operator=(const BusyLoops&) = delete;
  std::size_t size() const { return pids_.size(); }

 private:
  std::vector<pid_t> pids_;
};

int cores() {
  return std::max(1u, std::thread::hardware_concurrency());
}

TEST(Load, FourTimesOvercommittedCoresChangeNoOutput) {
  const fs::path dir = scratch_dir("overcommit");
  // Fast heartbeats (a worker silent for 0.5 s is dead) and 20 s trials:
  // the run that lost evaluations to load before busy workers were told
  // from dead ones.
  const auto args = [&](const fs::path& out) {
    return quick_run(out, 4, 2, {"--set", "scenario.duration=20"});
  };
  const auto quiet = run_program(args(dir / "quiet"));
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  fs::path loaded = dir / "loaded";
  {
    // The run's two workers and this many loops: four runnable processes
    // per core.
    BusyLoops busy(4 * cores() - 2, std::chrono::seconds(600));
    ASSERT_GE(busy.size(), 1u);
    const auto r = run_program(args(loaded), std::chrono::seconds(500));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  expect_same_outputs(dir / "quiet", loaded);
  EXPECT_EQ(csv_rows(loaded / "failures.csv"), 0) << read_file(loaded / "failures.csv");
  EXPECT_EQ(read_file(loaded / "failures.csv"), read_file(dir / "quiet" / "failures.csv"));
}

}  // namespace
}  // namespace sinew::test
