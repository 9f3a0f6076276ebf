#include "sinew/master/Run.hpp"

#include <fcntl.h>
#include <google/protobuf/util/json_util.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <fstream>
#include <memory>
#include <numeric>
#include <optional>

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/Results.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/Seeds.hpp"
#include "sinew/master/Evolver.hpp"
#include "sinew/v1/checkpoint.pb.h"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

std::string number(double v) {
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, ptr);
}

// Writes `text` to `path` atomically: a temporary file, written, synced to
// disk, renamed over the old one. A crash leaves the old file or the new one.
void write_file_atomically(const fs::path& path, const std::string& text) {
  const std::string tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw Error(tmp + ": cannot create: " + std::strerror(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      ::close(fd);
      throw Error(tmp + ": cannot write: " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0)
    throw Error(tmp + ": cannot sync: " + std::strerror(errno));
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec)
    throw Error(path.string() + ": cannot replace: " + ec.message());
}

std::string champion_json(const v1::ChampionRecord& record) {
  std::string json;
  google::protobuf::util::JsonPrintOptions opts;
  opts.add_whitespace = true;
  opts.preserve_proto_field_names = true;
  opts.always_print_primitive_fields = true;
  auto status = google::protobuf::util::MessageToJsonString(record, &json, opts);
  if (!status.ok())
    throw Error("cannot encode a champion as JSON: " + status.ToString());
  return json;
}

class CsvFile {
 public:
  // Starts a new file with `header`, or, when `keep_rows` >= 0, keeps the
  // header and the first keep_rows rows of an existing one (a resumed run).
  CsvFile(const fs::path& path, const std::string& header, long keep_rows = -1) : path_(path) {
    std::string kept = header + "\n";
    if (keep_rows >= 0) {
      std::ifstream in(path, std::ios::binary);
      std::string line;
      std::getline(in, line);
      if (line != header)
        throw Error(path.string() + ": not the expected CSV header");
      for (long i = 0; i < keep_rows && std::getline(in, line); ++i)
        kept += line + "\n";
    }
    write_file_atomically(path, kept);
    out_.open(path, std::ios::binary | std::ios::app);
    if (!out_)
      throw Error(path.string() + ": cannot open");
  }
  // Each row is flushed at once, so a crash loses at most the row in hand.
  void row(const std::string& line) {
    out_ << line << '\n';
    out_.flush();
    if (!out_)
      throw Error(path_.string() + ": write failed");
  }

 private:
  fs::path path_;
  std::ofstream out_;
};

// Rows of a CSV whose first column (generation) is below `generation`.
long count_rows_through(const fs::path& path, std::uint32_t generation) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  long n = 0;
  while (std::getline(in, line)) {
    if (std::stoul(line.substr(0, line.find(','))) >= generation) {
      break;
    }
    ++n;
  }
  return n;
}

// Of everything but `generations`: a finished run extended to more
// generations (--resume DIR --generations N) keeps its checkpoints, since the
// generations before N do not depend on N.
std::uint64_t config_hash(v1::ExperimentConfig config) {
  config.clear_generations();
  return fnv1a(message_to_yaml(config));
}

const char* kGenerationsHeader =
    "generation,evaluations,best_fitness,mean_fitness,median_fitness,worst_fitness,"
    "best_individual,best_distance,best_mean_torso_height,mean_torso_height,unstable,invalid,"
    "failed,best_connections,best_hidden_nodes,species,solved";
const char* kTimingsHeader =
    "generation,wall_seconds,evaluations_per_second,workers,elapsed_seconds,master_seconds";

struct GenerationStats {
  double best = 0, mean = 0, median = 0, worst = 0;
  std::size_t best_index = 0;
  double mean_torso_height = 0;
  int unstable = 0, failed = 0, invalid = 0;
  int solved = 0;  // evaluations whose "solved" metric is 1 (benchmark tasks)
};

GenerationStats summarise(const std::vector<v1::Result>& results) {
  GenerationStats s;
  std::vector<double> f;
  f.reserve(results.size());
  double height_sum = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    f.push_back(r.fitness());
    height_sum += metric(r, "mean_torso_height", 0.0);
    if (r.fitness() > results[s.best_index].fitness())
      s.best_index = i;
    s.unstable += r.outcome() == v1::OUTCOME_UNSTABLE;
    s.failed += r.outcome() == v1::OUTCOME_FAILED;
    s.invalid += r.outcome() == v1::OUTCOME_INVALID_GENOME;
    s.solved += metric(r, "solved", 0.0) == 1.0;
  }
  s.best = results[s.best_index].fitness();
  s.mean = std::accumulate(f.begin(), f.end(), 0.0) / static_cast<double>(f.size());
  s.mean_torso_height = height_sum / static_cast<double>(results.size());
  std::vector<double> sorted = f;
  std::sort(sorted.begin(), sorted.end());
  s.worst = sorted.front();
  const std::size_t n = sorted.size();
  s.median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  return s;
}

// A champion-tested task (champion_tested, common/Scenario.hpp): the one
// individual NEAT 1.2.1's rule picks from the evaluated generation runs the
// task's solve test, as task (generation, individual, trial = trials) so no
// result of the generation's batch can answer it. Not counted in the
// evaluations, as NEAT 1.2.1 does not count it. Throws Interrupted.
v1::Result solve_test_champion(Evolver& evolver, BatchEvaluator& evaluator,
                               std::span<const double> fitness, std::span<const v1::Task> tasks,
                               std::uint32_t trials) {
  const std::size_t chosen = evolver.champion_to_test(fitness);
  v1::Task test = tasks[chosen * trials];  // trial 0: its genome and seed
  test.mutable_id()->set_trial(trials);
  test.set_solve_test(true);
  std::vector<v1::Result> result = evaluator.evaluate(std::span<const v1::Task>(&test, 1));
  if (result.size() != 1)
    throw Error("the solve test of generation " + std::to_string(test.id().generation()) + " got " +
                std::to_string(result.size()) + " results");
  *result[0].mutable_id() = test.id();
  return result[0];
}

}  // namespace

void prepare_run_directory(const fs::path& dir, const v1::ExperimentConfig& config) {
  std::error_code ec;
  if (fs::exists(dir / "generations.csv", ec) || fs::exists(dir / "config.yaml", ec)) {
    throw Error(dir.string() + ": already holds a run; choose another --out");
  }
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw ConfigError(dir.string() + ": is a file, not a directory; choose another --out");
  if (fs::is_directory(dir, ec) && !fs::is_empty(dir, ec)) {
    throw ConfigError(dir.string() +
                      ": is not empty and holds no run; give a new or empty directory as --out");
  }
  fs::create_directories(dir / "champions", ec);
  if (ec)
    throw Error(dir.string() + ": cannot create the run directory: " + ec.message());
  // config.yaml marks a run directory: from the moment it exists the run
  // can be resumed (from its checkpoint, or from the start if none yet).
  write_file_atomically(dir / "config.yaml", message_to_yaml(config));
}

v1::ExperimentConfig load_run_config(const fs::path& dir) {
  if (!fs::exists(dir / "config.yaml")) {
    throw ConfigError(dir.string() + ": not a run directory (no config.yaml to resume from)");
  }
  return load_experiment(dir / "config.yaml");
}

v1::ExperimentConfig extend_run(const fs::path& dir, v1::ExperimentConfig config, int generations) {
  if (generations < config.generations()) {
    throw ConfigError("--generations " + std::to_string(generations) + ": the run in " +
                      dir.string() + " has " + std::to_string(config.generations()) +
                      " generations; a resumed run can be extended, not shortened");
  }
  if (generations == config.generations())
    return config;
  config.set_generations(generations);
  write_file_atomically(dir / "config.yaml", message_to_yaml(config));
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

RunSummary run_experiment(const v1::ExperimentConfig& config, BatchEvaluator& evaluator,
                          const RunOptions& options) {
  using Clock = std::chrono::steady_clock;
  const fs::path dir = options.out_dir;
  const v1::ScenarioConfig scenario = compile_scenario(config.scenario());
  const std::unique_ptr<Evolver> evolver = make_evolver(config, scenario);
  const std::uint64_t hash = config_hash(config);
  const auto total = static_cast<std::uint32_t>(config.generations());
  const auto trials = static_cast<std::uint32_t>(config.trials());

  // The state after a generation is recorded: what a checkpoint holds. It
  // is kept in memory every generation and written every checkpoint_every,
  // at the end and when interrupted.
  Rng rng(evolution_seed(config.seed()));
  std::vector<double> fitness;
  std::uint32_t first = 0;
  std::uint64_t evaluations = 0;
  v1::ChampionRecord best;
  v1::RunCheckpoint recorded;
  RunSummary summary;
  const fs::path checkpoint_path = dir / "checkpoint.pb";

  long keep_rows = -1;
  // A run directory without a checkpoint yet (stopped in its first
  // generations) starts again from generation 0: that is what it would
  // have done, as generation 0 depends only on the config and seed.
  const std::optional<v1::RunCheckpoint> checkpoint =
      options.resume ? read_checkpoint(checkpoint_path) : std::nullopt;
  if (options.resume && !checkpoint)
    spdlog::info("{}: no checkpoint yet; starting again from generation 0", dir.string());
  if (checkpoint) {
    recorded = *checkpoint;
    if (recorded.config_hash() != hash) {
      throw Error(checkpoint_path.string() + ": belongs to another config than " +
                  (dir / "config.yaml").string());
    }
    try {
      evolver->restore(recorded);
      rng.set_state(recorded.rng_state());
    } catch (const Error& e) {
      throw Error(checkpoint_path.string() + ": " + e.what());
    }
    fitness.assign(recorded.fitness().begin(), recorded.fitness().end());
    if (fitness.size() != evolver->size())
      throw Error(checkpoint_path.string() + ": fitness and population sizes differ");
    first = recorded.generation() + 1;
    evaluations = recorded.evaluations();
    best = recorded.best();
    summary.best_fitness = best.fitness();
    summary.best_generation = best.generation();
    summary.generations_done = first;
    keep_rows = static_cast<long>(first);
    write_file_atomically(dir / "champions" / "best.json", champion_json(best));
    spdlog::info("resuming {} after generation {}", dir.string(), recorded.generation());
  } else {
    evolver->initialize(rng);
  }

  fs::create_directories(dir / "champions");
  CsvFile generations(dir / "generations.csv", kGenerationsHeader, keep_rows);
  CsvFile timings(dir / "timings.csv", kTimingsHeader, keep_rows);
  // Evaluations given up after max_attempts, with the last reason (which can
  // depend on timing, so it is kept out of generations.csv).
  CsvFile failures(dir / "failures.csv", "generation,individual,reason",
                   checkpoint ? count_rows_through(dir / "failures.csv", first) : -1);
  // NEAT runs: each generation's species by id and size (deterministic). A
  // run from before this file existed resumes with it started afresh.
  std::optional<CsvFile> species;
  if (config.has_neat()) {
    const bool keep = checkpoint && fs::exists(dir / "species.csv");
    species.emplace(dir / "species.csv", "generation,species,size",
                    keep ? count_rows_through(dir / "species.csv", first) : -1);
  }

  auto save_checkpoint = [&] {
    write_file_atomically(checkpoint_path, recorded.SerializeAsString());
  };

  std::vector<v1::Task> tasks;
  const auto run_start = Clock::now();
  for (std::uint32_t gen = first; gen < total; ++gen) {
    const auto breed_start = Clock::now();
    if (gen > 0)
      evolver->breed(fitness, rng);

    // Individual i's trial k is task i x trials + k.
    tasks.resize(evolver->size() * trials);
    for (std::size_t i = 0; i < evolver->size(); ++i) {
      const auto individual = static_cast<std::uint32_t>(i);
      for (std::uint32_t k = 0; k < trials; ++k) {
        v1::Task& t = tasks[i * trials + k];
        t.Clear();
        t.mutable_id()->set_generation(gen);
        t.mutable_id()->set_individual(individual);
        t.mutable_id()->set_trial(k);
        if (k > 0) {
          *t.mutable_genome() = tasks[i * trials].genome();
        } else {
          t.mutable_genome()->set_id((static_cast<std::uint64_t>(gen) << 32) | individual);
          evolver->genome(i, *t.mutable_genome());
        }
        t.set_seed(evaluation_seed(config.seed(), gen, individual, k));
      }
    }

    const auto gen_start = Clock::now();
    double master_seconds = std::chrono::duration<double>(gen_start - breed_start).count();
    std::vector<v1::Result> trial_results;
    try {
      trial_results = evaluator.evaluate(tasks);
    } catch (const Interrupted&) {
      if (gen > 0)
        save_checkpoint();  // the last generation recorded
      summary.interrupted = true;
      return summary;
    }
    const auto record_start = Clock::now();
    const double wall = std::chrono::duration<double>(record_start - gen_start).count();
    evaluations += trial_results.size();
    for (std::size_t j = 0; j < trial_results.size(); ++j) {
      if (trial_results[j].outcome() == v1::OUTCOME_FAILED) {
        std::string reason = trial_results[j].error();
        if (trials > 1)
          reason = "trial " + std::to_string(j % trials) + ": " + reason;
        std::replace(reason.begin(), reason.end(), ',', ';');
        std::replace(reason.begin(), reason.end(), '\n', ' ');
        failures.row(std::to_string(gen) + "," + std::to_string(j / trials) + "," + reason);
      }
    }
    // Nothing to select from: a scenario every worker refuses (or workers
    // that all fail) would otherwise run on to the end on zero fitness.
    if (std::all_of(trial_results.begin(), trial_results.end(),
                    [](const v1::Result& r) { return r.outcome() == v1::OUTCOME_FAILED; })) {
      throw Error("generation " + std::to_string(gen) +
                  ": every evaluation failed, so the run stops; the last reason: " +
                  trial_results.back().error() + " (all in " + (dir / "failures.csv").string() +
                  ")");
    }
    std::vector<v1::Result> results(evolver->size());
    for (std::size_t i = 0; i < results.size(); ++i) {
      results[i] =
          combine_trials(std::span<const v1::Result>(trial_results).subspan(i * trials, trials));
    }

    fitness.resize(results.size());
    for (std::size_t i = 0; i < results.size(); ++i)
      fitness[i] = results[i].fitness();
    GenerationStats s = summarise(results);
    std::optional<v1::Result> solve_test;
    if (config.scenario().has_task() && champion_tested(config.scenario().task().kind())) {
      try {
        solve_test = solve_test_champion(*evolver, evaluator, fitness, tasks, trials);
      } catch (const Interrupted&) {
        if (gen > 0)
          save_checkpoint();
        summary.interrupted = true;
        return summary;
      }
      if (solve_test->outcome() == v1::OUTCOME_FAILED) {
        std::string reason = "solve test: " + solve_test->error();
        std::replace(reason.begin(), reason.end(), ',', ';');
        std::replace(reason.begin(), reason.end(), '\n', ' ');
        failures.row(std::to_string(gen) + "," + std::to_string(solve_test->id().individual()) +
                     "," + reason);
      }
      s.solved = metric(*solve_test, "solved", 0.0) == 1.0 ? 1 : 0;
    }
    const v1::Result& top = results[s.best_index];
    const GenomeSize size = evolver->genome_size(s.best_index);
    const bool network = config.has_neat();

    generations.row(std::to_string(gen) + "," + std::to_string(evaluations) + "," + number(s.best) +
                    "," + number(s.mean) + "," + number(s.median) + "," + number(s.worst) + "," +
                    std::to_string(s.best_index) + "," + number(metric(top, "distance", 0.0)) +
                    "," + number(metric(top, "mean_torso_height", 0.0)) + "," +
                    number(s.mean_torso_height) + "," + std::to_string(s.unstable) + "," +
                    std::to_string(s.invalid) + "," + std::to_string(s.failed) + "," +
                    (network ? std::to_string(size.connections) + "," +
                                   std::to_string(size.hidden_nodes) + "," +
                                   std::to_string(evolver->species())
                             : std::string(",,")) +
                    "," + std::to_string(s.solved));
    if (species) {
      for (const auto& sp : evolver->species_sizes())
        species->row(std::to_string(gen) + "," + std::to_string(sp.id) + "," +
                     std::to_string(sp.size));
    }

    v1::ChampionRecord record;
    record.set_generation(gen);
    record.set_individual(static_cast<std::uint32_t>(s.best_index));
    record.set_seed(tasks[s.best_index * trials].seed());  // trial 0's
    record.set_fitness(top.fitness());
    record.set_outcome(top.outcome());
    *record.mutable_metrics() = top.metrics();
    *record.mutable_genome() = tasks[s.best_index * trials].genome();
    char name[32];
    std::snprintf(name, sizeof name, "gen_%05u.json", gen);
    const std::string json = champion_json(record);
    write_file_atomically(dir / "champions" / name, json);
    if (gen == 0 || s.best > summary.best_fitness) {
      summary.best_fitness = s.best;
      summary.best_generation = gen;
      best = record;
      write_file_atomically(dir / "champions" / "best.json", json);
    }
    if (solve_test && s.solved > 0) {
      // The solver of a champion-tested task, with its solve test's metrics.
      const std::uint32_t i = solve_test->id().individual();
      v1::ChampionRecord solver;
      solver.set_generation(gen);
      solver.set_individual(i);
      solver.set_seed(tasks[i * trials].seed());
      solver.set_fitness(solve_test->fitness());
      solver.set_outcome(solve_test->outcome());
      *solver.mutable_metrics() = solve_test->metrics();
      *solver.mutable_genome() = tasks[i * trials].genome();
      write_file_atomically(dir / "champions" / "solver.json", champion_json(solver));
    }
    summary.generations_done = gen + 1;
    summary.solved = s.solved > 0;
    const bool last = gen + 1 == total || (config.stop_when_solved() && summary.solved);

    recorded.Clear();
    recorded.set_generation(gen);
    evolver->save(recorded);
    recorded.mutable_fitness()->Assign(fitness.begin(), fitness.end());
    recorded.set_rng_state(rng.state());
    recorded.set_evaluations(evaluations);
    *recorded.mutable_best() = best;
    recorded.set_config_hash(hash);
    if ((gen + 1) % static_cast<std::uint32_t>(config.checkpoint_every()) == 0 || last)
      save_checkpoint();

    // Breeding, and recording (CSV rows, champions, the checkpoint): the
    // master's own share of the generation.
    master_seconds += std::chrono::duration<double>(Clock::now() - record_start).count();
    const double eps = wall > 0 ? static_cast<double>(trial_results.size()) / wall : 0.0;
    const double elapsed = std::chrono::duration<double>(Clock::now() - run_start).count();
    timings.row(std::to_string(gen) + "," + number(wall) + "," + number(eps) + "," +
                std::to_string(evaluator.workers()) + "," + number(elapsed) + "," +
                number(master_seconds));
    if (options.on_generation) {
      const double per_generation = elapsed / static_cast<double>(gen + 1 - first);
      const double remaining = last ? 0.0 : per_generation * static_cast<double>(total - gen - 1);
      GenerationReport report{gen, total, s.best, s.mean, eps, evaluator.workers(), remaining};
      report.connections = size.connections;
      report.hidden_nodes = size.hidden_nodes;
      report.species = evolver->species();
      report.solved = s.solved;
      options.on_generation(report);
    }
    if (last)
      break;
  }
  return summary;
}

}  // namespace sinew::master
