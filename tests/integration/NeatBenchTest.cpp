// sinew-neat-bench end to end: the issue's XOR and double-pole targets from
// fresh runs (the counts are seeded, so deterministic: the thresholds are
// the targets docs/neat.md states, not tuned to today's numbers), its
// command line and its study file (the counting rules themselves are tested
// without running it: tests/master/BenchmarkCountTest.cpp).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/BenchTable.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Row {
  int solved = -1;
  int runs = -1;
  int failures = -1;
  double mean = -1.0;  // evaluations of the solved runs
};

// The table row printed under the line "NAME: description".
Row row_of(const std::string& out, const std::string& name) {
  const std::vector<std::string> c = bench_row(out, name);
  Row r;
  // solved/runs, failures, mean (sd), ...
  if (c.size() < 3 || std::sscanf(c[0].c_str(), " %d/%d", &r.solved, &r.runs) != 2)
    return {};
  r.failures = std::stoi(c[1]);
  r.mean = std::stod(c[2]);
  return r;
}

TEST(NeatBench, XorAndDoublePoleMeetTheIssuesTargets) {
  const auto r = run_program({neat_bench(), "xor-multineat", "xor-stanley", "dpv", "--jobs", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // XOR, population 150, 100 seeds: at most 2 failures, at most 2 x 4,755
  // evaluations, under MultiNEAT's own example parameters.
  const Row multineat = row_of(r.out, "xor-multineat");
  ASSERT_EQ(multineat.runs, 100) << r.out;
  EXPECT_LE(multineat.failures, 2) << r.out;
  EXPECT_EQ(multineat.solved + multineat.failures, 100);
  EXPECT_LE(multineat.mean, 2 * 4755.0) << r.out;
  // Issue 16: like for like with MultiNEAT (2024 head, the same parameters,
  // Stanley's criterion), which solves 100/100 at 3,441.
  EXPECT_EQ(multineat.failures, 0) << r.out;
  EXPECT_LE(multineat.mean, 3441.0) << r.out;

  // Stanley's vocabulary: within the published 2x too. Its failures are
  // 2.5% over 400 seeds (docs/neat.md), so this is a looser floor.
  const Row stanley = row_of(r.out, "xor-stanley");
  ASSERT_EQ(stanley.runs, 100) << r.out;
  EXPECT_GE(stanley.solved, 95) << r.out;
  EXPECT_LE(stanley.mean, 2 * 4755.0) << r.out;

  // Double pole with velocities, 20 seeds: all solved, at most 3 x 3,600.
  const Row dpv = row_of(r.out, "dpv");
  ASSERT_EQ(dpv.runs, 20) << r.out;
  EXPECT_EQ(dpv.solved, 20) << r.out;
  EXPECT_LE(dpv.mean, 3 * 3600.0) << r.out;
}

TEST(NeatBench, SameSeedsSameTable) {
  const std::vector<std::string> args = {neat_bench(), "xor-multineat", "--seeds",
                                         "10",         "--first-seed",  "7"};
  auto one = args;
  one.insert(one.end(), {"--jobs", "1"});
  auto two = args;
  two.insert(two.end(), {"--jobs", "2"});
  const auto a = run_program(one);
  const auto b = run_program(two);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const Row ra = row_of(a.out, "xor-multineat");
  const Row rb = row_of(b.out, "xor-multineat");
  ASSERT_EQ(ra.runs, 10) << a.out;
  EXPECT_EQ(ra.solved, rb.solved);
  EXPECT_EQ(ra.mean, rb.mean);
}

// --trace: a line per generation with the population's shape. Generation 0
// of the double pole without velocities is 1000 copies of the start genome
// (4 links, no hidden neuron, no self-loop) with weights uniform in +-1, so
// its mean absolute weight is 0.5 (within sampling noise); self-loops appear
// only by mutation.
TEST(NeatBench, TraceGivesEachGenerationsShape) {
  const auto r = run_program(
      {neat_bench(), "dpnv", "--seeds", "1", "--generations", "6", "--trace", "--jobs", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  int traced = 0;
  double last_loops = -1.0;
  while (std::getline(lines, line)) {
    unsigned gen = 0;
    double best = 0, hidden = 0, links = 0, loops = 0, weight = 0;
    int species = 0;
    if (std::sscanf(line.c_str(),
                    "seed 1 gen %u: best %lf, %d species, mean hidden %lf, mean enabled links "
                    "%lf, mean self-loops %lf, mean |weight| %lf",
                    &gen, &best, &species, &hidden, &links, &loops, &weight) != 7)
      continue;
    EXPECT_EQ(gen, static_cast<unsigned>(traced)) << line;
    EXPECT_GT(best, 0.0) << line;
    EXPECT_GE(species, 1) << line;
    if (gen == 0) {
      EXPECT_EQ(hidden, 0.0) << line;
      EXPECT_EQ(links, 4.0) << line;
      EXPECT_EQ(loops, 0.0) << line;
      EXPECT_NEAR(weight, 0.5, 0.02) << line;
    }
    last_loops = loops;
    ++traced;
  }
  EXPECT_EQ(traced, 6) << r.out;
  EXPECT_GT(last_loops, 0.0) << r.out;  // add-link makes the output's self-loop
}

TEST(NeatBench, BadArgumentsAreOneLineErrors) {
  const auto unknown = run_program({neat_bench(), "no-such-study"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_EQ(unknown.err, "sinew-neat-bench: unknown study 'no-such-study' (see --list)\n");

  // --set is sinew run's KEY=VALUE, checked against the schema.
  const auto set = run_program({neat_bench(), "xor-multineat", "--set", "neat.bogus=1"});
  EXPECT_EQ(set.exit_code, 2);
  EXPECT_THAT(set.err, HasSubstr("study xor-multineat: --set neat.bogus: unknown key"));
  EXPECT_EQ(std::count(set.err.begin(), set.err.end(), '\n'), 1) << set.err;
  const auto text = run_program({neat_bench(), "xor-multineat", "--set", "bogus: 1"});
  EXPECT_EQ(text.exit_code, 2);
  EXPECT_THAT(text.err, HasSubstr("--set 'bogus: 1': expected KEY=VALUE"));
  EXPECT_EQ(std::count(text.err.begin(), text.err.end(), '\n'), 1) << text.err;
  // Every study named is resolved before any runs.
  const auto late = run_program({neat_bench(), "xor-stanley", "no-such-study", "--seeds", "1"});
  EXPECT_EQ(late.exit_code, 2);
  EXPECT_EQ(late.out, "");

  const auto studies = run_program({neat_bench(), "xor-multineat", "--studies", "/nonexistent"});
  EXPECT_EQ(studies.exit_code, 2);
  EXPECT_EQ(studies.err, "sinew-neat-bench: /nonexistent: cannot open the study file\n");
}

// A study file of one's own: its config by absolute path, its overrides,
// seeds and blocks, run as the default; the command line's --set after it.
TEST(NeatBench, AStudyFileOfOnesOwn) {
  const fs::path dir = scratch_dir("neat-bench-studies");
  const fs::path file = dir / "mine.yml";
  std::ofstream(file) << "studies:\n"
                         "  - name: small-xor\n"
                         "    description: XOR at population 60\n"
                         "    config: "
                      << (source_dir() / "configs" / "benchmarks" / "xor_stanley.yaml").string()
                      << "\n"
                         "    set: [neat.population=60, generations=40]\n"
                         "    seeds: 3\n"
                         "    block: 2\n"
                         "    reference: a figure\n"
                         "    default: true\n"
                         "  - name: not-run\n"
                         "    description: not a default\n"
                         "    config: elsewhere.yaml\n";
  const auto r = run_program({neat_bench(), "--studies", file.string(), "--jobs", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\nsmall-xor: XOR at population 60\n"
                               "population 60, 3 seeds from 1, at most 40 generations\n"));
  EXPECT_THAT(r.out, HasSubstr("\n| 1-2 | "));
  EXPECT_THAT(r.out, HasSubstr("\n| 3-3 | "));
  EXPECT_THAT(r.out, HasSubstr(" | a figure |\n"));
  EXPECT_EQ(r.out.find("not-run"), std::string::npos) << r.out;

  const auto set = run_program({neat_bench(), "--studies", file.string(), "small-xor", "--set",
                                "neat.population=30", "--seeds", "1"});
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_THAT(set.out, HasSubstr("population 30, 1 seeds from 1, at most 40 generations\n"));

  const auto list = run_program({neat_bench(), "--studies", file.string(), "--list"});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_THAT(list.out, HasSubstr("not-run                        not a default (100 seeds; "
                                  "elsewhere.yaml)\n"));
}

TEST(NeatBench, ListNamesEveryStudyWithItsConfig) {
  const auto r = run_program({neat_bench(), "--list"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* study :
       {"xor-multineat ", "xor-multineat-scored ", "xor-multineat-earlier ",
        "xor-multineat-earlier-step03 ", "xor-table71 ", "xor-stanley ", "dpv ",
        "xor-multineat-300 ", "xor-multineat-scored-300 ", "dpnv ", "pole1 ", "dpv-multineat "}) {
    EXPECT_THAT(r.out, HasSubstr(study));
  }
  EXPECT_THAT(r.out, HasSubstr("xor_multineat_example.yaml"));
  EXPECT_THAT(r.out, HasSubstr("xor_multineat_example_earlier.yaml"));
}

}  // namespace
}  // namespace sinew::test
