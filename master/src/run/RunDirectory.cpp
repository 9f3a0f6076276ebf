#include "sinew/master/run/RunDirectory.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <optional>
#include <utility>

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/run/RunFiles.hpp"
#include "sinew/master/run/RunRecorder.hpp"

namespace sinew::master {

namespace fs = std::filesystem;

fs::path RunFiles::champion(std::uint32_t generation) const {
  char name[32];
  std::snprintf(name, sizeof name, "gen_%05u.json", generation);
  return champions() / name;
}

void prepare_run_directory(const fs::path& dir, const v1::ExperimentConfig& config) {
  std::error_code ec;
  if (fs::exists(RunFiles(dir).generations(), ec) || fs::exists(RunFiles(dir).config(), ec)) {
    throw Error(dir.string() + ": already holds a run; choose another --out");
  }
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw ConfigError(dir.string() + ": is a file, not a directory; choose another --out");
  if (fs::is_directory(dir, ec) && !fs::is_empty(dir, ec)) {
    throw ConfigError(dir.string() +
                      ": is not empty and holds no run; give a new or empty directory as --out");
  }
  fs::create_directories(RunFiles(dir).champions(), ec);
  if (ec)
    throw Error(dir.string() + ": cannot create the run directory: " + ec.message());
  // config.yaml marks a run directory: from the moment it exists the run
  // can be resumed (from its checkpoint, or from the start if none yet).
  write_file_atomically(RunFiles(dir).config(), message_to_yaml(config));
}

v1::ExperimentConfig load_run_config(const fs::path& dir) {
  if (!fs::exists(RunFiles(dir).config())) {
    throw ConfigError(dir.string() + ": not a run directory (no config.yaml to resume from)");
  }
  return load_experiment(RunFiles(dir).config());
}

std::vector<fs::path> find_runs(const fs::path& dir) {
  if (!fs::is_directory(dir))
    throw ConfigError(dir.string() + ": not a directory");
  if (fs::exists(RunFiles(dir).config()))
    return {dir};
  std::vector<fs::path> runs;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_directory() && fs::exists(RunFiles(entry.path()).config()))
      runs.push_back(entry.path());
  }
  std::sort(runs.begin(), runs.end());
  if (runs.empty())
    throw ConfigError(dir.string() + ": no run directory (config.yaml) in it");
  return runs;
}

std::uint64_t config_identity(v1::ExperimentConfig config) {
  config.clear_generations();
  clear_defaults(config);
  std::string bytes;
  if (!config.SerializeToString(&bytes))
    throw Error("cannot serialise the config to hash it");
  return fnv1a(bytes);
}

bool belongs_to(const v1::RunCheckpoint& checkpoint, const v1::ExperimentConfig& config) {
  if (checkpoint.config_hash() == config_identity(config))
    return true;
  v1::ExperimentConfig every_value = config;
  every_value.clear_generations();
  return checkpoint.config_hash() == fnv1a(message_to_yaml(every_value));
}

void require_belongs(const v1::RunCheckpoint& checkpoint, const v1::ExperimentConfig& config,
                     const fs::path& dir) {
  if (!belongs_to(checkpoint, config)) {
    throw Error(RunFiles(dir).checkpoint().string() + ": belongs to another config than " +
                RunFiles(dir).config().string() +
                " (a value in config.yaml was changed, or a key's default changed since the "
                "run was written)");
  }
}

v1::ExperimentConfig extend_run(const fs::path& dir, v1::ExperimentConfig config, int generations) {
  if (generations < config.generations()) {
    throw ConfigError("--generations " + std::to_string(generations) + ": the run in " +
                      dir.string() + " has " + std::to_string(config.generations()) +
                      " generations; a resumed run can be extended, not shortened");
  }
  if (generations == config.generations())
    return config;
  if (const auto checkpoint = read_checkpoint(RunFiles(dir).checkpoint()))
    require_belongs(*checkpoint, config, dir);
  config.set_generations(generations);
  write_file_atomically(RunFiles(dir).config(), message_to_yaml(config));
  spdlog::info("{}: extended to {} generations", dir.string(), generations);
  return config;
}

std::optional<v1::RunCheckpoint> read_checkpoint(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec))
    return std::nullopt;
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw Error(file.string() + ": cannot open the checkpoint");
  v1::RunCheckpoint cp;
  const auto size = fs::file_size(file, ec);
  if (size == 0) {
    throw Error(file.string() +
                ": is empty (0 bytes): the checkpoint was truncated; restore it or remove the "
                "run");
  }
  // Every checkpoint written has its config hash, so one without it was cut short.
  if (!cp.ParseFromIstream(&in) || !cp.has_config_hash()) {
    throw Error(file.string() + ": is truncated or damaged (" + std::to_string(size) +
                " bytes that do not parse as a checkpoint); restore it or remove the run");
  }
  return cp;
}

v1::RunCheckpoint read_final_generation(const fs::path& dir) {
  auto checkpoint = read_checkpoint(RunFiles(dir).checkpoint());
  if (!checkpoint)
    throw Error(dir.string() + ": no checkpoint.pb yet (the run has not recorded a generation)");
  return std::move(*checkpoint);
}

}  // namespace sinew::master
