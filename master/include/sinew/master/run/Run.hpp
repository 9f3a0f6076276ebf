#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sinew/master/pool/BatchEvaluator.hpp"
#include "sinew/v1/checkpoint.pb.h"
#include "sinew/v1/config.pb.h"

namespace spdlog {
class logger;
}

namespace sinew::master {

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

class Evolver;

// What the record stage saw of a generation, for a tool that studies runs
// as they go (sinew-neat-bench); valid only during the call.
struct GenerationView {
  std::uint32_t generation = 0;
  std::span<const v1::Result> results;     // one per individual, trials combined
  const v1::Result* solve_test = nullptr;  // its champion's solve test, if one ran
  const Evolver* evolver = nullptr;        // the generation evaluated, before breeding
  double breed_seconds = 0;                // spent breeding it from the last one
};

struct RunOptions {
  RunOptions() = default;
  // A run in `dir`, with no progress line (tests, tools).
  RunOptions(std::filesystem::path dir) : out_dir(std::move(dir)) {}  // NOLINT: implicit on purpose

  // The run directory; created, must not hold results. Empty: the run
  // writes no files (its results reach `observe` alone).
  std::filesystem::path out_dir;
  // Called after each generation (the progress line). May be empty.
  std::function<void(const GenerationReport&)> on_generation;
  // Also called after each generation, with the whole of it. May be empty.
  std::function<void(const GenerationView&)> observe;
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

// Creates the run directory, or throws sinew::Error naming it if it cannot be
// created, already holds a run, or holds other files (ConfigError: a run
// never writes beside a user's files). Writes the resolved config as
// config.yaml, last: a directory with config.yaml is a run, resumable at once.
void prepare_run_directory(const std::filesystem::path& dir, const v1::ExperimentConfig& config);

// Loads a run directory's resolved config, for --resume. Throws
// ConfigError naming the directory if it holds no run (no config.yaml).
v1::ExperimentConfig load_run_config(const std::filesystem::path& dir);

// The run directories (holding config.yaml) at or below `dir`, in path
// order: `dir` itself if it is a run. Throws ConfigError naming `dir` if it is
// not a directory or holds no run.
std::vector<std::filesystem::path> find_runs(const std::filesystem::path& dir);

// `config` (the run in `dir`'s) with `generations` generations, saved as the
// run's config.yaml, so a finished run continues as if started with that many.
// Throws ConfigError if `generations` is below the run's, and sinew::Error if
// the run's checkpoint belongs to another config; config.yaml is then left
// as it was.
v1::ExperimentConfig extend_run(const std::filesystem::path& dir, v1::ExperimentConfig config,
                                int generations);

// Which config a run's checkpoints belong to: a hash of everything but
// `generations` (a finished run extended keeps its checkpoints), and only of
// the values that differ from the schema's defaults, so a key that a later
// version adds, at its default, leaves the runs made before it resumable.
std::uint64_t config_identity(v1::ExperimentConfig config);

// Whether `checkpoint` belongs to `config`: by config_identity, or by the
// hash that checkpoints written before it carry (of the YAML of every value,
// so they resume under the same schema they were written with).
bool belongs_to(const v1::RunCheckpoint& checkpoint, const v1::ExperimentConfig& config);

// Throws sinew::Error naming the checkpoint and config.yaml of the run in
// `dir` unless `checkpoint` belongs to `config`.
void require_belongs(const v1::RunCheckpoint& checkpoint, const v1::ExperimentConfig& config,
                     const std::filesystem::path& dir);

// The checkpoint in `file`, or nothing if there is none yet. Throws
// sinew::Error naming the file if it is empty, truncated or damaged.
std::optional<v1::RunCheckpoint> read_checkpoint(const std::filesystem::path& file);

// The checkpoint of the run in `dir`: its last recorded generation, for the
// analyses that read it. Throws sinew::Error naming the run if it has none
// yet, or naming the file if it is damaged.
v1::RunCheckpoint read_final_generation(const std::filesystem::path& dir);

// Runs an experiment (GA or NEAT) to the end (or until the evaluator is interrupted),
// writing into a prepared run directory:
//   generations.csv  one row per generation, deterministic columns only
//   species.csv      NEAT runs: each generation's species by id and size
//   timings.csv      wall time, evaluations per second, workers: not deterministic
//   champions/gen_NNNNN.json  each generation's best (a v1::ChampionRecord)
//   champions/best.json       the best of the run so far
//   checkpoint.pb    state after the last checkpointed generation (a
//                    v1::RunCheckpoint), every config.checkpoint_every
//                    generations, at the end and when interrupted
// With options.resume it continues from checkpoint.pb (or, if the run has
// none yet, starts again from generation 0): rows and champions
// past the checkpoint are rewritten, so the finished run is byte-identical
// to one that never stopped.
// The loop reads: select and reproduce, evaluate, record. Results are applied
// in individual order, so outputs depend only on the config and its seed.
RunSummary run_experiment(const v1::ExperimentConfig& config, BatchEvaluator& evaluator,
                          const RunOptions& options);

}  // namespace sinew::master
