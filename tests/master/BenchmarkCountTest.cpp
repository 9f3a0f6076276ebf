// NEAT 1.2.1's counting rules as sinew-neat-bench applies them
// (master/study/BenchmarkCount.hpp), each on constructed generations and
// runs: what a run solved at generation g of population p counts, which
// solver's id NEAT's experiment counts, the unsolved run, the solve test of
// the double pole without velocities, the averages and the block rows.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "sinew/common/Results.hpp"
#include "sinew/master/run/RunOptions.hpp"
#include "sinew/master/study/BenchmarkCount.hpp"
#include "sinew/v1/checkpoint.pb.h"

namespace sinew::master {
namespace {

using Kind = v1::BenchmarkTaskConfig::Kind;
constexpr Kind kXor = v1::BenchmarkTaskConfig::XOR;
constexpr Kind kDpv = v1::BenchmarkTaskConfig::DOUBLE_POLE;
constexpr Kind kDpnv = v1::BenchmarkTaskConfig::DOUBLE_POLE_NO_VELOCITIES;
constexpr Kind kPole1 = v1::BenchmarkTaskConfig::SINGLE_POLE;

v1::Result result(std::size_t individual, bool solved) {
  v1::Result r;
  r.mutable_id()->set_individual(static_cast<std::uint32_t>(individual));
  r.set_fitness(1.0);
  add_metric(r, "solved", solved ? 1.0 : 0.0);
  return r;
}

// A generation of n genomes of which `solvers` (indices) solved.
std::vector<v1::Result> generation(std::size_t n, const std::vector<std::size_t>& solvers = {}) {
  std::vector<v1::Result> g;
  for (std::size_t i = 0; i < n; ++i)
    g.push_back(result(i, std::find(solvers.begin(), solvers.end(), i) != solvers.end()));
  return g;
}

// Genome i has i hidden neurons and 10 + i enabled links.
GenomeSize size_of(std::size_t i) {
  return {static_cast<int>(10 + i), static_cast<int>(i)};
}

// Counts generations 0 .. solved_at - 1 without a solver, then `last`.
BenchmarkRun run_solved_at(Kind kind, std::uint32_t solved_at, const std::vector<v1::Result>& last,
                           const std::vector<std::uint64_t>& ids = {}) {
  BenchmarkRun run;
  const std::vector<v1::Result> none = generation(last.size());
  for (std::uint32_t g = 0; g <= solved_at; ++g) {
    BenchmarkGeneration facts;
    facts.generation = g;
    facts.results = g == solved_at ? std::span<const v1::Result>(last) : none;
    facts.neat_ids = ids;
    count_generation(kind, facts, size_of, run);
  }
  return run;
}

TEST(BenchmarkCount, ARunSolvedAtGenerationGCountsEveryGenomeUpToIt) {
  // Population 150, solved in its 6th generation (index 5) by genomes 10, 40
  // and 90: 6 x 150 evaluations by Sinew's count; NEAT 1.2.1's count is the
  // 5 generations before, 750, plus the winner's id (XOR: the last solver;
  // without ids a genome's id is its index).
  const BenchmarkRun r = run_solved_at(kXor, 5, generation(150, {10, 40, 90}));
  EXPECT_TRUE(r.solved);
  EXPECT_EQ(r.generations, 6u);
  EXPECT_EQ(r.evaluations, 900u);
  EXPECT_EQ(r.neat_evaluations, 750u + 90u);
  // The size is Sinew's first solver's.
  EXPECT_EQ(r.hidden, 10u);
  EXPECT_EQ(r.links, 20u);
}

TEST(BenchmarkCount, AGenerationZeroSolverCountsItsPositionFromOne) {
  // NEAT 1.2.1 numbers the first generation's genomes from 1
  // (Evolver::neat_genome_ids): a solver there counts its position.
  std::vector<std::uint64_t> ids(150);
  std::iota(ids.begin(), ids.end(), std::uint64_t{1});
  const BenchmarkRun r = run_solved_at(kXor, 0, generation(150, {0}), ids);
  EXPECT_EQ(r.evaluations, 150u);
  EXPECT_EQ(r.generations, 1u);
  EXPECT_EQ(r.neat_evaluations, 1u);
}

TEST(BenchmarkCount, NeatsExperimentsPickTheirWinnerInIdOrder) {
  // NEAT 1.2.1's ids are not Sinew's order. Solvers at indices 1, 4 and 7
  // have ids 3, 1 and 6.
  const std::vector<std::uint64_t> ids = {5, 3, 8, 0, 1, 9, 2, 6, 4, 7};
  const std::vector<v1::Result> last = generation(10, {1, 4, 7});
  BenchmarkGeneration g;
  g.generation = 3;
  g.results = last;
  g.neat_ids = ids;
  // xor_epoch and pole1_epoch keep the last solver they walk past: the
  // highest id; pole2_epoch with velocities its champion, the first.
  EXPECT_EQ(find_solvers(kXor, g).winner, 7);
  EXPECT_EQ(find_solvers(kPole1, g).winner, 7);
  EXPECT_EQ(find_solvers(kDpv, g).winner, 4);
  // Sinew's first solver is the first in its own order, whatever the ids.
  EXPECT_EQ(find_solvers(kXor, g).first, 1);
  EXPECT_EQ(find_solvers(kDpv, g).first, 1);

  EXPECT_EQ(run_solved_at(kXor, 3, last, ids).neat_evaluations, 30u + 6u);
  EXPECT_EQ(run_solved_at(kPole1, 3, last, ids).neat_evaluations, 30u + 6u);
  const BenchmarkRun dpv = run_solved_at(kDpv, 3, last, ids);
  EXPECT_EQ(dpv.neat_evaluations, 30u + 1u);
  EXPECT_EQ(dpv.evaluations, 40u);
  EXPECT_EQ(dpv.hidden, 1u);  // genome 1, Sinew's first solver
}

TEST(BenchmarkCount, AnUnsolvedRunCountsEveryGenerationAndNoWinner) {
  BenchmarkRun r;
  const std::vector<v1::Result> none = generation(20);
  for (std::uint32_t g = 0; g < 3; ++g) {
    BenchmarkGeneration facts;
    facts.generation = g;
    facts.results = none;
    facts.species = 4 + static_cast<int>(g);
    facts.breed_seconds = 0.25;
    count_generation(kXor, facts, size_of, r);
  }
  EXPECT_FALSE(r.solved);
  EXPECT_EQ(r.generations, 3u);
  EXPECT_EQ(r.evaluations, 60u);
  EXPECT_EQ(r.neat_evaluations, 0u);
  EXPECT_EQ(r.species, 6u);
  EXPECT_DOUBLE_EQ(r.epoch_seconds, 0.75);
  EXPECT_EQ(find_solvers(kXor, {0, none, nullptr, {}, 0, 0.0}).first, -1);
  EXPECT_EQ(find_solvers(kXor, {0, none, nullptr, {}, 0, 0.0}).winner, -1);
}

TEST(BenchmarkCount, WithoutVelocitiesOnlyTheTestedChampionSolves) {
  // One champion a generation is solve-tested (NEAT 1.2.1's pole2_epoch):
  // the genomes' own results do not count, even if one says solved.
  const std::vector<v1::Result> results = generation(1000, {3});
  std::vector<std::uint64_t> ids(1000);
  std::iota(ids.rbegin(), ids.rend(), std::uint64_t{0});  // genome i has id 999 - i
  BenchmarkRun r;

  v1::Result failed = result(3, false);
  add_metric(failed, "generalization", 150.0);
  BenchmarkGeneration g0{0, results, &failed, ids, 5, 0.0};
  EXPECT_EQ(find_solvers(kDpnv, g0).first, -1);
  count_generation(kDpnv, g0, size_of, r);
  EXPECT_FALSE(r.solved);
  EXPECT_EQ(r.solve_tests, 1u);
  EXPECT_EQ(r.generalization, 0u);  // a failed test's starts are not the solver's

  v1::Result passed = result(12, true);
  add_metric(passed, "generalization", 230.0);
  BenchmarkGeneration g1{1, results, &passed, ids, 5, 0.0};
  const BenchmarkSolvers s = find_solvers(kDpnv, g1);
  EXPECT_EQ(s.first, 12);
  EXPECT_EQ(s.winner, 12);
  count_generation(kDpnv, g1, size_of, r);
  EXPECT_TRUE(r.solved);
  EXPECT_EQ(r.solve_tests, 2u);
  EXPECT_EQ(r.generalization, 230u);
  EXPECT_EQ(r.evaluations, 2000u);
  EXPECT_EQ(r.neat_evaluations, 1000u + 987u);  // the tested champion's id
  EXPECT_EQ(r.hidden, 12u);
  EXPECT_EQ(r.links, 22u);
}

// The run loop's view: its Evolver gives the ids, the species and the
// solver's size.
class FakeEvolver : public Evolver {
 public:
  void initialize(Rng&) override {}
  void breed(std::span<const double>, Rng&) override {}
  std::size_t size() const override { return ids.size(); }
  void genome(std::size_t, v1::Genome&) const override {}
  GenomeSize genome_size(std::size_t i) const override { return size_of(i); }
  int species() const override { return 7; }
  std::size_t champion_to_test(std::span<const double>) override { return 0; }
  std::vector<SpeciesSize> species_sizes() const override { return {}; }
  std::vector<std::uint64_t> neat_genome_ids() const override { return ids; }
  void save(v1::RunCheckpoint&) const override {}
  void restore(const v1::RunCheckpoint&) override {}
  std::vector<std::uint64_t> ids;
};

TEST(BenchmarkCount, TheRunLoopsViewGivesTheSameCount) {
  FakeEvolver evolver;
  evolver.ids = {4, 2, 0, 3, 1};
  const std::vector<v1::Result> results = generation(5, {0, 3});
  GenerationView view;
  view.generation = 2;
  view.results = results;
  view.evolver = &evolver;
  view.breed_seconds = 0.5;
  BenchmarkRun r;
  count_generation(kXor, view, r);
  EXPECT_TRUE(r.solved);
  EXPECT_EQ(r.generations, 3u);
  EXPECT_EQ(r.evaluations, 5u);
  EXPECT_EQ(r.neat_evaluations, 10u + 4u);  // the highest id of the two solvers
  EXPECT_EQ(r.species, 7u);
  EXPECT_EQ(r.hidden, 0u);  // genome 0, Sinew's first solver
  EXPECT_DOUBLE_EQ(r.epoch_seconds, 0.5);
}

BenchmarkRun solved_run(std::uint64_t evaluations, std::uint64_t neat, std::uint32_t generations,
                        std::size_t hidden, std::size_t links) {
  BenchmarkRun r;
  r.solved = true;
  r.evaluations = evaluations;
  r.neat_evaluations = neat;
  r.generations = generations;
  r.hidden = hidden;
  r.links = links;
  return r;
}

BenchmarkRun failed_run(std::uint64_t evaluations, std::uint32_t generations) {
  BenchmarkRun r;
  r.evaluations = evaluations;
  r.generations = generations;
  return r;
}

TEST(BenchmarkCount, TheAveragesAreOverTheSolvedRunsAlone) {
  const std::vector<BenchmarkRun> runs = {solved_run(300, 250, 2, 1, 5), failed_run(1500, 10),
                                          solved_run(600, 520, 4, 3, 7)};
  const BenchmarkRows rows = collect_runs(runs, 0, runs.size(), 7);
  EXPECT_EQ(rows.runs, 3u);
  EXPECT_EQ(rows.failures, 1u);
  EXPECT_EQ(rows.failed_seeds, " 8");  // seeds from 7
  EXPECT_EQ(rows.evals, (std::vector<double>{300, 600}));
  // solved/runs, failures, evaluations mean (sd), median, min, max,
  // generations, hidden (sd), links, NEAT 1.2.1's count, reference.
  EXPECT_EQ(benchmark_row("", rows, ""),
            "| 2/3 | 1 | 450 (212) | 450 | 300 | 600 | 3.0 | 2.00 (1.41) | 6.00 | 385 | - |\n");
  EXPECT_EQ(benchmark_row("7-9", rows, "published: 400"),
            "| 7-9 | 2/3 | 1 | 450 (212) | 450 | 300 | 600 | 3.0 | 2.00 (1.41) | 6.00 | 385 | "
            "published: 400 |\n");
  const BenchmarkRows none = collect_runs(runs, 1, 2, 7);
  EXPECT_EQ(benchmark_row("", none, ""),
            "| 0/1 | 1 | 0 (0) | 0 | 0 | 0 | 0.0 | 0.00 (0.00) | 0.00 | 0 | - |\n");
}

const std::string kHeader =
    "| solved | failures | evaluations mean (sd) | median | min | max | generations mean |"
    " hidden neurons mean (sd) | enabled links mean | NEAT 1.2.1 count mean | compare with |\n";
const std::string kRuleLine =
    "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
const char* kRule =
    "evaluations: every genome of every generation up to the solving one; NEAT 1.2.1's "
    "count: population x (generation - 1) + the winner's genome id\n";

TEST(BenchmarkCount, TheTableHasARowOfAllRunsAndOnePerBlock) {
  std::vector<BenchmarkRun> runs = {solved_run(100, 90, 1, 0, 3), solved_run(200, 150, 2, 1, 4),
                                    failed_run(300, 3), solved_run(400, 380, 4, 2, 5),
                                    solved_run(500, 420, 5, 0, 3)};
  for (BenchmarkRun& r : runs)
    r.epoch_seconds = 0.01 * (r.generations - 1);
  BenchmarkTableHead head{"xor-test", "XOR, a test", "", kXor, 100, 5, 2};
  const std::string table = benchmark_table(head, runs, 11, 1.5, 2);
  const std::string expected =
      std::string(
          "\nxor-test: XOR, a test\n"
          "population 100, 5 seeds from 11, at most 5 generations\n") +
      kHeader + kRuleLine +
      "| 4/5 | 1 | 300 (183) | 300 | 100 | 500 | 3.0 | 0.75 (0.96) | 3.75 | 260 | - |\n" +
      "\n| seeds " + kHeader + "| --- " + kRuleLine +  // the block table: a column in front
      "| 11-12 | 2/2 | 0 | 150 (71) | 150 | 100 | 200 | 1.5 | 0.50 (0.71) | 3.50 | 120 | - |\n"
      "| 13-14 | 1/2 | 1 | 400 (0) | 400 | 400 | 400 | 4.0 | 2.00 (0.00) | 5.00 | 380 | - |\n"
      "| 15-15 | 1/1 | 0 | 500 (0) | 500 | 500 | 500 | 5.0 | 0.00 (0.00) | 3.00 | 420 | - |\n" +
      kRule + "failed seeds: 13\n" +
      // 0 + 1 + 2 + 3 + 4 epochs (a run's last generation is not bred from), 10 ms each.
      "wall 1.5 s with 2 job(s); epoch() mean 10.000 ms over 10 epochs\n";
  EXPECT_EQ(table, expected);
}

TEST(BenchmarkCount, BlocksOnlyWhenTheyDivideTheRuns) {
  const std::vector<BenchmarkRun> runs = {solved_run(100, 90, 1, 0, 3),
                                          solved_run(200, 150, 2, 1, 4)};
  for (std::uint32_t block : {0u, 2u, 3u}) {
    BenchmarkTableHead head{"t", "d", "ref", kXor, 100, 5, block};
    const std::string table = benchmark_table(head, runs, 1, 0.0, 1);
    EXPECT_EQ(table.find("| seeds |"), std::string::npos) << block;
    EXPECT_NE(table.find("| ref |\n"), std::string::npos) << table;
    EXPECT_EQ(table.find("failed seeds"), std::string::npos) << table;
  }
  BenchmarkTableHead head{"t", "d", "ref", kXor, 100, 5, 1};
  const std::string table = benchmark_table(head, runs, 1, 0.0, 1);
  EXPECT_NE(table.find("\n| 1-1 | 1/1 |"), std::string::npos) << table;
  EXPECT_NE(table.find("\n| 2-2 | 1/1 |"), std::string::npos) << table;
}

TEST(BenchmarkCount, ChampionTestedTablesGiveTheSolversGeneralisation) {
  std::vector<BenchmarkRun> runs = {solved_run(2000, 1500, 2, 0, 4),
                                    solved_run(3000, 2400, 3, 1, 5), failed_run(4000, 4)};
  runs[0].generalization = 200;
  runs[1].generalization = 231;
  for (BenchmarkRun& r : runs)
    r.solve_tests = r.generations;
  BenchmarkTableHead head{"dpnv", "d", "", kDpnv, 1000, 4, 0};
  EXPECT_NE(benchmark_table(head, runs, 1, 0.0, 1)
                .find("generalisation of the solvers (of 625): mean 215.5, min 200, max 231; 9 "
                      "solve tests (one champion a generation, NEAT 1.2.1's rule)\n"),
            std::string::npos);
  // Not for a task without the test, nor without a solver.
  head.kind = kDpv;
  EXPECT_EQ(benchmark_table(head, runs, 1, 0.0, 1).find("generalisation"), std::string::npos);
  head.kind = kDpnv;
  const std::vector<BenchmarkRun> failed = {failed_run(4000, 4)};
  EXPECT_EQ(benchmark_table(head, failed, 1, 0.0, 1).find("generalisation"), std::string::npos);
}

TEST(BenchmarkCount, NoEpochsNoMean) {
  const std::vector<BenchmarkRun> runs = {solved_run(150, 1, 1, 0, 3)};
  BenchmarkTableHead head{"t", "d", "", kXor, 150, 100, 0};
  const std::string table = benchmark_table(head, runs, 1, 0.04, 1);
  EXPECT_TRUE(table.ends_with("wall 0.0 s with 1 job(s); epoch() mean 0.000 ms over 0 epochs\n"))
      << table;
}

}  // namespace
}  // namespace sinew::master
