#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sinew/master/evolution/Evolver.hpp"
#include "sinew/master/run/RunFiles.hpp"
#include "sinew/v1/checkpoint.pb.h"
#include "sinew/v1/config.pb.h"
#include "sinew/v1/wire.pb.h"

namespace sinew::master {

// Writes `text` to `path` atomically: a temporary file, written, synced to
// disk, renamed over the old one. A crash leaves the old file or the new
// one. Throws sinew::Error naming the file.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);
// The temporary file write_file_atomically writes before renaming it over
// `path`; a process killed in between leaves it behind.
std::filesystem::path atomic_temporary(const std::filesystem::path& path);

// A champion record as the JSON of champions/*.json.
std::string champion_json(const v1::ChampionRecord& record);

// One row of generations.csv: what a generation came to. Deterministic:
// it depends only on the config and seed.
struct GenerationRow {
  std::uint32_t generation = 0;
  std::uint64_t evaluations = 0;  // so far in the run, trials counted
  double best = 0, mean = 0, median = 0, worst = 0;
  std::size_t best_individual = 0;
  double best_distance = 0;
  double best_mean_torso_height = 0;
  double mean_torso_height = 0;  // over the generation
  int unstable = 0, invalid = 0, failed = 0;
  // NEAT runs only (empty cells for the GA): the champion's enabled links,
  // hidden neurons, and the generation's species.
  std::optional<GenomeSize> best_size;
  int species = 0;
  int solved = 0;  // 1 if the generation had a solver (benchmark tasks)
};

// One row of timings.csv: how long a generation took. Not deterministic.
struct TimingRow {
  std::uint32_t generation = 0;
  double wall_seconds = 0;  // from submitting the generation's tasks to their last result
  double evaluations_per_second = 0;
  int workers = 0;
  double elapsed_seconds = 0;  // since this session of the run started
  double master_seconds = 0;   // breeding and recording
  // Pool utilisation over the generation's wall time: slot-seconds workers
  // spent holding tasks (of every run sharing the pool) over workers x wall.
  double utilisation = 0;
};

// Every file a run directory holds past its config.yaml, and their schemas
// (docs/outputs.md): generations.csv, species.csv (NEAT), timings.csv,
// failures.csv, champions/gen_NNNNN.json, champions/best.json,
// champions/solver.json and checkpoint.pb. Each CSV row is flushed as it is
// written, so a crash loses at most the row in hand; JSON files and the
// checkpoint are replaced atomically.
class RunRecorder {
 public:
  // Opens the run's files in `dir` (prepared by prepare_run_directory); an
  // empty `dir` records nothing (a run studied in memory: sinew-neat-bench).
  // A new run (`resume_from` empty) starts every file afresh; a resumed one
  // keeps the rows of generations before *resume_from and rewrites the rest,
  // so the finished run is byte-identical to one that never stopped.
  // Throws sinew::Error naming a file that cannot be written or is not the
  // expected CSV.
  RunRecorder(const std::filesystem::path& dir, bool neat,
              std::optional<std::uint32_t> resume_from);

  const std::filesystem::path& dir() const { return dir_; }

  void generation(const GenerationRow& row);
  void timing(const TimingRow& row);
  // An evaluation given up after dispatch.max_attempts, with the last reason
  // (which can depend on timing, so it stays out of generations.csv).
  void failure(std::uint32_t generation, std::uint32_t individual, std::string reason);
  void species(std::uint32_t generation, const std::vector<SpeciesSize>& sizes);
  // champions/gen_NNNNN.json, and champions/best.json too if `best`.
  void champion(const v1::ChampionRecord& record, bool best);
  void best(const v1::ChampionRecord& record);      // champions/best.json alone
  void solver(const v1::ChampionRecord& record);    // champions/solver.json
  void checkpoint(const v1::RunCheckpoint& state);  // checkpoint.pb

  // individuals.csv (record_individuals): one row per evaluated individual,
  // generation,individual,outcome,fitness, then a column per gene and per
  // metric named here. Call once, after construction: a resumed run keeps
  // the rows of generations before the one it resumes from (the file is cut
  // there) and appends the rest, so it ends byte-identical to one that never
  // stopped. Throws sinew::Error naming the file if it cannot be written or,
  // resumed, is missing or has another header.
  void open_individuals(const std::vector<std::string>& genes,
                        const std::vector<std::string>& metrics);
  // A generation's rows, in individual order (genomes[i] scored results[i];
  // a metric a result lacks is an empty cell), written in one buffered
  // write and flushed before the generation's checkpoint can be.
  void individuals(std::uint32_t generation, std::span<const v1::Genome* const> genomes,
                   std::span<const v1::Result> results);

  std::filesystem::path checkpoint_path() const { return RunFiles(dir_).checkpoint(); }

  // The rows of a run's generations.csv, for studies and reports. Throws
  // sinew::Error naming the file, row and column of a cell that is not a
  // number, or if the file cannot be read.
  static std::vector<GenerationRow> read_generations(const std::filesystem::path& dir);

 private:
  class Csv {
   public:
    Csv(const std::filesystem::path& path, const std::string& header, long keep_rows);
    void row(const std::string& line);

   private:
    std::filesystem::path path_;
    std::ofstream out_;
  };

  std::filesystem::path dir_;
  std::optional<std::uint32_t> resume_from_;
  std::optional<std::ofstream> individuals_;
  std::vector<std::string> individual_metrics_;
  std::string row_buffer_;  // a generation's individuals.csv rows
  std::optional<Csv> generations_;
  std::optional<Csv> timings_;
  std::optional<Csv> failures_;
  std::optional<Csv> species_;
};

}  // namespace sinew::master
