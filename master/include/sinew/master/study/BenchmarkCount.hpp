#pragma once

// NEAT 1.2.1's counting rules, as sinew-neat-bench (docs/neat.md,
// "Benchmarks") turns a benchmark study's runs into its table: what one
// generation adds to a run's count, which genome solved and which one NEAT's
// experiment reports, and the table's rows (solved of runs, the failures,
// the summaries of the solved runs, a row per block of seeds).
//
// The rules read plain facts of a generation (BenchmarkGeneration), so each
// one is tested on constructed inputs (tests/master/BenchmarkCountTest.cpp);
// count_generation(kind, GenerationView, ...) reads those facts from the run
// loop's view.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "sinew/master/evolution/Evolver.hpp"
#include "sinew/v1/config.pb.h"
#include "sinew/v1/wire.pb.h"

namespace sinew::master {

struct GenerationView;

// One run of a study, as its generations were counted.
struct BenchmarkRun {
  bool solved = false;
  std::uint64_t evaluations = 0;  // genomes evaluated up to and including the solving generation
  std::uint64_t neat_evaluations = 0;  // as NEAT 1.2.1 counts them (see count_generation)
  std::uint32_t generations = 0;       // generations evaluated
  std::size_t hidden = 0;              // hidden neurons of the first solver
  std::size_t links = 0;               // enabled links of the first solver
  std::uint32_t generalization = 0;    // champion-tested tasks: the solver's starts survived
  std::uint32_t solve_tests = 0;       // champion-tested tasks: solve tests run
  double epoch_seconds = 0.0;          // time spent breeding
  std::size_t species = 0;             // at the last generation
};

// What one evaluated generation tells the count.
struct BenchmarkGeneration {
  std::uint32_t generation = 0;             // 0-based
  std::span<const v1::Result> results;      // one per genome, in Sinew's order
  const v1::Result* solve_test = nullptr;   // the tested champion's solve test, if one ran
  std::span<const std::uint64_t> neat_ids;  // NEAT 1.2.1's id of each genome; empty: its index
  int species = 0;
  double breed_seconds = 0.0;  // spent breeding it from the last one
};

// The solvers of a generation, as indices into its results (-1: none).
struct BenchmarkSolvers {
  std::ptrdiff_t first = -1;   // Sinew's first solver, in its order: its size is reported
  std::ptrdiff_t winner = -1;  // the one NEAT 1.2.1's experiment reports: its id is counted
};

// Who solved. With a solve test (one champion a generation, NEAT 1.2.1's
// rule for champion-tested tasks) only the tested champion can: if the test
// has the metric solved = 1, it is both first and winner. Otherwise every
// genome whose result has solved = 1 solved; NEAT 1.2.1's experiment walks
// them in id order and reports the last (xor_epoch, pole1_epoch), the first
// in the double pole with velocities (pole2_epoch: its champion, the first
// of the top fitness).
BenchmarkSolvers find_solvers(v1::BenchmarkTaskConfig::Kind kind, const BenchmarkGeneration& g);

// Adds generation g to run r: its generations, its evaluations (every genome
// of every generation so far), breeding time, species and solve tests. If
// the generation solved, r is solved with the first solver's size
// (size_of(first)), the tested champion's generalisation, and NEAT 1.2.1's
// count: population x generation (0-based, so the generations before) + the
// winner's id.
void count_generation(v1::BenchmarkTaskConfig::Kind kind, const BenchmarkGeneration& g,
                      const std::function<GenomeSize(std::size_t)>& size_of, BenchmarkRun& r);

// The same from the run loop's view of a generation: its Evolver gives NEAT
// 1.2.1's ids, the species and the solver's size.
void count_generation(v1::BenchmarkTaskConfig::Kind kind, const GenerationView& g, BenchmarkRun& r);

// The runs of runs[begin, end) (seeds first_seed + begin, ...): how many,
// the failures and their seeds, and the solved runs' figures.
struct BenchmarkRows {
  std::uint32_t runs = 0;
  std::uint32_t failures = 0;
  std::string failed_seeds;  // " 4 17", each seed after a space
  std::vector<double> evals, neat_evals, gens, hidden, links, generalization;
};
BenchmarkRows collect_runs(std::span<const BenchmarkRun> runs, std::size_t begin, std::size_t end,
                           std::uint64_t first_seed);

// One table row, with its newline: (label |) solved/runs, failures, Sinew's
// evaluations (mean (sd), median, min, max), generations mean, hidden
// neurons mean (sd), enabled links mean, NEAT 1.2.1's count mean, and what
// it compares with ("-" for nothing).
std::string benchmark_row(const std::string& label, const BenchmarkRows& rows,
                          const std::string& reference);

// What a study's table says of the study.
struct BenchmarkTableHead {
  std::string name;
  std::string description;
  std::string reference;  // the figure every row compares with
  v1::BenchmarkTaskConfig::Kind kind = v1::BenchmarkTaskConfig::XOR;
  int population = 0;
  int generations = 0;      // at most, per run
  std::uint32_t block = 0;  // > 0 (and below the runs): also a row per block of this many seeds
};

// The study's whole table as sinew-neat-bench prints it: the title, the
// population and seeds, the row of all runs, the block rows, the counting
// rule, the solvers' generalisation (champion-tested tasks), the failed
// seeds, and the wall time with the mean breeding time per epoch (the last
// generation of a run is not bred from).
std::string benchmark_table(const BenchmarkTableHead& head, std::span<const BenchmarkRun> runs,
                            std::uint64_t first_seed, double wall_seconds, unsigned jobs);

}  // namespace sinew::master
