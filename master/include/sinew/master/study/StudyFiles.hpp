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

 private:
  std::filesystem::path dir_;
};

}  // namespace sinew::master
