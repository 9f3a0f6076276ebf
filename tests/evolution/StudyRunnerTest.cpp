// A study's runs evolving at once on one pool (master::run_study): each
// run's outputs are those of the same run alone, whatever the concurrency,
// and a study stopped in the middle continues to the same outputs.

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "evolution/PhysicsPool.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/master/run/Run.hpp"
#include "sinew/master/run/RunDirectory.hpp"
#include "sinew/master/study/StudyRunner.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew {
namespace {

namespace fs = std::filesystem;

// Four runs of two scenarios (the quickstart, and one with shorter
// evaluations) x two seeds, small enough to take a second or two.
std::vector<master::StudyRun> four_runs(const fs::path& out) {
  std::vector<master::StudyRun> runs;
  const fs::path file = test::source_dir() / "configs" / "quickstart.yaml";
  for (const char* duration : {"2", "1"}) {
    for (int seed = 1; seed <= 2; ++seed) {
      master::StudyRun r;
      r.treatment = std::string("d") + duration;
      r.replicate = seed - 1;
      r.config = load_experiment(file, {{"generations", "4"},
                                        {"ga.population", "12"},
                                        {"scenario.duration", duration},
                                        {"checkpoint_every", "1"},
                                        {"seed", std::to_string(seed)}});
      r.dir = out / r.treatment / ("seed_" + std::to_string(seed));
      runs.push_back(std::move(r));
    }
  }
  return runs;
}

// Every run of `runs` alone, as `sinew run --seed N` would run it.
void run_alone(const std::vector<master::StudyRun>& runs, const fs::path& out) {
  for (const auto& r : runs) {
    auto pool = test::physics_pool(r.config.scenario());
    const fs::path dir = out / r.treatment / r.dir.filename();
    master::prepare_run_directory(dir, r.config);
    master::run_experiment(r.config, pool, dir);
  }
}

// The in-process pool, recording the order batches were submitted in.
class RecordingPool final : public master::TaskPool {
 public:
  explicit RecordingPool(const v1::ScenarioConfig& s) : inner_(test::physics_pool(s)) {}
  std::uint64_t add_scenario(const v1::ScenarioConfig& c) override {
    return inner_.add_scenario(c);
  }
  BatchId submit(std::vector<v1::Task> tasks, std::uint64_t priority) override {
    submitted.push_back({tasks.front().id().run(), tasks.front().id().generation()});
    open.insert(tasks.front().id().run());
    max_open = std::max(max_open, open.size());
    const BatchId id = inner_.submit(std::move(tasks), priority);
    run_of[id] = submitted.back().first;
    return id;
  }
  std::vector<BatchId> wait(std::chrono::milliseconds timeout) override {
    if (stop_after > 0 && --stop_after == 0)
      throw master::Interrupted{};
    return inner_.wait(timeout);
  }
  std::vector<v1::Result> take(BatchId batch) override {
    open.erase(run_of[batch]);
    return inner_.take(batch);
  }
  int workers() const override { return 2; }

  std::vector<std::pair<std::uint32_t, std::uint32_t>> submitted;  // (run, generation)
  std::set<std::uint32_t> open;
  std::size_t max_open = 0;
  std::map<BatchId, std::uint32_t> run_of;
  int stop_after = 0;  // > 0: a stop is requested at that wait()

 private:
  master::InProcessPool inner_;
};

TEST(StudyRunner, ConcurrentRunsEqualEachRunAlone) {
  const fs::path dir = test::scratch_dir("study-concurrent");
  const auto runs = four_runs(dir / "study");
  run_alone(runs, dir / "alone");

  RecordingPool pool(runs[0].config.scenario());
  master::StudyRunOptions options;
  options.concurrent_runs = 3;
  std::vector<std::size_t> finished;
  options.on_run_done = [&](std::size_t i, const master::RunSummary& s) {
    EXPECT_EQ(s.generations_done, 4u);
    finished.push_back(i);
  };
  const auto outcome = master::run_study(runs, pool, options);
  EXPECT_FALSE(outcome.interrupted);
  EXPECT_EQ(outcome.runs_done, 4u);
  EXPECT_EQ(outcome.evaluations, 4u * 4 * 12);
  EXPECT_EQ(pool.max_open, 3u);  // three runs were open on the pool at once
  EXPECT_EQ(finished.size(), 4u);
  // Tasks carry their run; a run's generations go out in order.
  std::map<std::uint32_t, std::uint32_t> next;
  for (const auto& [run, gen] : pool.submitted)
    EXPECT_EQ(gen, next[run]++) << "run " << run;
  EXPECT_EQ(next.size(), 4u);
  for (const auto& r : runs)
    EXPECT_EQ(test::expect_same_outputs(r.dir, dir / "alone" / r.treatment / r.dir.filename()),
              2 + 4 + 1)
        << r.dir;
}

TEST(StudyRunner, AStoppedStudyContinuesToTheSameOutputs) {
  const fs::path dir = test::scratch_dir("study-stopped");
  const auto runs = four_runs(dir / "study");
  run_alone(runs, dir / "alone");
  for (int stop_at : {3, 5}) {
    RecordingPool pool(runs[0].config.scenario());
    pool.stop_after = stop_at;
    master::StudyRunOptions options;
    options.concurrent_runs = 2;
    const auto outcome = master::run_study(runs, pool, options);
    EXPECT_TRUE(outcome.interrupted);
    EXPECT_LT(outcome.runs_done, 4u);
  }
  RecordingPool pool(runs[0].config.scenario());
  const auto outcome = master::run_study(runs, pool, {});
  EXPECT_FALSE(outcome.interrupted);
  EXPECT_EQ(outcome.runs_done, 4u);
  for (const auto& r : runs)
    EXPECT_EQ(test::expect_same_outputs(r.dir, dir / "alone" / r.treatment / r.dir.filename()),
              2 + 4 + 1)
        << r.dir;
}

TEST(StudyRunner, TheDefaultKeepsEnoughRunsOpenToFillThePoolTwice) {
  EXPECT_EQ(master::concurrent_runs_for(2, 40, 10), 2u);      // 2 at least
  EXPECT_EQ(master::concurrent_runs_for(0, 40, 10), 2u);      // no workers yet
  EXPECT_EQ(master::concurrent_runs_for(500, 100, 60), 10u);  // 1,000 tasks
  EXPECT_EQ(master::concurrent_runs_for(501, 100, 60), 11u);
  EXPECT_EQ(master::concurrent_runs_for(500, 100, 4), 4u);  // no more than there are
  EXPECT_EQ(master::concurrent_runs_for(8, 0, 1), 1u);
}

}  // namespace
}  // namespace sinew
