#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "sinew/v1/wire.pb.h"

namespace spdlog {
class logger;
}

namespace sinew::master {

class Evolver;

// What one generation came to, for the progress line and callers.
struct GenerationReport {
  std::uint32_t generation = 0;
  std::uint32_t generations = 0;
  double best = 0.0;
  double mean = 0.0;
  double evaluations_per_second = 0.0;
  int workers = 0;
  double remaining_seconds = 0.0;  // estimate, from this run's pace so far
  // NEAT runs: the champion's enabled links and hidden neurons, the species.
  int connections = 0;
  int hidden_nodes = 0;
  int species = 0;
  int solved = 0;  // evaluations that solved a benchmark task
};

// What the record stage saw of a generation, for a tool that studies runs
// as they go (sinew-neat-bench); valid only during the call.
struct GenerationView {
  std::uint32_t generation = 0;
  std::span<const v1::Result> results;     // one per individual, trials combined
  const v1::Result* solve_test = nullptr;  // its champion's solve test, if one ran
  const Evolver* evolver = nullptr;        // the generation evaluated, before breeding
  double breed_seconds = 0;                // spent breeding it from the last one
};

// Whoever watches a run (as neat-python's reporters): the progress line,
// the dashboard, a study's log, sinew-neat-bench's counts. Each is told of
// every generation recorded, in order, on the run's own thread; a long
// observer holds the run up.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // A generation was recorded: what it came to, and the whole of it.
  virtual void on_generation(const GenerationReport& report, const GenerationView& view) = 0;
  // The run went back from generation `from` to `to` to undo a worker
  // proven to have lied (docs/reliability.md, "A liar undone").
  virtual void on_went_back(std::uint32_t from, std::uint32_t to) {
    (void)from;
    (void)to;
  }
};

// An observer of generations alone, from a function.
std::shared_ptr<RunObserver> observe_generations(
    std::function<void(const GenerationReport&, const GenerationView&)> f);

struct RunOptions {
  RunOptions() = default;
  // A run in `dir`, with no progress line (tests, tools).
  RunOptions(std::filesystem::path dir) : out_dir(std::move(dir)) {}  // NOLINT: implicit on purpose

  // The run directory; created, must not hold results. Empty: the run
  // writes no files (its results reach its observers alone).
  std::filesystem::path out_dir;
  // Told of each generation, in this order.
  std::vector<std::shared_ptr<RunObserver>> observers;
  // Continue the run in out_dir from its checkpoint instead of starting one.
  bool resume = false;
  // Where the run's own log lines go (a study gives each run its log.txt);
  // spdlog's default logger if empty.
  std::shared_ptr<spdlog::logger> log;
};

struct RunSummary {
  std::uint32_t generations_done = 0;
  double best_fitness = 0.0;
  std::uint32_t best_generation = 0;
  bool interrupted = false;
  bool solved = false;  // the last generation had a solver (benchmark tasks)
  // Times the run went back to undo a worker proven to have lied, and the
  // generations it did again for it (docs/reliability.md, "A liar undone").
  int went_back = 0;
  std::uint32_t generations_redone = 0;
};

}  // namespace sinew::master
