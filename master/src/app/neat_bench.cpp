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
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "sinew/common/Cli.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/Results.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/Seeds.hpp"
#include "sinew/common/neat/Network.hpp"
#include "sinew/master/evolution/Evolver.hpp"
#include "sinew/master/pool/InProcessPool.hpp"
#include "sinew/master/run/Run.hpp"
#include "sinew/master/run/RunDirectory.hpp"
#include "sinew/master/stats/Stats.hpp"
#include "sinew/tasks/Task.hpp"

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
  std::string reference;          // the published or measured figure the study compares with
  std::uint32_t generations = 0;  // 0: the config's
  std::uint32_t block = 0;        // > 0: also a row per block of this many seeds
};

// A study resolved from its files: the experiment each of its runs is
// (seed aside) and the task its in-process pool evaluates.
struct Study {
  std::string name;
  std::string description;
  v1::ExperimentConfig experiment;
  tasks::TaskModel task;
  std::uint32_t seeds = 100;
  std::string reference;
  std::uint32_t block = 0;
};

// The parameter sets (docs/neat.md, "Benchmarks"), each in its config:
// MultiNEAT's own XOR example (examples/TestNEAT_xor.py) as of 2024 and an
// earlier version of it; the dissertation's table 7.1 (Sinew's defaults)
// at population 150; NEAT 1.2.1's pole2_markov.ne / test.ne in Stanley's
// vocabulary (Stanley and Miikkulainen 2002 used it for XOR and the double
// pole); its p2nv.ne for the double pole without velocities, population
// 1000.
const std::vector<std::string> kDefaultStudies = {"xor-multineat",
                                                  "xor-multineat-300",
                                                  "xor-multineat-scored",
                                                  "xor-multineat-scored-300",
                                                  "xor-multineat-earlier",
                                                  "xor-multineat-earlier-step03",
                                                  "xor-table71",
                                                  "xor-stanley",
                                                  "dpv"};

// The figures the studies compare with (docs/neat.md, "Benchmarks").
constexpr const char* kMultineatStanleyCriterion =
    "MultiNEAT 2024 head, same parameters, one feed-forward pass and the 0.5 criterion, 300 "
    "generations: 100/100 at 3,441";
constexpr const char* kMultineatExampleScoring =
    "MultiNEAT 2024 head, its example's scoring, 300 generations: 100/100 at 5,131";
constexpr const char* kPublishedXor = "NEAT 1.2.1 published (Stanley 2002): 100/100 at 4,755";
constexpr const char* kPublishedDpv = "NEAT published: 3,600";
constexpr const char* kPublishedDpnv = "NEAT 1.2.1 published: 33,184";

std::vector<StudySpec> all_studies() {
  const std::string scored = "network { mode: SYNCHRONOUS } activations: 2 solve_fitness: 15";
  return {
      {"xor-multineat", "XOR, MultiNEAT's XOR example parameters (2024)",
       "xor_multineat_example.yaml", "", "", 100, "", kMultineatStanleyCriterion},
      {"xor-multineat-300",
       "XOR, MultiNEAT's XOR example parameters (2024), 300 generations as the example allows",
       "xor_multineat_example.yaml", "", "", 100, "", kMultineatStanleyCriterion, 300},
      // As the example scores and stops: two synchronous activations per
      // pattern, solved when the fitness exceeds 15.
      {"xor-multineat-scored",
       "XOR, MultiNEAT's XOR example parameters (2024), scored as the example: two "
       "synchronous activations, solved above fitness 15",
       "xor_multineat_example.yaml", "", "", 100, scored, kMultineatExampleScoring},
      {"xor-multineat-scored-300",
       "XOR, MultiNEAT's XOR example parameters (2024), scored as the example, 300 generations",
       "xor_multineat_example.yaml", "", "", 100, scored, kMultineatExampleScoring, 300},
      {"xor-multineat-earlier", "XOR, an earlier MultiNEAT XOR example's parameters",
       "xor_multineat_example_earlier.yaml", "", "", 100, "", ""},
      // The earlier example leaves the threshold step at MultiNEAT's
      // default: 0.3 in 2012-2015 (CompatTresholdModifier), 0.1 since.
      {"xor-multineat-earlier-step03",
       "XOR, an earlier MultiNEAT XOR example's parameters, threshold step 0.3 (MultiNEAT "
       "2012-2015)",
       "xor_multineat_example_earlier.yaml", "", "compatibility_modifier: 0.3", 100, "", ""},
      {"xor-table71", "XOR, the dissertation's table 7.1 parameters", "xor_table71.yaml", "", "",
       100, "", ""},
      {"xor-stanley", "XOR, NEAT 1.2.1 parameters (Stanley vocabulary)", "xor_stanley.yaml", "", "",
       100, "", kPublishedXor},
      {"dpv", "double pole with velocities, NEAT 1.2.1 parameters", "double_pole.yaml", "", "", 20,
       "", kPublishedDpv},
      {"dpv-multineat",
       "double pole with velocities, the earlier MultiNEAT XOR example's parameters",
       "double_pole.yaml", "xor_multineat_example_earlier.yaml", "", 20, "", kPublishedDpv},
      // NEAT 1.2.1's pole2_epoch: one champion a generation is solve-tested
      // (neat::champion_to_test), as `sinew run` does.
      {"dpnv", "double pole without velocities, NEAT 1.2.1 p2nv parameters and champion rule",
       "double_pole_no_velocities.yaml", "", "", 40, "", kPublishedDpnv, 0, 20},
      {"pole1", "single pole, NEAT 1.2.1 parameters, random starts", "single_pole.yaml", "", "", 20,
       "", ""},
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
  s.experiment = task;
  v1::BenchmarkTaskConfig& t = *s.experiment.mutable_scenario()->mutable_task();
  t = merged(t, spec.task_overlay);
  *s.experiment.mutable_neat() = merged(params.neat(), spec.overlay);
  if (spec.generations > 0)
    s.experiment.set_generations(static_cast<int>(spec.generations));
  s.experiment.set_stop_when_solved(true);  // a run ends at its first solver
  s.task.rules = tasks::task_rules(t);
  s.task.options = {t.network().mode(), t.network().bias()};
  s.task.shape = network_shape(s.experiment.scenario());
  s.seeds = spec.seeds;
  s.reference = spec.reference;
  s.block = spec.block;
  return s;
}

// --- One run -------------------------------------------------------------------

struct RunResult {
  bool solved = false;
  std::uint64_t evaluations = 0;  // genomes evaluated up to and including the solving generation
  std::uint64_t neat_evaluations = 0;  // as NEAT 1.2.1 counts them (Evolver::neat_genome_ids)
  std::uint32_t generations = 0;       // generations evaluated
  std::size_t hidden = 0;              // hidden neurons of the solver
  std::size_t links = 0;               // enabled links of the solver
  std::uint32_t generalization = 0;    // champion-tested tasks: the solver's starts survived
  std::uint32_t solve_tests = 0;       // champion-tested tasks: solve tests run
  double epoch_seconds = 0.0;          // total time in epoch()
  std::size_t species = 0;             // at the end
};

bool g_trace = false;  // --trace: one line per generation

// The winner NEAT 1.2.1's experiment reports among a generation's solvers:
// the champion it tested (pole2_epoch without velocities), the first one
// (pole2_epoch with velocities: its champion, the first of the top
// fitness), else the last (xor_epoch and pole1_epoch keep the last).
std::ptrdiff_t neat_winner(v1::BenchmarkTaskConfig::Kind kind, std::ptrdiff_t tested,
                           std::ptrdiff_t first, std::ptrdiff_t last) {
  if (champion_tested(kind))
    return tested;
  return kind == v1::BenchmarkTaskConfig::DOUBLE_POLE ? first : last;
}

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

// What one generation of a run says about the run (RunLoop's record stage
// calls it): its evaluations so far, and whether and how it solved the task.
void observe(const Study& study, std::uint64_t seed, const master::GenerationView& g,
             RunResult& r) {
  const std::size_t n = g.results.size();
  r.generations = g.generation + 1;
  r.evaluations += n;
  r.epoch_seconds += g.breed_seconds;
  r.species = static_cast<std::size_t>(g.evolver->species());
  // NEAT 1.2.1's genome ids: its experiments walk the population in this
  // order, so its first and last solvers are those of the lowest and highest id.
  const std::vector<std::uint64_t> neat_id = g.evolver->neat_genome_ids();
  const auto id_of = [&](std::size_t i) { return neat_id.empty() ? i : neat_id[i]; };
  std::ptrdiff_t first = -1;  // Sinew's first solver (its size is reported)
  std::ptrdiff_t neat_first = -1;
  std::ptrdiff_t neat_last = -1;
  std::ptrdiff_t champion = -1;
  if (g.solve_test != nullptr) {  // one champion a generation, NEAT 1.2.1's rule
    ++r.solve_tests;
    if (metric(*g.solve_test, "solved", 0.0) == 1.0) {
      first = neat_first = neat_last = champion = g.solve_test->id().individual();
      r.generalization = static_cast<std::uint32_t>(metric(*g.solve_test, "generalization", 0.0));
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      if (metric(g.results[i], "solved", 0.0) != 1.0)
        continue;
      const auto at = static_cast<std::ptrdiff_t>(i);
      first = first < 0 ? at : first;
      if (neat_first < 0 || id_of(i) < id_of(static_cast<std::size_t>(neat_first)))
        neat_first = at;
      if (neat_last < 0 || id_of(i) > id_of(static_cast<std::size_t>(neat_last)))
        neat_last = at;
    }
  }
  if (g_trace)
    print_trace(seed, g);
  if (first < 0)
    return;
  const master::GenomeSize size = g.evolver->genome_size(static_cast<std::size_t>(first));
  r.solved = true;
  r.hidden = static_cast<std::size_t>(size.hidden_nodes);
  r.links = static_cast<std::size_t>(size.connections);
  const auto winner =
      static_cast<std::size_t>(neat_winner(study.task.rules.kind, champion, neat_first, neat_last));
  r.neat_evaluations = static_cast<std::uint64_t>(n) * g.generation + id_of(winner);
}

// One run of the study, through the run loop every front end uses
// (master::run_experiment), on a pool that scores the task in this thread
// and writes no files.
RunResult run_one(const Study& study, std::uint64_t seed) {
  v1::ExperimentConfig config = study.experiment;
  config.set_seed(seed);
  master::InProcessPool pool(
      config.scenario(), [&study](const v1::ScenarioConfig&, const v1::Task& task) {
        return tasks::run_task(study.task, task.genome(), task.seed(), task.solve_test());
      });
  RunResult result;
  master::RunOptions options;  // no out_dir: no files
  options.observers.push_back(master::observe_generations(
      [&](const master::GenerationReport&, const master::GenerationView& g) {
        observe(study, seed, g, result);
      }));
  master::run_experiment(config, pool, options);
  return result;
}

// --- Tables ------------------------------------------------------------------------

// Mean, sd, median, min and max: the one summary the master computes (Stats.hpp).
using stats::summarize;
using stats::Summary;

// The solved runs of results[begin, end) (seeds first_seed + begin, ...).
struct Rows {
  std::uint32_t runs = 0;
  std::uint32_t failures = 0;
  std::string failed_seeds;
  std::vector<double> evals, neat_evals, gens, hidden, links, generalization;
};

Rows collect(const std::vector<RunResult>& results, std::size_t begin, std::size_t end,
             std::uint64_t first_seed) {
  Rows r;
  for (std::size_t i = begin; i < end; ++i) {
    const RunResult& x = results[i];
    ++r.runs;
    if (!x.solved) {
      ++r.failures;
      r.failed_seeds += " " + std::to_string(first_seed + i);
      continue;
    }
    r.evals.push_back(static_cast<double>(x.evaluations));
    r.neat_evals.push_back(static_cast<double>(x.neat_evaluations));
    r.gens.push_back(static_cast<double>(x.generations));
    r.hidden.push_back(static_cast<double>(x.hidden));
    r.links.push_back(static_cast<double>(x.links));
    r.generalization.push_back(static_cast<double>(x.generalization));
  }
  return r;
}

// One table row: solved/runs, failures, Sinew's evaluations (mean (sd),
// median, min, max), generations, hidden neurons, links, NEAT 1.2.1's
// count, what it compares with.
void print_row(const std::string& label, const Rows& r, const std::string& reference) {
  const Summary e = summarize(r.evals);
  const Summary g = summarize(r.gens);
  const Summary h = summarize(r.hidden);
  const Summary l = summarize(r.links);
  const Summary n = summarize(r.neat_evals);
  std::printf(
      "|%s %zu/%u | %u | %.0f (%.0f) | %.0f | %.0f | %.0f | %.1f | %.2f (%.2f) | %.2f | "
      "%.0f | %s |\n",
      label.empty() ? "" : (" " + label + " |").c_str(), r.evals.size(), r.runs, r.failures, e.mean,
      e.sd, e.median, e.min, e.max, g.mean, h.mean, h.sd, l.mean, n.mean,
      reference.empty() ? "-" : reference.c_str());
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

  double epoch_seconds = 0.0;
  std::uint64_t epochs = 0;
  std::uint64_t solve_tests = 0;
  for (const RunResult& r : results) {
    epoch_seconds += r.epoch_seconds;
    epochs += r.generations - 1;  // the last generation is not bred from
    solve_tests += r.solve_tests;
  }
  const Rows all = collect(results, 0, results.size(), first_seed);
  const char* header =
      "| solved | failures | evaluations mean (sd) | median | min | max | generations mean |"
      " hidden neurons mean (sd) | enabled links mean | NEAT 1.2.1 count mean | compare with |\n";
  const char* rule = "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::printf("\n%s: %s\n", study.name.c_str(), study.description.c_str());
  std::printf("population %d, %u seeds from %llu, at most %d generations\n",
              study.experiment.neat().population(), study.seeds,
              static_cast<unsigned long long>(first_seed), study.experiment.generations());
  std::printf("%s%s", header, rule);
  print_row("", all, study.reference);
  if (study.block > 0 && study.block < study.seeds) {
    std::printf("\n| seeds |%s| --- |%s", header + 1, rule + 1);
    for (std::size_t b = 0; b < results.size(); b += study.block) {
      const std::size_t e = std::min<std::size_t>(b + study.block, results.size());
      print_row(std::to_string(first_seed + b) + "-" + std::to_string(first_seed + e - 1),
                collect(results, b, e, first_seed), study.reference);
    }
  }
  std::printf(
      "evaluations: every genome of every generation up to the solving one; NEAT 1.2.1's "
      "count: population x (generation - 1) + the winner's genome id\n");
  if (champion_tested(study.task.rules.kind) && !all.generalization.empty()) {
    const Summary s = summarize(all.generalization);
    std::printf(
        "generalisation of the solvers (of 625): mean %.1f, min %.0f, max %.0f; %llu solve "
        "tests (one champion a generation, NEAT 1.2.1's rule)\n",
        s.mean, s.min, s.max, static_cast<unsigned long long>(solve_tests));
  }
  if (all.failures > 0)
    std::printf("failed seeds:%s\n", all.failed_seeds.c_str());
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
        s.experiment.set_generations(static_cast<int>(generations));
      if (population > 0)
        s.experiment.mutable_neat()->set_population(population);
      for (const std::string& text : sets)
        *s.experiment.mutable_neat() = merged(s.experiment.neat(), text);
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
