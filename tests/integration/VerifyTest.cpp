// A liar caught late does not change a run (docs/reliability.md, "A liar
// undone"): a real worker process that lies rarely, beside two honest ones,
// is outvoted once verification draws one of its lies, and the run goes back
// to the first generation it gave a result to and ends as an honest run does.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

TEST(Verify, ALiarCaughtAfterItsLiesWereRecordedIsUndone) {
  const fs::path dir = scratch_dir("verify-undo");
  // Half the tasks are evaluated twice. The liar tells the truth for its
  // first 30 evaluations (two or three generations, recorded), then lies on
  // every third; a lie drawn for verification proves it a liar.
  const std::vector<std::string> verify = {"--set", "dispatch.verify_fraction=0.5"};
  const auto reference = run_program(quick_run(dir / "honest", 10, 2, verify));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;

  const std::string endpoint = loopback_endpoint(41);
  auto args = quick_run(dir / "attacked", 10, 0, verify);
  args.insert(args.end(), {"--bind", endpoint});
  Background master(args, dir / "master.log");
  Background a({worker(), "--connect", endpoint, "--id", "a"}, dir / "a.log");
  Background b({worker(), "--connect", endpoint, "--id", "b"}, dir / "b.log");
  Background liar({worker(), "--connect", endpoint, "--id", "liar", "--test-lie-after", "30",
                   "--test-lie-every", "3"},
                  dir / "liar.log");
  ASSERT_EQ(master.wait(240s), 0) << read_file(dir / "master.log");
  const std::string log = read_file(dir / "attacked" / "log.txt");
  EXPECT_THAT(log, HasSubstr("worker liar gave a result for"));
  EXPECT_THAT(log, HasSubstr("goes back from generation"));
  expect_same_outputs(dir / "honest", dir / "attacked");
  for (Background* w : {&a, &b})
    w->signal(SIGTERM);
  EXPECT_EQ(a.wait(10s), 0);
  EXPECT_EQ(b.wait(10s), 0);
}

}  // namespace
}  // namespace sinew::test
