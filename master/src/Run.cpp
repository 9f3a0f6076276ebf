#include "sinew/master/Run.hpp"

#include <google/protobuf/util/json_util.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <fstream>
#include <numeric>

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/Seeds.hpp"
#include "sinew/master/ga/GeneticAlgorithm.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

std::string number(double v) {
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, ptr);
}

double metric(const v1::Result& r, const std::string& name) {
  for (const auto& m : r.metrics()) {
    if (m.name() == name)
      return m.value();
  }
  return 0.0;
}

// Writes `text` to `path` atomically: a temporary file, flushed, renamed.
void write_file_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out)
      throw Error(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, path);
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
  CsvFile(const fs::path& path, const std::string& header) : path_(path) {
    out_.open(path, std::ios::binary | std::ios::trunc);
    if (!out_)
      throw Error(path.string() + ": cannot create");
    out_ << header << '\n';
    out_.flush();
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

struct GenerationStats {
  double best = 0, mean = 0, median = 0, worst = 0;
  std::size_t best_index = 0;
  double mean_torso_height = 0;
  int unstable = 0, failed = 0, invalid = 0;
};

GenerationStats summarise(const std::vector<v1::Result>& results) {
  GenerationStats s;
  std::vector<double> f;
  f.reserve(results.size());
  double height_sum = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    f.push_back(r.fitness());
    height_sum += metric(r, "mean_torso_height");
    if (r.fitness() > results[s.best_index].fitness())
      s.best_index = i;
    s.unstable += r.outcome() == v1::OUTCOME_UNSTABLE;
    s.failed += r.outcome() == v1::OUTCOME_FAILED;
    s.invalid += r.outcome() == v1::OUTCOME_INVALID_GENOME;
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

}  // namespace

void prepare_run_directory(const fs::path& dir, const v1::ExperimentConfig& config) {
  std::error_code ec;
  if (fs::exists(dir / "generations.csv", ec) || fs::exists(dir / "config.yaml", ec)) {
    throw Error(dir.string() + ": already holds a run; choose another --out");
  }
  fs::create_directories(dir / "champions", ec);
  if (ec)
    throw Error(dir.string() + ": cannot create the run directory: " + ec.message());
  write_file_atomically(dir / "config.yaml", message_to_yaml(config));
}

RunSummary run_experiment(const v1::ExperimentConfig& config, BatchEvaluator& evaluator,
                          const RunOptions& options) {
  using Clock = std::chrono::steady_clock;
  const fs::path dir = options.out_dir;
  const v1::ScenarioConfig scenario = compile_scenario(config.scenario());
  const ga::GeneticAlgorithm algorithm(config.ga(), gene_layout(scenario));
  Rng rng(evolution_seed(config.seed()));

  CsvFile generations(dir / "generations.csv",
                      "generation,evaluations,best_fitness,mean_fitness,median_fitness,"
                      "worst_fitness,best_individual,best_distance,best_mean_torso_height,"
                      "mean_torso_height,unstable,invalid,failed");
  CsvFile timings(dir / "timings.csv",
                  "generation,wall_seconds,evaluations_per_second,workers,elapsed_seconds");

  RunSummary summary;
  std::vector<ga::Genes> population = algorithm.initial_population(rng);
  std::vector<double> fitness;
  std::vector<v1::Task> tasks(population.size());
  const auto run_start = Clock::now();
  std::uint64_t evaluations = 0;
  const auto total = static_cast<std::uint32_t>(config.generations());

  for (std::uint32_t gen = 0; gen < total; ++gen) {
    if (gen > 0)
      population = algorithm.next_generation(population, fitness, rng);

    for (std::size_t i = 0; i < population.size(); ++i) {
      v1::Task& t = tasks[i];
      t.Clear();
      const auto individual = static_cast<std::uint32_t>(i);
      t.mutable_id()->set_generation(gen);
      t.mutable_id()->set_individual(individual);
      t.mutable_id()->set_trial(0);
      t.mutable_genome()->set_id((static_cast<std::uint64_t>(gen) << 32) | individual);
      t.mutable_genome()->mutable_genes()->Assign(population[i].begin(), population[i].end());
      t.set_seed(evaluation_seed(config.seed(), gen, individual, 0));
    }

    const auto gen_start = Clock::now();
    std::vector<v1::Result> results;
    try {
      results = evaluator.evaluate(tasks);
    } catch (const Interrupted&) {
      summary.interrupted = true;
      return summary;
    }
    const double wall = std::chrono::duration<double>(Clock::now() - gen_start).count();
    evaluations += results.size();

    fitness.resize(results.size());
    for (std::size_t i = 0; i < results.size(); ++i)
      fitness[i] = results[i].fitness();
    const GenerationStats s = summarise(results);
    const v1::Result& best = results[s.best_index];

    generations.row(std::to_string(gen) + "," + std::to_string(evaluations) + "," + number(s.best) +
                    "," + number(s.mean) + "," + number(s.median) + "," + number(s.worst) + "," +
                    std::to_string(s.best_index) + "," + number(metric(best, "distance")) + "," +
                    number(metric(best, "mean_torso_height")) + "," + number(s.mean_torso_height) +
                    "," + std::to_string(s.unstable) + "," + std::to_string(s.invalid) + "," +
                    std::to_string(s.failed));

    v1::ChampionRecord record;
    record.set_generation(gen);
    record.set_individual(static_cast<std::uint32_t>(s.best_index));
    record.set_seed(tasks[s.best_index].seed());
    record.set_fitness(best.fitness());
    record.set_outcome(best.outcome());
    *record.mutable_metrics() = best.metrics();
    *record.mutable_genome() = tasks[s.best_index].genome();
    char name[32];
    std::snprintf(name, sizeof name, "gen_%05u.json", gen);
    const std::string json = champion_json(record);
    write_file_atomically(dir / "champions" / name, json);
    if (gen == 0 || s.best > summary.best_fitness) {
      summary.best_fitness = s.best;
      summary.best_generation = gen;
      write_file_atomically(dir / "champions" / "best.json", json);
    }
    summary.generations_done = gen + 1;

    const double eps = wall > 0 ? static_cast<double>(results.size()) / wall : 0.0;
    const double elapsed = std::chrono::duration<double>(Clock::now() - run_start).count();
    timings.row(std::to_string(gen) + "," + number(wall) + "," + number(eps) + "," +
                std::to_string(evaluator.workers()) + "," + number(elapsed));
    if (options.on_generation) {
      options.on_generation({gen, total, s.best, s.mean, eps, evaluator.workers()});
    }
  }
  return summary;
}

}  // namespace sinew::master
