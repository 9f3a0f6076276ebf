// sinew-neat-bench: NEAT's published benchmarks, run from scratch in this
// process, many seeds each, printed as the tables of docs/neat.md.
//
//   sinew-neat-bench [STUDY ...] [--seeds N] [--jobs J] [--generations G]
//                    [--population P] [--first-seed S] [--list]
//
// With no STUDY it runs the tables (kDefaultStudies): XOR under
// MultiNEAT's example (2024, scored both ways; an earlier version, with both
// threshold steps), table 7.1 and Stanley's parameters (100 seeds each), and
// dpv (20 seeds).

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sinew/common/Cli.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/Seeds.hpp"
#include "sinew/common/neat/Network.hpp"
#include "sinew/master/neat/Neat.hpp"
#include "sinew/worker/tasks/PoleBalancing.hpp"
#include "sinew/worker/tasks/Task.hpp"

namespace {

using namespace sinew;
using Clock = std::chrono::steady_clock;

// A study runs the benchmark config `task_file` (configs/benchmarks/) over
// many seeds, with the NEAT parameters of `neat_file` (the same file if
// empty) and `overlay` (NeatConfig text format) merged over them, and
// `task_overlay` (BenchmarkTaskConfig text format) over its task.
struct StudySpec {
  std::string name;
  std::string description;
  std::string task_file;
  std::string neat_file;
  std::string overlay;
  std::uint32_t seeds = 100;
  std::string task_overlay;
};

// A study resolved from its files.
struct Study {
  std::string name;
  std::string description;
  tasks::TaskRules rules;
  std::uint32_t inputs = 0;
  std::uint32_t outputs = 0;
  v1::NeatConfig config;
  neat::Network::Options network;
  std::uint32_t seeds = 100;
  std::uint32_t generations = 100;  // a run not solved within this many is a failure
};

// The parameter sets (docs/neat.md, "Benchmarks"), each in its config:
// MultiNEAT's own XOR example (examples/TestNEAT_xor.py) as of 2024 and an
// earlier version of it; the dissertation's table 7.1 (Sinew's defaults)
// at population 150; NEAT 1.2.1's pole2_markov.ne / test.ne in Stanley's
// vocabulary (Stanley and Miikkulainen 2002 used it for XOR and the double
// pole); its p2nv.ne for the double pole without velocities, population
// 1000.
const std::vector<std::string> kDefaultStudies = {"xor-multineat",
                                                  "xor-multineat-scored",
                                                  "xor-multineat-earlier",
                                                  "xor-multineat-earlier-step03",
                                                  "xor-table71",
                                                  "xor-stanley",
                                                  "dpv"};

std::vector<StudySpec> all_studies() {
  return {
      {"xor-multineat", "XOR, MultiNEAT's XOR example parameters (2024)",
       "xor_multineat_example.yaml", "", "", 100, ""},
      // As the example scores and stops: two synchronous activations per
      // pattern, solved when the fitness exceeds 15.
      {"xor-multineat-scored",
       "XOR, MultiNEAT's XOR example parameters (2024), scored as the example: two "
       "synchronous activations, solved above fitness 15",
       "xor_multineat_example.yaml", "", "", 100,
       "network { mode: SYNCHRONOUS } activations: 2 solve_fitness: 15"},
      {"xor-multineat-earlier", "XOR, an earlier MultiNEAT XOR example's parameters",
       "xor_multineat_example_earlier.yaml", "", "", 100, ""},
      // The earlier example leaves the threshold step at MultiNEAT's
      // default: 0.3 in 2012-2015 (CompatTresholdModifier), 0.1 since.
      {"xor-multineat-earlier-step03",
       "XOR, an earlier MultiNEAT XOR example's parameters, threshold step 0.3 (MultiNEAT "
       "2012-2015)",
       "xor_multineat_example_earlier.yaml", "", "compatibility_modifier: 0.3", 100, ""},
      {"xor-table71", "XOR, the dissertation's table 7.1 parameters", "xor_table71.yaml", "", "",
       100, ""},
      {"xor-stanley", "XOR, NEAT 1.2.1 parameters (Stanley vocabulary)", "xor_stanley.yaml", "", "",
       100, ""},
      {"dpv", "double pole with velocities, NEAT 1.2.1 parameters", "double_pole.yaml", "", "", 20,
       ""},
      {"dpv-multineat",
       "double pole with velocities, the earlier MultiNEAT XOR example's parameters",
       "double_pole.yaml", "xor_multineat_example_earlier.yaml", "", 20, ""},
      {"dpnv", "double pole without velocities, NEAT 1.2.1 p2nv parameters",
       "double_pole_no_velocities.yaml", "", "", 10, ""},
      {"pole1", "single pole, NEAT 1.2.1 parameters, random starts", "single_pole.yaml", "", "", 20,
       ""},
  };
}

// Keeps the parser's first complaint for our one-line error (protobuf
// would otherwise log it on a line of its own).
class FirstError : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (text.empty())
      text = std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
  }
  std::string text;
};

template <class Message>
Message merged(Message message, const std::string& text) {
  if (text.empty())
    return message;
  google::protobuf::TextFormat::Parser parser;
  FirstError error;
  parser.RecordErrorsTo(&error);
  Message overlay;
  if (!parser.ParseFromString(text, &overlay)) {
    throw ConfigError("'" + text + "' is not a " + message.GetDescriptor()->name() +
                      " in text format (" + error.text + ")");
  }
  message.MergeFrom(overlay);
  return message;
}

Study resolve(const StudySpec& spec, const std::filesystem::path& dir) {
  const v1::ExperimentConfig task = load_experiment(dir / spec.task_file);
  const v1::ExperimentConfig params =
      spec.neat_file.empty() ? task : load_experiment(dir / spec.neat_file);
  if (!task.scenario().has_task())
    throw ConfigError((dir / spec.task_file).string() + ": not a benchmark task config");
  Study s;
  s.name = spec.name;
  s.description = spec.description;
  const v1::BenchmarkTaskConfig t = merged(task.scenario().task(), spec.task_overlay);
  s.rules = tasks::task_rules(t);
  v1::ScenarioConfig scenario = task.scenario();
  *scenario.mutable_task() = t;
  const NetworkShape shape = network_shape(scenario);
  s.inputs = static_cast<std::uint32_t>(shape.inputs);
  s.outputs = static_cast<std::uint32_t>(shape.outputs);
  s.config = merged(params.neat(), spec.overlay);
  s.network = {t.network().mode(), t.network().bias()};
  s.seeds = spec.seeds;
  s.generations = static_cast<std::uint32_t>(task.generations());
  return s;
}

// --- One run -------------------------------------------------------------------

struct RunResult {
  bool solved = false;
  std::uint64_t evaluations = 0;     // genomes evaluated up to and including the solving generation
  std::uint32_t generations = 0;     // generations evaluated
  std::size_t hidden = 0;            // hidden neurons of the first solver
  std::size_t links = 0;             // enabled links of the first solver
  std::uint32_t generalization = 0;  // dpnv only
  double epoch_seconds = 0.0;        // total time in epoch()
  std::size_t species = 0;           // at the end
};

bool g_trace = false;  // --trace: one line per generation

RunResult run_one(const Study& study, std::uint64_t seed) {
  const neat::Neat engine(study.config, study.inputs, study.outputs);
  Rng rng(evolution_seed(seed));
  neat::Population population = engine.initial_population(rng);
  RunResult result;
  std::vector<double> fitness;
  for (std::uint32_t gen = 0; gen < study.generations; ++gen) {
    const std::size_t n = population.genomes.size();
    fitness.assign(n, 0.0);
    std::ptrdiff_t solver = -1;
    const bool dpnv = study.rules.kind == v1::BenchmarkTaskConfig::DOUBLE_POLE_NO_VELOCITIES;
    for (std::size_t i = 0; i < n; ++i) {
      neat::Network net(population.genomes[i], study.network);
      if (dpnv) {  // Gruau's fitness only; the champion is tested below
        fitness[i] = tasks::gruau_fitness(net);
        continue;
      }
      const tasks::TaskScore s =
          tasks::score_task(study.rules, net, population.genomes[i].hidden_count(),
                            evaluation_seed(seed, gen, static_cast<std::uint32_t>(i), 0));
      fitness[i] = s.fitness;
      if (s.solved && solver < 0)
        solver = static_cast<std::ptrdiff_t>(i);
    }
    if (dpnv) {
      // As NEAT 1.2.1: only the generation's champion is tested for the
      // 100,000 steps and the generalisation starts.
      const auto best = static_cast<std::size_t>(std::max_element(fitness.begin(), fitness.end()) -
                                                 fitness.begin());
      neat::Network net(population.genomes[best], study.network);
      const tasks::TaskScore s =
          tasks::score_task(study.rules, net, population.genomes[best].hidden_count(), 0);
      result.generalization = std::max(result.generalization, s.generalization);
      if (s.solved)
        solver = static_cast<std::ptrdiff_t>(best);
    }
    result.generations = gen + 1;
    result.evaluations += n;
    if (g_trace) {
      double hidden = 0.0;
      double links = 0.0;
      for (const auto& g : population.genomes) {
        hidden += static_cast<double>(g.hidden_count());
        links += static_cast<double>(g.links.size());
      }
      std::printf(
          "seed %llu gen %u: best %.4f, %zu species, threshold %.3f, mean hidden %.2f, "
          "mean links %.2f\n",
          static_cast<unsigned long long>(seed), gen,
          *std::max_element(fitness.begin(), fitness.end()), population.species.size(),
          population.compatibility_threshold, hidden / static_cast<double>(n),
          links / static_cast<double>(n));
    }
    if (solver >= 0) {
      const auto& g = population.genomes[static_cast<std::size_t>(solver)];
      result.solved = true;
      result.hidden = g.hidden_count();
      result.links = static_cast<std::size_t>(std::count_if(
          g.links.begin(), g.links.end(), [](const neat::LinkGene& l) { return l.enabled; }));
      break;
    }
    const auto t0 = Clock::now();
    engine.epoch(population, fitness, rng);
    result.epoch_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  result.species = population.species.size();
  return result;
}

// --- Tables ------------------------------------------------------------------------

struct Summary {
  double mean = 0.0;
  double sd = 0.0;
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;
};

Summary summarize(std::vector<double> xs) {
  Summary s;
  if (xs.empty())
    return s;
  std::sort(xs.begin(), xs.end());
  double sum = 0.0;
  for (double x : xs)
    sum += x;
  s.mean = sum / static_cast<double>(xs.size());
  double ss = 0.0;
  for (double x : xs)
    ss += (x - s.mean) * (x - s.mean);
  s.sd = xs.size() > 1 ? std::sqrt(ss / static_cast<double>(xs.size() - 1)) : 0.0;
  const std::size_t m = xs.size() / 2;
  s.median = xs.size() % 2 == 1 ? xs[m] : (xs[m - 1] + xs[m]) / 2.0;
  s.min = xs.front();
  s.max = xs.back();
  return s;
}

void run_study(const Study& study, std::uint64_t first_seed, unsigned jobs) {
  std::vector<RunResult> results(study.seeds);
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

  std::vector<double> evals;
  std::vector<double> gens;
  std::vector<double> hidden;
  std::vector<double> links;
  std::vector<double> generalization;
  double epoch_seconds = 0.0;
  std::uint64_t epochs = 0;
  std::uint32_t failures = 0;
  std::string failed_seeds;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const RunResult& r = results[i];
    epoch_seconds += r.epoch_seconds;
    epochs += r.solved ? r.generations - 1 : r.generations;
    if (!r.solved) {
      ++failures;
      failed_seeds += " " + std::to_string(first_seed + i);
      continue;
    }
    evals.push_back(static_cast<double>(r.evaluations));
    gens.push_back(static_cast<double>(r.generations));
    hidden.push_back(static_cast<double>(r.hidden));
    links.push_back(static_cast<double>(r.links));
    generalization.push_back(static_cast<double>(r.generalization));
  }
  const Summary e = summarize(evals);
  const Summary g = summarize(gens);
  const Summary h = summarize(hidden);
  const Summary l = summarize(links);
  std::printf("\n%s: %s\n", study.name.c_str(), study.description.c_str());
  std::printf("population %d, %u seeds from %llu, at most %u generations\n",
              study.config.population(), study.seeds, static_cast<unsigned long long>(first_seed),
              study.generations);
  std::printf(
      "| solved | failures | evaluations mean (sd) | median | min | max | generations mean |"
      " hidden neurons mean (sd) | enabled links mean |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  std::printf("| %zu/%u | %u | %.0f (%.0f) | %.0f | %.0f | %.0f | %.1f | %.2f (%.2f) | %.2f |\n",
              evals.size(), study.seeds, failures, e.mean, e.sd, e.median, e.min, e.max, g.mean,
              h.mean, h.sd, l.mean);
  if (study.rules.kind == v1::BenchmarkTaskConfig::DOUBLE_POLE_NO_VELOCITIES &&
      !generalization.empty()) {
    std::printf("generalisation of the solvers (of 625): mean %.1f\n",
                summarize(generalization).mean);
  }
  if (failures > 0)
    std::printf("failed seeds:%s\n", failed_seeds.c_str());
  std::printf("wall %.1f s with %u job(s); epoch() mean %.3f ms over %llu epochs\n", wall, jobs,
              epochs > 0 ? 1e3 * epoch_seconds / static_cast<double>(epochs) : 0.0,
              static_cast<unsigned long long>(epochs));
  std::fflush(stdout);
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
  std::vector<std::string> sets;
  std::string defaults;
  for (const std::string& name : kDefaultStudies)
    defaults += (defaults.empty() ? "" : " ") + name;
  app.add_option("study", names, "studies to run (default: " + defaults + ")");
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
  app.add_option("--set", sets,
                 "NeatConfig fields in protobuf text format, merged into every study's, e.g. "
                 "--set 'multineat { survival_rate: 0.3 }'");
  app.add_flag("--trace", g_trace, "print one line per generation of every run");
  std::string configs = SINEW_BENCHMARK_CONFIGS;
  app.add_option("--configs", configs,
                 "the benchmark configs the studies run (their task, network, generations and "
                 "NEAT parameters)")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e, "sinew-neat-bench");
  }

  const std::vector<StudySpec> studies = all_studies();
  if (list) {
    for (const StudySpec& s : studies) {
      std::printf("%-30s %s (%u seeds; %s)\n", s.name.c_str(), s.description.c_str(), s.seeds,
                  s.task_file.c_str());
    }
    return 0;
  }
  if (names.empty())
    names = kDefaultStudies;
  try {
    for (const std::string& name : names) {
      const auto it = std::find_if(studies.begin(), studies.end(),
                                   [&](const StudySpec& s) { return s.name == name; });
      if (it == studies.end())
        throw ConfigError("unknown study '" + name + "' (see --list)");
      Study s = resolve(*it, configs);
      if (seeds > 0)
        s.seeds = seeds;
      if (generations > 0)
        s.generations = generations;
      if (population > 0)
        s.config.set_population(population);
      for (const std::string& text : sets)
        s.config = merged(s.config, text);
      run_study(s, first_seed, jobs);
    }
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "sinew-neat-bench: %s\n", e.what());
    return kExitUsage;
  } catch (const Error& e) {
    std::fprintf(stderr, "sinew-neat-bench: %s\n", e.what());
    return kExitFailure;
  }
  return 0;
}
