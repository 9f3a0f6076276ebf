// The evolutionary loop with an in-process pool (the worker's
// simulation linked in), against the same run over ZeroMQ with real worker
// processes: the distributed evaluator is just one batch evaluator, and a
// run's outputs do not depend on which one ran it.

#include <gtest/gtest.h>

#include <span>
#include <vector>

#include "evolution/PhysicsPool.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/run/Run.hpp"
#include "sinew/master/run/RunDirectory.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew {
namespace {

namespace fs = std::filesystem;

std::vector<ConfigOverride> short_run() {
  return {{"generations", "3"}, {"ga.population", "16"}};
}

TEST(InProcessEvolution, MatchesTheDistributedRunByteForByte) {
  const fs::path dir = test::scratch_dir("in-process");
  const fs::path config_file = test::source_dir() / "configs" / "quickstart.yaml";
  const auto config = load_experiment(config_file, short_run());

  auto evaluator = test::physics_pool(config.scenario());
  master::prepare_run_directory(dir / "in-process", config);
  const auto summary = master::run_experiment(config, evaluator, dir / "in-process");
  EXPECT_EQ(summary.generations_done, 3u);
  EXPECT_GT(summary.best_fitness, 0.0);

  const auto run =
      test::run_program({(test::binary_dir() / "master" / "sinew").string(), "run",
                         config_file.string(), "--generations", "3", "--set", "ga.population=16",
                         "--workers", "2", "--out", (dir / "zmq").string(), "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(test::expect_same_outputs(dir / "in-process", dir / "zmq"), 6);
}

TEST(InProcessEvolution, SameSeedSameRunOtherSeedAnotherRun) {
  const fs::path dir = test::scratch_dir("seeds");
  const fs::path config_file = test::source_dir() / "configs" / "quickstart.yaml";
  auto overrides = short_run();
  const auto a = load_experiment(config_file, overrides);
  overrides.push_back({"seed", "2"});
  const auto b = load_experiment(config_file, overrides);
  auto evaluator = test::physics_pool(a.scenario());
  for (const auto& [name, config] : {std::pair{"a1", a}, {"a2", a}, {"b", b}}) {
    master::prepare_run_directory(dir / name, config);
    master::run_experiment(config, evaluator, dir / name);
  }
  EXPECT_EQ(test::read_file(dir / "a1" / "generations.csv"),
            test::read_file(dir / "a2" / "generations.csv"));
  EXPECT_NE(test::read_file(dir / "a1" / "generations.csv"),
            test::read_file(dir / "b" / "generations.csv"));
}

// Records every batch; the solve test of generation `solve_at` passes.
class SolveTestSpy final : public master::BatchEvaluator {
 public:
  SolveTestSpy(const v1::ScenarioConfig& scenario, std::uint32_t solve_at)
      : inner_(test::physics_pool(scenario)), solve_at_(solve_at) {}
  std::vector<v1::Result> evaluate(std::span<const v1::Task> tasks) override {
    std::vector<v1::Result> out = inner_.evaluate(tasks);
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      if (!tasks[i].solve_test())
        continue;
      tested.push_back(tasks[i]);
      if (tasks[i].id().generation() == solve_at_) {
        for (auto& m : *out[i].mutable_metrics()) {
          if (m.name() == "solved")
            m.set_value(1.0);
        }
      }
    }
    batches.push_back(tasks.size());
    return out;
  }
  int workers() const override { return 1; }

  std::vector<v1::Task> tested;
  std::vector<std::size_t> batches;

 private:
  master::InProcessPool inner_;
  std::uint32_t solve_at_;
};

// The double pole without velocities: every genome scored in one batch,
// then one solve test of one champion, whose result alone says solved.
TEST(InProcessEvolution, DoublePoleWithoutVelocitiesSolveTestsOneChampionAGeneration) {
  const fs::path dir = test::scratch_dir("dpnv-champion");
  const auto config = load_experiment(
      test::source_dir() / "configs" / "benchmarks" / "double_pole_no_velocities.yaml",
      {{"generations", "5"}, {"neat.population", "30"}});
  SolveTestSpy spy(config.scenario(), 3);
  master::prepare_run_directory(dir / "run", config);
  const auto summary = master::run_experiment(config, spy, dir / "run");
  EXPECT_TRUE(summary.solved);
  EXPECT_EQ(summary.generations_done, 4u);  // stop_when_solved after generation 3
  ASSERT_EQ(spy.tested.size(), 4u);
  EXPECT_EQ(spy.batches, (std::vector<std::size_t>{30, 1, 30, 1, 30, 1, 30, 1}));
  for (std::uint32_t g = 0; g < 4; ++g) {
    const v1::Task& t = spy.tested[g];
    EXPECT_EQ(t.id().generation(), g);
    EXPECT_EQ(t.id().trial(), 1u);  // past the generation's trials
    EXPECT_LT(t.id().individual(), 30u);
  }
  const std::string csv = test::read_file(dir / "run" / "generations.csv");
  // Evaluations: the scored genomes only (30 a generation), solved only at 3.
  EXPECT_NE(csv.find("\n3,120,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",1\n"), std::string::npos) << csv;
  EXPECT_EQ(csv.find(",1\n"), csv.rfind(",1\n")) << csv;
  EXPECT_TRUE(fs::exists(dir / "run" / "champions" / "solver.json"));
}

}  // namespace
}  // namespace sinew
