// A study's runs evolving at once on one pool of real worker processes:
// every run's outputs equal the same run alone (`sinew run --seed N`),
// with workers killed at random moments and the master killed in the
// middle and started again.

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Two treatments of different scenarios x 3 replicates, short generations.
const char* kSets =
    "[generations=6, ga.population=12, checkpoint_every=1, "
    "dispatch.heartbeat_interval_ms=100, dispatch.min_task_deadline_ms=2000, "
    "dispatch.max_attempts=100";

fs::path write_plan(const fs::path& dir) {
  const fs::path plan = dir / "pool.plan.yaml";
  const std::string config = (source_dir() / "configs" / "quickstart.yaml").string();
  std::ofstream(plan) << "name: pool\nreplicates: 3\ntreatments:\n"
                      << "  - name: long\n    config: " << config << "\n    set: " << kSets
                      << ", scenario.duration=3]\n"
                      << "  - name: short\n    config: " << config << "\n    set: " << kSets
                      << ", scenario.duration=1]\n";
  return plan;
}

std::vector<std::string> study_args(const fs::path& plan, const fs::path& out) {
  return {sinew(),     "experiment", plan.string(),       "-o", out.string(),
          "--workers", "2",          "--concurrent-runs", "6",  "--quiet"};
}

// The same run alone, as a user would start it.
void run_alone(const fs::path& out, const std::string& treatment, const std::string& duration,
               int seed) {
  std::vector<std::string> args = {sinew(),
                                   "run",
                                   (source_dir() / "configs" / "quickstart.yaml").string(),
                                   "--seed",
                                   std::to_string(seed),
                                   "--workers",
                                   "1",
                                   "--quiet",
                                   "--out",
                                   out.string()};
  std::string sets = kSets;
  sets = sets.substr(1) + ", scenario.duration=" + duration + ", name=pool-" + treatment;
  std::stringstream in(sets);
  for (std::string kv; std::getline(in, kv, ',');) {
    kv.erase(0, kv.find_first_not_of(' '));
    args.insert(args.end(), {"--set", kv});
  }
  const auto r = run_program(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// Rows of every run's generations.csv in a study directory.
int generations_recorded(const fs::path& study) {
  int rows = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(study, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->path().filename() != "generations.csv")
      continue;
    const std::string csv = read_file(it->path());
    rows += static_cast<int>(std::count(csv.begin(), csv.end(), '\n')) - 1;
  }
  return rows;
}

TEST(StudyOnOnePool, EveryRunEqualsTheRunAloneThroughWorkerAndMasterKills) {
  const fs::path dir = scratch_dir("study-pool");
  const fs::path plan = write_plan(dir);
  const fs::path out = dir / "study";
  std::mt19937 rng(20261217);
  int worker_kills = 0;
  int master_kills = 0;
  // First attempt: workers killed at random, then the master; the second
  // runs the study to its end with workers killed meanwhile.
  for (int attempt = 0; attempt < 2; ++attempt) {
    Background study(study_args(plan, out), dir / ("attempt" + std::to_string(attempt) + ".log"));
    int code = -1;
    while ((code = study.wait(std::chrono::milliseconds(100 + rng() % 200))) == -1) {
      // The master dies in the middle: a sixth of the study's generations recorded.
      if (attempt == 0 && generations_recorded(out) >= 8) {
        study.signal(SIGKILL);
        code = study.wait(20s);
        ++master_kills;
        break;
      }
      const auto workers = children_of(study.pid());
      if (!workers.empty()) {
        ::kill(workers[rng() % workers.size()], SIGKILL);
        ++worker_kills;
      }
    }
    if (attempt == 1) {
      ASSERT_EQ(code, 0) << read_file(dir / "attempt1.log");
    }
  }
  EXPECT_EQ(master_kills, 1) << "the study finished before the master could be killed";
  EXPECT_GE(worker_kills, 3);
  for (const auto& [treatment, duration] : {std::pair{"long", "3"}, {"short", "1"}}) {
    for (int seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(std::string(treatment) + " seed " + std::to_string(seed));
      const fs::path alone = dir / "alone" / treatment / ("seed_" + std::to_string(seed));
      run_alone(alone, treatment, duration, seed);
      const fs::path in_study = out / treatment / ("seed_" + std::to_string(seed));
      EXPECT_EQ(expect_same_outputs(alone, in_study), 2 + 6 + 1);  // CSV, config, champions
      EXPECT_EQ(read_file(alone / "checkpoint.pb"), read_file(in_study / "checkpoint.pb"));
    }
  }
  // The study's own record: a row per session that ended (the killed one
  // wrote none).
  const std::string pool = read_file(out / "pool.csv");
  EXPECT_EQ(std::count(pool.begin(), pool.end(), '\n'), 2) << pool;  // header, the last session
}

}  // namespace
}  // namespace sinew::test
