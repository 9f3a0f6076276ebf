#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "sinew/v1/checkpoint.pb.h"
#include "sinew/v1/config.pb.h"

// A run directory (docs/outputs in README.md): made, read back, extended,
// and the checkpoint that says which config it belongs to. The names of
// its files are in RunFiles.hpp.
namespace sinew::master {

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

}  // namespace sinew::master
