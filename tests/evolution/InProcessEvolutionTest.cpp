// The evolutionary loop with an in-process batch evaluator (the worker's
// simulation linked in), against the same run over ZeroMQ with real worker
// processes: the distributed evaluator is just one batch evaluator, and a
// run's outputs do not depend on which one ran it.

#include <gtest/gtest.h>

#include "sinew/common/Config.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/Run.hpp"
#include "sinew/worker/Simulation.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew {
namespace {

namespace fs = std::filesystem;

class InProcessEvaluator final : public master::BatchEvaluator {
 public:
  explicit InProcessEvaluator(const v1::ScenarioConfig& scenario) {
    worker::init_physics();
    scenario_ = worker::compile(compile_scenario(scenario));
  }
  std::vector<v1::Result> evaluate(std::span<const v1::Task> tasks) override {
    std::vector<v1::Result> out;
    // Backwards, to show that evaluation order does not matter.
    for (auto it = tasks.rbegin(); it != tasks.rend(); ++it) {
      v1::Result r = worker::evaluate(*scenario_, it->genome(), it->seed());
      *r.mutable_id() = it->id();
      out.push_back(std::move(r));
    }
    std::reverse(out.begin(), out.end());
    return out;
  }
  int workers() const override { return 1; }

 private:
  std::shared_ptr<const worker::CompiledScenario> scenario_;
};

std::vector<ConfigOverride> short_run() {
  return {{"generations", "3"}, {"ga.population", "16"}};
}

TEST(InProcessEvolution, MatchesTheDistributedRunByteForByte) {
  const fs::path dir = test::scratch_dir("in-process");
  const fs::path config_file = test::source_dir() / "configs" / "quickstart.yaml";
  const auto config = load_experiment(config_file, short_run());

  InProcessEvaluator evaluator(config.scenario());
  master::prepare_run_directory(dir / "in-process", config);
  const auto summary = master::run_experiment(config, evaluator, {dir / "in-process", {}});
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
  InProcessEvaluator evaluator(a.scenario());
  for (const auto& [name, config] : {std::pair{"a1", a}, {"a2", a}, {"b", b}}) {
    master::prepare_run_directory(dir / name, config);
    master::run_experiment(config, evaluator, {dir / name, {}});
  }
  EXPECT_EQ(test::read_file(dir / "a1" / "generations.csv"),
            test::read_file(dir / "a2" / "generations.csv"));
  EXPECT_NE(test::read_file(dir / "a1" / "generations.csv"),
            test::read_file(dir / "b" / "generations.csv"));
}

}  // namespace
}  // namespace sinew
