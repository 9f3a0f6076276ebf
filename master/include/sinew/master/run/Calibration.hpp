#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "sinew/v1/config.pb.h"
#include "sinew/v1/wire.pb.h"

namespace sinew::master {

// Calibration (docs/reliability.md, "Determinism across machines"): before
// a worker gets a run's tasks it evaluates a task whose bits the run knows,
// and one that computes other bits is refused. This is the task and its
// record; the dispatcher sends it and its ledger decides.

// The calibration task of a run on its scenario (stamped with
// `scenario_hash`, 0 for the pool's default): individual 0 of a generation 0
// initialised from calibration_seed(config.seed()), evaluated under a seed of
// that stream. A fresh Rng and evolver: the run's own random streams are not
// touched, so calibrating never changes a run's outputs. Its id is left for
// the dispatcher to set. Depends only on the config (generations aside), so
// a resumed or extended run has the same task.
v1::Task calibration_task(const v1::ExperimentConfig& config, std::uint64_t scenario_hash = 0);

// A hash of a calibration task (its id aside), kept with its reference.
std::uint64_t calibration_task_hash(const v1::Task& task);

// The references recorded in `file` (calibration.json) for `tasks`:
// references[i] is tasks[i]'s, with the recorded result and its worker's
// build if the file holds one of the same task hash, else only the hash.
// No file: none known. Throws sinew::Error naming the file if it is damaged.
std::vector<v1::CalibrationReference> read_calibration(const std::filesystem::path& file,
                                                       const std::vector<v1::Task>& tasks);

// Writes the references that have a result to `file` (JSON), atomically.
void write_calibration(const std::filesystem::path& file,
                       const std::vector<v1::CalibrationReference>& references);

}  // namespace sinew::master
