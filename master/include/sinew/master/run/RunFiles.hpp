#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace sinew::master {

// The files of a run directory, by name: the one place that names them
// (README.md, "What a run writes"). Everything that reads or writes a run's
// files gets their paths here.
class RunFiles {
 public:
  explicit RunFiles(std::filesystem::path dir) : dir_(std::move(dir)) {}

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path config() const { return dir_ / "config.yaml"; }
  std::filesystem::path checkpoint() const { return dir_ / "checkpoint.pb"; }
  std::filesystem::path generations() const { return dir_ / "generations.csv"; }
  std::filesystem::path species() const { return dir_ / "species.csv"; }
  std::filesystem::path timings() const { return dir_ / "timings.csv"; }
  std::filesystem::path failures() const { return dir_ / "failures.csv"; }
  std::filesystem::path individuals() const { return dir_ / "individuals.csv"; }
  std::filesystem::path champions() const { return dir_ / "champions"; }
  // champions/gen_NNNNN.json
  std::filesystem::path champion(std::uint32_t generation) const;
  std::filesystem::path best() const { return champions() / "best.json"; }
  std::filesystem::path solver() const { return champions() / "solver.json"; }
  std::filesystem::path calibration() const { return dir_ / "calibration.json"; }
  std::filesystem::path log() const { return dir_ / "log.txt"; }
  std::filesystem::path workers() const { return dir_ / "workers"; }
  // sinew-eval --replay and --record of the champion, which the report reads.
  std::filesystem::path replay_page() const { return dir_ / "replay.html"; }
  std::filesystem::path replay_record() const { return dir_ / "replay.json"; }

 private:
  std::filesystem::path dir_;
};

}  // namespace sinew::master
