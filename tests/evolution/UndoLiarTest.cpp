// A worker proven to have lied is undone (docs/reliability.md, "A liar
// undone"): the run goes back to the first generation the liar gave a result
// to, goes on without it, and ends with the outputs of an honest run, having
// evaluated again only what it must.

#include <gtest/gtest.h>

#include <span>
#include <vector>

#include "evolution/PhysicsPool.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/master/run/Run.hpp"
#include "sinew/master/run/RunDirectory.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kHonest = 1;
constexpr std::uint64_t kLiar = 7;

// The physics pool, as if two workers shared its tasks: the liar takes every
// third individual from generation `joins` until it is caught, and from
// generation `lies` multiplies every other fitness it gives by 1.3 (a lie no
// validation can see). It is proven a liar once generation `caught` has been
// evaluated, as verification would prove it.
class TwoWorkers final : public master::BatchEvaluator {
 public:
  TwoWorkers(const v1::ScenarioConfig& scenario, std::uint32_t joins, std::uint32_t lies,
             std::uint32_t caught)
      : inner_(test::physics_pool(scenario)), joins_(joins), lies_(lies), caught_(caught) {}

  std::vector<v1::Result> evaluate(std::span<const v1::Task> tasks) override {
    std::vector<v1::Result> out = inner_.evaluate(tasks);
    evaluated_ += tasks.size();
    sources_.assign(tasks.size(), kHonest);
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const v1::TaskId& id = tasks[i].id();
      last_generation_ = id.generation();
      if (proven_ || id.generation() < joins_ || id.individual() % 3 != 0)
        continue;
      sources_[i] = kLiar;
      if (id.generation() >= lies_ && id.individual() % 2 == 0)
        out[i].set_fitness(out[i].fitness() * 1.3);
    }
    return out;
  }
  std::vector<std::uint64_t> last_sources() const override { return sources_; }
  std::vector<std::uint64_t> take_liars() override {
    if (proven_ || last_generation_ < caught_)
      return {};
    proven_ = true;
    evaluated_when_caught_ = evaluated_;
    return {kLiar};
  }
  int workers() const override { return 2; }

  std::size_t evaluated() const { return evaluated_; }
  std::size_t evaluated_after_caught() const { return evaluated_ - evaluated_when_caught_; }

 private:
  master::InProcessPool inner_;
  std::uint32_t joins_, lies_, caught_;
  std::uint32_t last_generation_ = 0;
  bool proven_ = false;
  std::vector<std::uint64_t> sources_;
  std::size_t evaluated_ = 0;
  std::size_t evaluated_when_caught_ = 0;
};

v1::ExperimentConfig config() {
  return load_experiment(test::source_dir() / "configs" / "quickstart.yaml",
                         {{"generations", "14"},
                          {"ga.population", "12"},
                          {"scenario.duration", "1"},
                          {"dispatch.verify_fraction", "0.1"}});
}

constexpr std::uint32_t kNever = 1000;

master::RunSummary run(const fs::path& dir, TwoWorkers& workers) {
  const auto c = config();
  master::prepare_run_directory(dir, c);
  return master::run_experiment(c, workers, dir);
}

TEST(UndoLiar, ALiarCaughtLateIsUndoneAndTheRunEndsAsAnHonestOne) {
  const fs::path dir = test::scratch_dir("undo-liar");
  const auto c = config();
  TwoWorkers honest(c.scenario(), 0, kNever, kNever);
  const auto reference = run(dir / "honest", honest);
  EXPECT_EQ(reference.went_back, 0);

  // It serves from the start, lies from generation 3, and is caught after
  // generation 8: the run goes back to generation 0.
  TwoWorkers liar(c.scenario(), 0, 3, 8);
  const auto undone = run(dir / "undone", liar);
  EXPECT_EQ(undone.went_back, 1);
  EXPECT_EQ(undone.generations_redone, 8u);
  EXPECT_EQ(test::expect_same_outputs(dir / "honest", dir / "undone"), 17);
  EXPECT_EQ(test::read_file(dir / "honest" / "checkpoint.pb"),
            test::read_file(dir / "undone" / "checkpoint.pb"));
  // Generations 0 to 3 were honest but for the liar's share (4 of 12): only
  // those are evaluated again, the others' results reused; from generation
  // 4 the populations differ.
  const std::size_t population = 12, liars_share = 4;
  EXPECT_LE(liar.evaluated_after_caught(), 4 * liars_share + (14 - 4) * population);
  EXPECT_LT(liar.evaluated_after_caught(), 14 * population);
}

TEST(UndoLiar, ALiarThatJoinedLateIsUndoneFromItsFirstGeneration) {
  const fs::path dir = test::scratch_dir("undo-late-liar");
  const auto c = config();
  TwoWorkers honest(c.scenario(), 0, kNever, kNever);
  run(dir / "honest", honest);
  // Joins at generation 5, lies from 6, caught after 9: back to 5, not 0.
  TwoWorkers liar(c.scenario(), 5, 6, 9);
  const auto undone = run(dir / "undone", liar);
  EXPECT_EQ(undone.went_back, 1);
  EXPECT_EQ(undone.generations_redone, 4u);
  test::expect_same_outputs(dir / "honest", dir / "undone");
  // Generations 5 to 13 at most: nothing before the liar's first is redone.
  EXPECT_LE(liar.evaluated_after_caught(), (14 - 5) * 12u);
}

TEST(UndoLiar, WithoutVerificationNothingIsKeptAndALiarChangesTheRun) {
  const fs::path dir = test::scratch_dir("undo-off");
  auto c = config();
  c.mutable_dispatch()->set_verify_fraction(0.0);
  TwoWorkers honest(c.scenario(), 0, kNever, kNever);
  master::prepare_run_directory(dir / "honest", c);
  master::run_experiment(c, honest, dir / "honest");
  TwoWorkers liar(c.scenario(), 0, 3, 8);
  master::prepare_run_directory(dir / "lied", c);
  const auto lied = master::run_experiment(c, liar, dir / "lied");
  EXPECT_EQ(lied.went_back, 0);
  EXPECT_NE(test::read_file(dir / "honest" / "generations.csv"),
            test::read_file(dir / "lied" / "generations.csv"));
}

}  // namespace
}  // namespace sinew
