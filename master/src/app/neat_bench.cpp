// sinew-neat-bench: NEAT's published benchmarks, run from scratch in this
// process, many seeds each, printed as the tables of docs/neat.md.
//
//   sinew-neat-bench [STUDY ...] [--seeds N] [--jobs J] [--generations G]
//                    [--population P] [--first-seed S] [--set KEY=VALUE]...
//                    [--studies FILE] [--trace] [--list]
//
// The studies are those of the study file (configs/benchmarks/studies.yml,
// docs/neat.md "The study file"); with no STUDY it runs those marked
// `default: true`. The table's numbers are NEAT 1.2.1's counting rules
// (master/include/sinew/master/study/BenchmarkCount.hpp).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "sinew/common/Cli.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/evolution/Evolver.hpp"
#include "sinew/master/pool/InProcessPool.hpp"
#include "sinew/master/run/Run.hpp"
#include "sinew/master/study/BenchmarkCount.hpp"
#include "sinew/master/study/BenchmarkStudy.hpp"
#include "sinew/tasks/Task.hpp"

namespace {

using namespace sinew;
using Clock = std::chrono::steady_clock;

// A study resolved from its file: the experiment each of its runs is (seed
// aside) and the task its in-process pool evaluates.
struct Study {
  v1::BenchmarkStudy spec;
  v1::ExperimentConfig experiment;
  tasks::TaskModel task;
  std::uint32_t seeds = 0;
};

bool g_trace = false;  // --trace: one line per generation

// --trace: the generation's best fitness, species and mean genome shape
// (what docs/neat.md compares with NEAT 1.2.1's population files).
void print_trace(std::uint64_t seed, const master::GenerationView& g) {
  const std::size_t n = g.results.size();
  double best = 0.0;
  double hidden = 0.0;
  double links = 0.0;
  double loops = 0.0;
  double mean_abs_weight = 0.0;
  v1::Genome genome;
  for (std::size_t i = 0; i < n; ++i) {
    best = std::max(best, g.results[i].fitness());
    const master::GenomeSize size = g.evolver->genome_size(i);
    hidden += size.hidden_nodes;
    links += size.connections;
    g.evolver->genome(i, genome);
    double sum = 0.0;
    for (const v1::NeatLinkGene& l : genome.neat().links()) {
      sum += std::abs(l.weight());
      loops += l.from() == l.to() ? 1.0 : 0.0;
    }
    if (genome.neat().links_size() > 0)
      mean_abs_weight += sum / genome.neat().links_size();
  }
  const auto count = static_cast<double>(n);
  std::printf(
      "seed %llu gen %u: best %.4f, %d species, mean hidden %.2f, mean enabled links %.2f, "
      "mean self-loops %.2f, mean |weight| %.2f\n",
      static_cast<unsigned long long>(seed), g.generation, best, g.evolver->species(),
      hidden / count, links / count, loops / count, mean_abs_weight / count);
}

// One run of the study, through the run loop every front end uses
// (master::run_experiment), on a pool that scores the task in this thread
// and writes no files; each generation recorded is counted.
master::BenchmarkRun run_one(const Study& study, std::uint64_t seed) {
  v1::ExperimentConfig config = study.experiment;
  config.set_seed(seed);
  master::InProcessPool pool(
      config.scenario(), [&study](const v1::ScenarioConfig&, const v1::Task& task) {
        return tasks::run_task(study.task, task.genome(), task.seed(), task.solve_test());
      });
  master::BenchmarkRun result;
  master::RunOptions options;  // no out_dir: no files
  options.observers.push_back(master::observe_generations(
      [&](const master::GenerationReport&, const master::GenerationView& g) {
        master::count_generation(study.task.rules.kind, g, result);
        if (g_trace)
          print_trace(seed, g);
      }));
  master::run_experiment(config, pool, options);
  return result;
}

// The study's seeds on `jobs` threads, then its table.
void run_study(const Study& study, std::uint64_t first_seed, unsigned jobs) {
  std::vector<master::BenchmarkRun> results(study.seeds);
  std::atomic<std::uint32_t> next{0};
  const auto t0 = Clock::now();
  auto worker = [&] {
    for (std::uint32_t i = next++; i < study.seeds; i = next++)
      results[i] = run_one(study, first_seed + i);
  };
  std::vector<std::thread> threads;
  for (unsigned j = 1; j < jobs; ++j)
    threads.emplace_back(worker);
  worker();
  for (auto& t : threads)
    t.join();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  master::BenchmarkTableHead head;
  head.name = study.spec.name();
  head.description = study.spec.description();
  head.reference = study.spec.reference();
  head.kind = study.task.rules.kind;
  head.population = study.experiment.neat().population();
  head.generations = study.experiment.generations();
  head.block = static_cast<std::uint32_t>(study.spec.block());
  const std::string table = master::benchmark_table(head, results, first_seed, wall, jobs);
  std::fputs(table.c_str(), stdout);
  std::fflush(stdout);
}

Study resolve(const std::filesystem::path& file, const v1::BenchmarkStudy& spec,
              const std::vector<ConfigOverride>& sets) {
  Study s;
  s.spec = spec;
  s.experiment = master::benchmark_experiment(file, spec, sets);
  const v1::BenchmarkTaskConfig& t = s.experiment.scenario().task();
  s.task.rules = tasks::task_rules(t);
  s.task.options = {t.network().mode(), t.network().bias()};
  s.task.shape = network_shape(s.experiment.scenario());
  s.seeds = static_cast<std::uint32_t>(spec.seeds());
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sinew-neat-bench: NEAT's benchmarks (XOR, pole balancing), fresh runs"};
  std::vector<std::string> names;
  std::uint32_t seeds = 0;
  std::uint32_t generations = 0;
  int population = 0;
  std::uint64_t first_seed = 1;
  unsigned jobs = 1;
  bool list = false;
  std::vector<std::string> set_texts;
  app.add_option("study", names,
                 "studies to run (default: those the study file marks default; see --list)");
  cli::add_version(app, "sinew-neat-bench");
  const auto* experiment = v1::ExperimentConfig::descriptor();
  app.add_option("--seeds", seeds, "runs per study (default: the study's)")
      ->check(cli::unsigned_range(1, 1000000));
  app.add_option("--generations", generations, "generations before a run counts as failed")
      ->check(cli::range_of_key(experiment, "generations"));
  app.add_option("--population", population, "population size (default: the study's)")
      ->check(cli::range_of_key(experiment, "neat.population"));
  app.add_option("--first-seed", first_seed, "seed of the first run; the others follow")
      ->check(cli::range_of_key(experiment, "seed"));
  app.add_option("--jobs", jobs, "runs at once, one thread each")
      ->check(cli::unsigned_range(1, 256));
  app.add_flag("--list", list, "list the studies and exit");
  app.add_option("--set", set_texts,
                 "override a config key of every study's runs, after the study's own "
                 "(KEY=VALUE as sinew run --set; repeatable), e.g. "
                 "--set neat.multineat.survival_rate=0.3");
  app.add_flag("--trace", g_trace, "print one line per generation of every run");
  std::string studies_file = std::string(SINEW_BENCHMARK_CONFIGS) + "/studies.yml";
  app.add_option("--studies", studies_file,
                 "the study file: every study's experiment config (relative to it), overrides, "
                 "seeds and reference (docs/neat.md, \"The study file\")")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e, "sinew-neat-bench");
  }

  try {
    const std::vector<v1::BenchmarkStudy> studies = master::load_benchmark_studies(studies_file);
    if (list) {
      for (const v1::BenchmarkStudy& s : studies) {
        std::printf("%-30s %s (%d seeds; %s)\n", s.name().c_str(), s.description().c_str(),
                    s.seeds(), s.config().c_str());
      }
      return 0;
    }
    // The command line's changes, after each study's own overrides.
    std::vector<ConfigOverride> sets;
    if (generations > 0)
      sets.push_back({"generations", std::to_string(generations), "--generations"});
    if (population > 0)
      sets.push_back({"neat.population", std::to_string(population), "--population"});
    for (const std::string& text : set_texts)
      sets.push_back(parse_override(text));
    if (names.empty())
      names = master::default_benchmark_studies(studies);
    // Every study named is resolved before any runs, so a wrong one fails at once.
    std::vector<Study> chosen;
    for (const std::string& name : names) {
      chosen.push_back(resolve(studies_file, master::find_benchmark_study(studies, name), sets));
      if (seeds > 0)
        chosen.back().seeds = seeds;
    }
    for (const Study& s : chosen)
      run_study(s, first_seed, jobs);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "sinew-neat-bench: %s\n", e.what());
    return kExitUsage;
  } catch (const Error& e) {
    std::fprintf(stderr, "sinew-neat-bench: %s\n", e.what());
    return kExitFailure;
  }
  return 0;
}
