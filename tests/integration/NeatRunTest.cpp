// NEAT through `sinew run` and `sinew experiment` with real processes: every
// shipped config runs in a short form, hybrid runs are deterministic across
// worker counts and exact across a resume, champions re-evaluate bit for
// bit, benchmark tasks stop when solved, and a study writes its summaries.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "sinew/v1/wire.pb.h"
#include "support/BenchTable.hpp"
#include "support/Champions.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path config(const std::string& relative) {
  return source_dir() / "configs" / relative;
}

std::vector<std::string> run_args(const fs::path& cfg, const fs::path& out,
                                  std::vector<std::string> extra) {
  std::vector<std::string> a{sinew(), "run", cfg.string(), "--out", out.string(), "--quiet"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// The header and the rows of a CSV file.
std::vector<std::vector<std::string>> csv(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::stringstream s(line);
    while (std::getline(s, cell, ','))
      cells.push_back(cell);
    if (!line.empty() && line.back() == ',')
      cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

std::string column(const std::vector<std::vector<std::string>>& t, std::size_t row,
                   const std::string& name) {
  const auto& h = t.front();
  const auto it = std::find(h.begin(), h.end(), name);
  EXPECT_NE(it, h.end()) << name;
  if (it == h.end())
    return "";
  return t.at(row).at(static_cast<std::size_t>(it - h.begin()));
}

// sinew-eval replays the run's best champion to its recorded fitness, bit
// for bit.
void expect_champion_reproduces(const fs::path& run) {
  const fs::path best = run / "champions" / "best.json";
  const auto e = run_program(
      {evaluator(), "--config", (run / "config.yaml").string(), "--champion", best.string()});
  ASSERT_EQ(e.exit_code, 0) << run << "\n" << e.out << e.err;
  EXPECT_EQ(printed_fitness(e.out), read_champion(best).fitness()) << run << "\n" << e.out;
}

// A test name from a parameter's config file: "chapter7/hexapod_sc.yaml"
// becomes chapter7_hexapod_sc.
template <typename Param>
std::string name_of_file(const ::testing::TestParamInfo<Param>& param) {
  std::string n = param.param.file;
  n = n.substr(0, n.find(".yaml"));
  for (char& ch : n) {
    if (!std::isalnum(static_cast<unsigned char>(ch)))
      ch = '_';
  }
  return n;
}

struct Shipped {
  const char* file;
  std::vector<std::string> shorten;
};

// GetParam() in test output: the config's file, not the struct's bytes.
void PrintTo(const Shipped& s, std::ostream* os) {
  *os << s.file;
}

// Every experiment config under configs/, shortened: 2 generations of a
// tiny population (and a short evaluation for robots).
class ShippedConfig : public ::testing::TestWithParam<Shipped> {};

TEST_P(ShippedConfig, RunsEndToEndInShortForm) {
  const Shipped& c = GetParam();
  std::string name = c.file;
  std::replace(name.begin(), name.end(), '/', '-');
  const fs::path out = scratch_dir("shipped-" + name) / "run";
  std::vector<std::string> extra{"--generations", "2", "--workers", "1"};
  extra.insert(extra.end(), c.shorten.begin(), c.shorten.end());
  const auto r = run_program(run_args(config(c.file), out, extra));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto t = csv(out / "generations.csv");
  ASSERT_GE(t.size(), 2u);  // benchmark tasks may stop when solved
  EXPECT_LE(t.size(), 3u);
  for (std::size_t row = 1; row < t.size(); ++row) {
    EXPECT_EQ(column(t, row, "unstable"), "0") << c.file;
    EXPECT_EQ(column(t, row, "invalid"), "0") << c.file;
    EXPECT_EQ(column(t, row, "failed"), "0") << c.file;
  }
  expect_champion_reproduces(out);
}

const std::vector<std::string> kRobotShort{"--set", "scenario.duration=0.4"};
std::vector<std::string> neat_short(int population) {
  return {"--set", "neat.population=" + std::to_string(population), "--set",
          "scenario.duration=0.4"};
}
// Chapter 3: 1.5 s with the first fitness sample after 0.5 s.
std::vector<std::string> fish_short(int population) {
  return {"--set", "neat.population=" + std::to_string(population),
          "--set", "scenario.duration=1.5",
          "--set", "scenario.station_keeping.transient=0.5"};
}

// The hopper: 6 genomes, 0.4 s each, on a ring of radius 1 (radius 5 would
// cover a ring of 6: panmictic).
std::vector<std::string> hopper_short() {
  return {"--set", "ga.population=6",      "--set", "ga.ring_radius=1",
          "--set", "scenario.duration=0.4"};
}

// The amphibian: 6 genomes, 0.4 s in each medium.
std::vector<std::string> amphibian_short() {
  return {"--set", "ga.population=6", "--set", "scenario.duration=0.4"};
}

const std::vector<Shipped>& shipped() {
  static const std::vector<Shipped> configs{
      Shipped{"quickstart.yaml", {"--set", "ga.population=6", "--set", "scenario.duration=0.4"}},
      Shipped{"chapter6/dmm_sinusoid.yaml",
              {"--set", "ga.population=6", "--set", "scenario.duration=0.4"}},
      Shipped{"chapter6/ann_sinusoid.yaml", neat_short(6)},
      Shipped{"chapter5/hopper_no_tail.yaml", hopper_short()},
      Shipped{"chapter5/hopper_fixed_tail.yaml", hopper_short()},
      Shipped{"chapter5/hopper_actuated_tail.yaml", hopper_short()},
      Shipped{"chapter5/hopper_ghost_tail.yaml", hopper_short()},
      Shipped{"chapter5/hopper_evolved_tail.yaml", hopper_short()},
      Shipped{"chapter7/quadruped_sc.yaml", neat_short(6)},
      Shipped{"chapter7/quadruped_ic.yaml", neat_short(6)},
      Shipped{"chapter7/quadruped_ann.yaml", neat_short(6)},
      Shipped{"chapter7/hexapod_sc.yaml", neat_short(6)},
      Shipped{"chapter7/hexapod_ic.yaml", neat_short(6)},
      Shipped{"chapter7/hexapod_ann.yaml", neat_short(6)},
      Shipped{"chapter8/worm_sc.yaml", neat_short(6)},
      Shipped{"chapter8/worm_ic.yaml", neat_short(6)},
      Shipped{"chapter8/worm_ann.yaml", neat_short(6)},
      Shipped{"chapter4/land.yaml", amphibian_short()},
      Shipped{"chapter4/water.yaml", amphibian_short()},
      Shipped{"chapter4/both.yaml", amphibian_short()},
      Shipped{"chapter3/trial1_front.yaml", fish_short(6)},
      Shipped{"chapter3/trial2_rear.yaml", fish_short(6)},
      Shipped{"chapter3/trial3_side.yaml", fish_short(6)},
      Shipped{"chapter3/trial4_45deg.yaml", fish_short(6)},
      Shipped{"chapter3/sweeping.yaml", fish_short(6)},
      Shipped{"benchmarks/xor_stanley.yaml", {"--set", "neat.population=20"}},
      Shipped{"benchmarks/xor_multineat_example.yaml", {"--set", "neat.population=20"}},
      Shipped{"benchmarks/xor_multineat_example_earlier.yaml", {"--set", "neat.population=20"}},
      Shipped{"benchmarks/xor_table71.yaml", {"--set", "neat.population=20"}},
      Shipped{"benchmarks/double_pole.yaml",
              {"--set", "neat.population=20", "--set", "scenario.task.max_steps=2000"}},
      Shipped{"benchmarks/double_pole_no_velocities.yaml",
              {"--set", "neat.population=20", "--set", "scenario.task.max_steps=2000"}},
      Shipped{"benchmarks/single_pole.yaml",
              {"--set", "neat.population=20", "--set", "scenario.task.max_steps=2000"}}};
  return configs;
}

INSTANTIATE_TEST_SUITE_P(Configs, ShippedConfig, ::testing::ValuesIn(shipped()),
                         name_of_file<Shipped>);

struct Plan {
  const char* file;
  std::vector<std::string> shorten;
  int runs;
};

void PrintTo(const Plan& p, std::ostream* os) {
  *os << p.file;
}

const std::vector<Plan>& study_plans() {
  static const std::vector<Plan> plans{
      Plan{"chapter6/study.plan.yaml", {"--set", "scenario.duration=0.2"}, 2},
      Plan{"chapter3/station.plan.yaml", fish_short(4), 5},
      Plan{"studies/station_reduced.plan.yaml", fish_short(4), 2},
      Plan{"studies/station_oscillation.plan.yaml", fish_short(4), 4},
      Plan{"chapter5/hopper.plan.yaml",
           {"--set", "ga.population=4", "--set", "scenario.duration=0.2"},
           5},
      Plan{"studies/hopper_reduced.plan.yaml",
           {"--set", "ga.population=4", "--set", "scenario.duration=0.2"},
           5},
      Plan{"chapter4/amphibian.plan.yaml",
           {"--set", "ga.population=4", "--set", "scenario.duration=0.2"},
           3},
      Plan{"studies/amphibian_reduced.plan.yaml",
           {"--set", "ga.population=4", "--set", "scenario.duration=0.2"},
           3},
      Plan{"studies/chapter6_reduced.plan.yaml", {"--set", "scenario.duration=0.2"}, 2},
      Plan{"chapter7/quadruped.plan.yaml", neat_short(4), 3},
      Plan{"chapter7/hexapod.plan.yaml", neat_short(4), 3},
      Plan{"chapter8/worm.plan.yaml", neat_short(4), 36},
      Plan{"studies/hexapod_reduced.plan.yaml", neat_short(4), 3},
      Plan{"studies/worm_reduced.plan.yaml", neat_short(4), 12},
      Plan{"studies/worm_budget.plan.yaml", neat_short(4), 6},
      Plan{"studies/hopper_budget.plan.yaml",
           {"--set", "ga.population=4", "--set", "scenario.duration=0.2"},
           2}};
  return plans;
}

// Every shipped config is in the list above (a new one must be added).
TEST(ShippedConfigs, AllAreCovered) {
  std::set<std::string> listed, plans;
  for (const auto& c : shipped())
    listed.insert(c.file);
  for (const auto& p : study_plans())
    plans.insert(p.file);
  for (const auto& e : fs::recursive_directory_iterator(source_dir() / "configs")) {
    if (e.path().extension() != ".yaml")
      continue;
    const std::string relative = fs::relative(e.path(), source_dir() / "configs").string();
    if (relative.ends_with(".plan.yaml")) {
      EXPECT_TRUE(plans.contains(relative)) << relative << " is not run by StudyPlans";
      continue;
    }
    EXPECT_TRUE(listed.contains(relative)) << relative << " is not run by ShippedConfig";
  }
}

std::vector<std::string> hybrid_run(const fs::path& out, int workers) {
  return run_args(
      config("chapter7/hexapod_sc.yaml"), out,
      {"--generations", "4", "--workers", std::to_string(workers), "--set", "neat.population=12",
       "--set", "scenario.duration=0.5", "--set", "checkpoint_every=1"});
}

TEST(NeatRun, HybridOutputsDoNotDependOnTheWorkerCount) {
  const fs::path dir = scratch_dir("neat-hybrid-workers");
  const auto one = run_program(hybrid_run(dir / "one", 1));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = run_program(hybrid_run(dir / "two", 2));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(expect_same_outputs(dir / "one", dir / "two"), 3 + 4 + 1);  // + best.json
  const auto t = csv(dir / "one" / "generations.csv");
  ASSERT_EQ(t.size(), 5u);
  // Evolution did something: the champion moved and NEAT reports its size.
  EXPECT_GT(std::stod(column(t, 4, "best_fitness")), 0.0);
  EXPECT_GT(std::stoi(column(t, 4, "best_connections")), 0);
  EXPECT_GE(std::stoi(column(t, 4, "species")), 1);
  EXPECT_GT(std::stod(column(t, 4, "best_mean_torso_height")), 0.0);
  expect_champion_reproduces(dir / "one");
}

TEST(NeatRun, ResumeAfterAnInterruptionIsExact) {
  const fs::path dir = scratch_dir("neat-resume");
  auto longer = [](const fs::path& out) {
    auto a = hybrid_run(out, 1);
    a[static_cast<std::size_t>(std::find(a.begin(), a.end(), "--generations") - a.begin()) + 1] =
        "10";
    return a;
  };
  const auto whole = run_program(longer(dir / "whole"));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  // Interrupt a second run after its second generation, then resume it.
  Background master(longer(dir / "cut"), dir / "cut.log");
  for (int i = 0; i < 1200 && csv_rows(dir / "cut" / "generations.csv") < 2; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  master.signal(SIGINT);
  ASSERT_EQ(master.wait(std::chrono::seconds(60)), 130) << read_file(dir / "cut.log");
  ASSERT_LT(csv_rows(dir / "cut" / "generations.csv"), 10);
  const auto resumed = run_program(
      {sinew(), "run", "--resume", (dir / "cut").string(), "--workers", "1", "--quiet"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(expect_same_outputs(dir / "whole", dir / "cut"), 3 + 10 + 1);
}

// Several trials per genome: each under its own seed, averaged; the run is
// still independent of the worker count, and sinew-eval replays the mean.
TEST(NeatRun, TrialsAreAveragedAndReplayed) {
  const fs::path dir = scratch_dir("neat-trials");
  auto args = [&](const fs::path& out, int workers) {
    return run_args(config("chapter7/hexapod_ic.yaml"), out,
                    {"--generations", "3", "--workers", std::to_string(workers), "--set",
                     "neat.population=8", "--set", "scenario.duration=0.5", "--set", "trials=3"});
  };
  const auto one = run_program(args(dir / "one", 1));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = run_program(args(dir / "two", 2));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  expect_same_outputs(dir / "one", dir / "two");
  const auto t = csv(dir / "one" / "generations.csv");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(column(t, 3, "evaluations"), std::to_string(3 * 8 * 3));
  expect_champion_reproduces(dir / "one");
  // One trial's seed alone gives that trial, not the mean.
  const fs::path best = dir / "one" / "champions" / "best.json";
  const v1::ChampionRecord record = read_champion(best);
  const auto single =
      run_program({evaluator(), "--config", (dir / "one" / "config.yaml").string(), "--champion",
                   best.string(), "--seed", std::to_string(record.seed())});
  ASSERT_EQ(single.exit_code, 0) << single.err;
  EXPECT_NE(printed_fitness(single.out), record.fitness());
}

TEST(NeatRun, BenchmarkTaskStopsWhenSolved) {
  const fs::path out = scratch_dir("neat-xor") / "run";
  const auto r = run_program(run_args(config("benchmarks/xor_multineat_example.yaml"), out,
                                      {"--workers", "1", "--seed", "3"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto t = csv(out / "generations.csv");
  ASSERT_GE(t.size(), 2u);
  ASSERT_LT(t.size(), 102u) << "XOR was not solved within 100 generations";
  EXPECT_NE(column(t, t.size() - 1, "solved"), "0");
  for (std::size_t row = 1; row + 1 < t.size(); ++row)
    EXPECT_EQ(column(t, row, "solved"), "0");
  expect_champion_reproduces(out);
}

// The double pole without velocities: `sinew run` solve-tests one champion a
// generation by NEAT 1.2.1's rule (not every genome), as sinew-neat-bench
// does, so the two solve a seed at the same generation after the same
// evaluations, and the solver replays. Seed 37 solves in 9 generations of
// 1000 (a few seconds).
TEST(NeatRun, DoublePoleWithoutVelocitiesIsSolvedWhereTheBenchSolvesIt) {
  const std::string seed = "37";
  const fs::path out = scratch_dir("neat-dpnv") / "run";
  const auto r = run_program(run_args(config("benchmarks/double_pole_no_velocities.yaml"), out,
                                      {"--workers", "2", "--seed", seed}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto bench =
      run_program({neat_bench(), "dpnv", "--seeds", "1", "--first-seed", seed, "--jobs", "1"});
  ASSERT_EQ(bench.exit_code, 0) << bench.err;
  const auto cells = bench_row(bench.out, "dpnv");
  ASSERT_GE(cells.size(), 7u) << bench.out;
  ASSERT_EQ(cells[0], " 1/1 ") << bench.out;  // solved
  const auto t = csv(out / "generations.csv");
  ASSERT_GE(t.size(), 2u);
  const std::size_t last = t.size() - 1;
  EXPECT_EQ(column(t, last, "solved"), "1");
  for (std::size_t row = 1; row < last; ++row)
    EXPECT_EQ(column(t, row, "solved"), "0") << "generation " << row - 1;
  // The bench's mean evaluations (one run: its own) and generations.
  EXPECT_EQ(std::stod(column(t, last, "evaluations")), std::stod(cells[2])) << bench.out;
  EXPECT_EQ(static_cast<double>(last), std::stod(cells[6])) << bench.out;
  EXPECT_LE(last, 20u) << "the seed no longer solves quickly: pick another";

  // The solver, with its solve test's metrics; sinew-eval --solve-test
  // reproduces them.
  const fs::path solver = out / "champions" / "solver.json";
  ASSERT_TRUE(fs::exists(solver));
  const v1::ChampionRecord record = read_champion(solver);
  double generalization = -1.0;
  for (const auto& m : record.metrics()) {
    if (m.name() == "generalization")
      generalization = m.value();
  }
  EXPECT_GE(generalization, 200.0);
  const auto replay = run_program({evaluator(), "--config", (out / "config.yaml").string(),
                                   "--champion", solver.string(), "--solve-test"});
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  EXPECT_THAT(replay.out, HasSubstr("solved 1\n"));
  EXPECT_EQ(printed_fitness(replay.out), record.fitness());
  char expected[64];
  std::snprintf(expected, sizeof expected, "generalization %.17g\n", generalization);
  EXPECT_THAT(replay.out, HasSubstr(expected));
}

// Chapter 3, sec. 3.4: a champion evolved in trial 1's flow re-evaluated
// in the sweeping flow is one sinew-eval command with --set; it reproduces
// its own flow's fitness without it.
TEST(NeatRun, ATrial1ChampionReEvaluatesInTheSweepingFlow) {
  const fs::path out = scratch_dir("fish-sweeping") / "run";
  const auto r = run_program(run_args(config("chapter3/trial1_front.yaml"), out, [] {
    auto a = fish_short(6);
    a.insert(a.end(), {"--generations", "2", "--workers", "1"});
    return a;
  }()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_champion_reproduces(out);
  const fs::path best = out / "champions" / "best.json";
  const auto swept =
      run_program({evaluator(), "--config", (out / "config.yaml").string(), "--champion",
                   best.string(), "--set", "scenario.water.flow.kind=sweeping", "--set",
                   "scenario.water.flow.sweep_period=1.5"});
  ASSERT_EQ(swept.exit_code, 0) << swept.err;
  EXPECT_THAT(swept.out, HasSubstr("outcome OUTCOME_OK"));
  EXPECT_NE(printed_fitness(swept.out), read_champion(best).fitness());
  const auto bad =
      run_program({evaluator(), "--config", (out / "config.yaml").string(), "--champion",
                   best.string(), "--set", "scenario.water.flow.kind=whirlpool"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("kind"));
}

TEST(NeatRun, ConfigErrorsNameTheKey) {
  const fs::path dir = scratch_dir("neat-errors");
  const auto both = run_program(
      {sinew(), "config", config("chapter7/hexapod_sc.yaml").string(), "--set", "ga.population=5"});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_THAT(both.err, HasSubstr("ga"));
  std::ofstream(dir / "bad.yaml") << "neat: {population: 10}\n";
  const auto dmm_neat = run_program({sinew(), "config", (dir / "bad.yaml").string()});
  EXPECT_EQ(dmm_neat.exit_code, 2);
  EXPECT_THAT(dmm_neat.err, HasSubstr("neat"));
}

class StudyPlans : public ::testing::TestWithParam<Plan> {};

TEST_P(StudyPlans, RunOnceEachAndSummarise) {
  const Plan& p = GetParam();
  std::string name = p.file;
  std::replace(name.begin(), name.end(), '/', '-');
  const fs::path out = scratch_dir("plan-" + name) / "study";
  std::vector<std::string> a{sinew(),
                             "experiment",
                             config(p.file).string(),
                             "--out",
                             out.string(),
                             "--replicates",
                             "1",
                             "--generations",
                             "1",
                             "--workers",
                             "1",
                             "--quiet"};
  a.insert(a.end(), p.shorten.begin(), p.shorten.end());
  const auto r = run_program(a, std::chrono::seconds(600));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = csv(out / "summary.csv");
  EXPECT_EQ(static_cast<int>(summary.size()) - 1, p.runs);
  EXPECT_TRUE(fs::exists(out / "curves.csv"));
  const std::string comparison = read_file(out / "comparison.md");
  EXPECT_THAT(comparison, HasSubstr("| treatment |"));
  // Network sizes are tabled where some champion is a network, and only there.
  bool networks = false;
  for (std::size_t row = 1; row < summary.size(); ++row)
    networks = networks || std::stoi(column(summary, row, "best_connections")) > 0;
  EXPECT_EQ(comparison.find("connections") != std::string::npos, networks) << comparison;
}

INSTANTIATE_TEST_SUITE_P(Configs, StudyPlans, ::testing::ValuesIn(study_plans()),
                         name_of_file<Plan>);

TEST(Study, ContinuesWhereItStoppedAndSkipsFinishedRuns) {
  const fs::path out = scratch_dir("study-continue") / "study";
  const std::vector<std::string> a{sinew(),
                                   "experiment",
                                   config("chapter7/hexapod.plan.yaml").string(),
                                   "--out",
                                   out.string(),
                                   "-r",
                                   "2",
                                   "-g",
                                   "2",
                                   "-w",
                                   "1",
                                   "--quiet",
                                   "--set",
                                   "neat.population=4",
                                   "--set",
                                   "scenario.duration=0.2"};
  ASSERT_EQ(run_program(a).exit_code, 0);
  const std::string before = read_file(out / "summary.csv");
  const auto again = run_program(a);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr("6 done"));
  EXPECT_EQ(read_file(out / "summary.csv"), before);
  // A changed override does not mix runs of two configs in one study.
  auto changed = a;
  changed.back() = "scenario.duration=0.3";
  const auto refused = run_program(changed);
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_THAT(refused.err, HasSubstr("another config"));
}

// External workers serve a whole study: one master, bound once, runs every
// run of it (the three treatments' scenarios interleaved) on one session.
TEST(Study, ExternalWorkersServeTheWholeStudyInOneSession) {
  const fs::path dir = scratch_dir("study-external");
  const std::string endpoint = loopback_endpoint(__LINE__);
  Background w({worker(), "--connect", endpoint, "--id", "study-ext"}, dir / "worker.log");
  const auto r = run_program(
      {sinew(), "experiment", config("chapter7/hexapod.plan.yaml").string(), "--out",
       (dir / "study").string(), "-r", "2", "-g", "2", "--set", "neat.population=6", "--set",
       "scenario.duration=0.3", "--workers", "0", "--bind", endpoint, "--quiet"},
      std::chrono::seconds(120));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(csv(dir / "study" / "summary.csv").size(), 1u + 6);
  w.signal(SIGTERM);
  EXPECT_EQ(w.wait(std::chrono::seconds(10)), 0);
  const std::string log = read_file(dir / "worker.log");
  std::size_t welcomes = 0;
  for (auto at = log.find("welcomed by"); at != std::string::npos;
       at = log.find("welcomed by", at + 1)) {
    ++welcomes;
  }
  EXPECT_EQ(welcomes, 1u) << log;
}

}  // namespace
}  // namespace sinew::test
