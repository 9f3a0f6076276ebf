#pragma once

#include <filesystem>

namespace sinew::master {

// The files of a study directory, by name (docs/experiments.md): the one
// place that names them. Each run is a run directory of its own inside it
// (run/RunFiles.hpp), DIR/TREATMENT/seed_N/.
class StudyFiles {
 public:
  explicit StudyFiles(std::filesystem::path dir) : dir_(std::move(dir)) {}

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path plan() const { return dir_ / "plan.yaml"; }
  std::filesystem::path summary() const { return dir_ / "summary.csv"; }
  std::filesystem::path curves() const { return dir_ / "curves.csv"; }
  std::filesystem::path comparison() const { return dir_ / "comparison.md"; }
  std::filesystem::path pool() const { return dir_ / "pool.csv"; }
  // The master's log, the calibration record and the local workers' logs,
  // as a run directory has them.
  std::filesystem::path log() const { return dir_ / "log.txt"; }
  std::filesystem::path calibration() const { return dir_ / "calibration.json"; }
  std::filesystem::path workers() const { return dir_ / "workers"; }

 private:
  std::filesystem::path dir_;
};

}  // namespace sinew::master
