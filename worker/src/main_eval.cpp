// sinew-eval: evaluates one genome outside a run, exactly as a worker would,
// to replay a champion or check a config: a robot under the DMM or a network
// controller, or a benchmark task. Prints the result on stdout.

#include <google/protobuf/util/json_util.h>

#include <CLI/CLI.hpp>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "ReplayPage.hpp"
#include "sinew/common/Cli.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Results.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/robots/Robot.hpp"
#include "sinew/worker/EvaluateOne.hpp"
#include "sinew/worker/Simulation.hpp"

namespace {

namespace fs = std::filesystem;
namespace pbu = google::protobuf::util;

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw sinew::ConfigError(path.string() + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw sinew::ConfigError(path.string() + ": cannot read file");
  return text.str();
}

void parse_json(const fs::path& path, google::protobuf::Message& msg) {
  const auto status = pbu::JsonStringToMessage(read_file(path), &msg);
  if (!status.ok()) {
    throw sinew::ConfigError(path.string() + ": not a " + msg.GetDescriptor()->name() +
                             " in JSON: " + std::string(status.message()));
  }
}

// One line per value, full precision: the output a script can diff.
void print_text(const sinew::v1::Result& r) {
  std::printf("fitness %.17g\n", r.fitness());
  std::printf("outcome %s\n", sinew::v1::Outcome_Name(r.outcome()).c_str());
  for (const auto& m : r.metrics())
    std::printf("%s %.17g\n", m.name().c_str(), m.value());
  if (r.has_error())
    std::printf("error %s\n", r.error().c_str());
}

// The trace's columns (sinew::worker::trace_columns) at full precision.
void write_trace(const fs::path& path, const sinew::worker::EvaluationTrace& t) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out)
    throw sinew::ConfigError(path.string() + ": cannot create file");
  const auto columns = sinew::worker::trace_columns(t);
  for (std::size_t c = 0; c < columns.size(); ++c)
    out << (c == 0 ? "" : ",") << columns[c].name;
  out << '\n';
  char num[32];
  for (std::size_t k = 0; k < t.time.size(); ++k) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      std::snprintf(num, sizeof num, c == 0 ? "%.17g" : ",%.17g", columns[c].values[k]);
      out << num;
    }
    out << '\n';
  }
  if (!out.flush())
    throw sinew::ConfigError(path.string() + ": cannot write file");
}

// What --replay and --record ask for.
struct ReplayRequest {
  std::string page;       // --replay FILE.html
  std::string recording;  // --record FILE.json
  double rate = 50.0;     // Hz, --replay-rate
  bool wanted() const { return !page.empty() || !recording.empty(); }
};

// Fills in who was replayed and whether the fitness is the recorded one,
// bit for bit. Throws sinew::Error (exit 1, nothing written) if it should
// be and is not.
void check_recording(const sinew::v1::ChampionRecord* champion, const std::string& champion_file,
                     const sinew::v1::ExperimentConfig& config, std::uint64_t seed,
                     const std::string& changed, const sinew::v1::Result& result,
                     sinew::v1::Recording& recording) {
  if (recording.time_size() == 0) {
    throw sinew::Error("nothing to replay: the evaluation ended " +
                       sinew::v1::Outcome_Name(result.outcome()) +
                       " before its first step: " + result.error());
  }
  recording.set_config_name(config.name());
  recording.set_seed(seed);
  *recording.mutable_result() = result;
  if (champion == nullptr) {
    recording.set_fitness_note("a bare genome (--genome): no recorded fitness to compare");
    return;
  }
  recording.set_champion_file(champion_file);
  recording.set_generation(champion->generation());
  recording.set_individual(champion->individual());
  if (!changed.empty()) {
    recording.set_fitness_note(changed);
  } else if (seed != champion->seed()) {
    recording.set_fitness_note("another seed than the champion's (--seed)");
  } else if (config.trials() > 1) {
    recording.set_fitness_note("the champion's fitness is the mean of " +
                               std::to_string(config.trials()) + " trials; this is one");
  } else if (std::bit_cast<std::uint64_t>(result.fitness()) !=
             std::bit_cast<std::uint64_t>(champion->fitness())) {
    char text[160];
    std::snprintf(text, sizeof text, "%.17g, but %s records %.17g", result.fitness(),
                  champion_file.c_str(), champion->fitness());
    throw sinew::Error(std::string("the replay is not the champion's evaluation: its fitness is ") +
                       text +
                       " (another config, a --set, or another build of the physics?); wrote "
                       "no replay");
  } else {
    recording.set_fitness_checked(true);
  }
}

void write_replay(const ReplayRequest& request, const sinew::v1::Recording& recording) {
  namespace replay = sinew::worker::replay;
  if (!request.page.empty())
    replay::write_file(request.page, replay::page(recording), replay::kPageTag);
  if (!request.recording.empty())
    replay::write_file(request.recording, replay::json(recording), replay::kRecordingTag);
}

bool has_body_genes(const sinew::RobotKind& kind) {
  return kind.body_genes > 0;
}

// The swap test (the amphibian's, section 4.3.5): the genes that make the
// body (its row's body_genes) from another champion.
void swap_body(const sinew::v1::ExperimentConfig& config, const fs::path& file,
               sinew::v1::Genome& g) {
  const sinew::RobotKind* kind = sinew::find_robot_kind(config.scenario().robot());
  if (kind == nullptr || !has_body_genes(*kind))
    throw sinew::ConfigError("--body-from: only " + sinew::robot_names(has_body_genes, "or") +
                             " (" + sinew::robot_keys(has_body_genes) +
                             ") has a body in its genome");
  sinew::v1::ChampionRecord body;
  parse_json(file, body);
  const int genes =
      static_cast<int>(sinew::gene_layout(sinew::compile_scenario(config.scenario())).genes.size());
  if (body.genome().genes_size() != genes || g.genes_size() != genes)
    throw sinew::ConfigError("--body-from: " + file.string() + " and the evaluated genome must " +
                             "both have " + kind->name + "'s " + std::to_string(genes) + " genes");
  for (int i = 0; i < kind->body_genes; ++i)
    g.set_genes(i, body.genome().genes(i));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Evaluates one genome in the scenario of an experiment config, as a worker would, and\n"
      "prints fitness, outcome and each metric, one per line at full precision. The scenario\n"
      "is a robot driven by the DMM (genome.genes) or a NEAT network (genome.neat; sc and ic\n"
      "hybrids also genome.genes), or a benchmark task (genome.neat; metrics include solved).\n"
      "Exit status: 0 when the outcome is OUTCOME_OK, 1 for any other outcome (the result\n"
      "is printed all the same), 2 for a bad flag or file.\n"
      "Example: sinew-eval --config RUN/config.yaml --champion RUN/champions/gen_00003.json"};
  std::string config_file;
  std::string champion_file;
  std::string genome_file;
  std::string trace_file;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> overrides;
  bool json = false;
  bool physics_only = false;
  bool solve_test = false;
  app.add_option("--config", config_file, "experiment config (YAML), e.g. a run's config.yaml")
      ->required();
  auto* champion = app.add_option("--champion", champion_file,
                                  "a ChampionRecord JSON (champions/gen_NNNNN.json); its genome "
                                  "and evaluation seed are used");
  auto* genome =
      app.add_option("--genome", genome_file,
                     "a bare Genome JSON ({\"genes\": [...]}, {\"neat\": {...}} or both)");
  champion->excludes(genome);
  std::string body_file;
  app.add_option("--body-from", body_file,
                 "the amphibian: take the body (genes 0-4 of table 4.1) from this champion's "
                 "genome and the controllers from --champion/--genome (the swap test of "
                 "section 4.3.5)");
  app.add_option("--seed", seed,
                 "evaluation seed (default: the champion's seed, or 0 with --genome; a champion of "
                 "a run with several trials replays them all and prints their mean)");
  app.add_option("--set", overrides, "override a config key, e.g. --set scenario.duration=10");
  app.add_flag("--json", json, "print the Result message as JSON instead of lines");
  app.add_flag("--physics-only", physics_only,
               "hold every joint at 0 rad instead of running the controller (robots only)");
  app.add_flag("--solve-test", solve_test,
               "benchmark tasks: run the task's solve test, as the run does on one champion a "
               "generation (the double pole without velocities: 100,000 steps, then the 625 "
               "generalisation starts)");
  app.add_option("--trace", trace_file,
                 "write the step-by-step trajectory to this CSV file (robots only; network "
                 "controllers add their inputs)");
  ReplayRequest replay;
  app.add_option("--replay", replay.page,
                 "write the evaluation as a 3D replay to this HTML file (robots only): one "
                 "self-contained page, opened offline in a browser. With --champion, fails "
                 "(exit 1, nothing written) unless the fitness is the recorded one bit for bit");
  app.add_option("--record", replay.recording,
                 "write the recorded poses, joint angles and ground contacts as JSON (robots "
                 "only), as RUN/replay.json for the gait plots of `sinew report RUN`");
  app.add_option("--replay-rate", replay.rate,
                 "samples per second of --replay and --record (rounded to a whole number of "
                 "physics steps, at most every step)")
      ->default_val(50.0)
      ->check(CLI::PositiveNumber);
  sinew::cli::add_version(app, "sinew-eval");
  try {
    app.parse(argc, argv);
    if (champion->count() == 0 && genome->count() == 0) {
      throw CLI::RequiredError("--champion or --genome");
    }
  } catch (const CLI::ParseError& e) {
    return sinew::cli::parse_error_exit(app, e, "sinew-eval");
  }

  try {
    std::vector<sinew::ConfigOverride> parsed;
    for (const auto& o : overrides)
      parsed.push_back(sinew::parse_override(o));
    if (!fs::exists(config_file))
      throw sinew::ConfigError(config_file + ": no such file");
    const auto config = sinew::load_experiment(config_file, parsed);

    sinew::v1::Genome g;
    sinew::v1::ChampionRecord record;
    if (!champion_file.empty()) {
      parse_json(champion_file, record);
      if (!record.has_genome())
        throw sinew::ConfigError(champion_file + ": has no genome");
      g = record.genome();
    } else {
      parse_json(genome_file, g);
    }
    if (!body_file.empty())
      swap_body(config, body_file, g);

    if (config.scenario().has_task() && (physics_only || !trace_file.empty() || replay.wanted())) {
      throw sinew::ConfigError(
          "--physics-only, --trace, --replay and --record need a robot; this config is a "
          "benchmark task");
    }
    if (solve_test && !config.scenario().has_task())
      throw sinew::ConfigError("--solve-test needs a benchmark task config (scenario.task)");
    sinew::worker::EvaluationTrace trace;
    sinew::worker::EvaluationOptions options;
    options.physics_only = physics_only;
    options.solve_test = solve_test;
    if (!trace_file.empty())
      options.trace = &trace;
    sinew::v1::Recording recording;
    if (replay.wanted()) {
      options.recording = &recording;
      options.recording_rate = replay.rate;
    }
    // A run with several trials per genome recorded their mean: replay every
    // trial of the champion (its seeds follow from the run seed and its
    // place in the run), unless a seed is given.
    const sinew::v1::ChampionRecord* replayed = champion_file.empty() ? nullptr : &record;
    if (sinew::worker::replays_all_trials(config, replayed, seed) &&
        (options.trace != nullptr || options.recording != nullptr))
      throw sinew::ConfigError("--trace, --replay and --record replay one trial: give a --seed");
    const sinew::v1::Result result =
        sinew::worker::evaluate_one(config, g, replayed, seed, options);
    if (!trace_file.empty())
      write_trace(trace_file, trace);
    if (replay.wanted()) {
      const std::string changed = physics_only        ? "--physics-only: the controller did not run"
                                  : body_file.empty() ? ""
                                                      : "--body-from: the body of " + body_file;
      check_recording(replayed, champion_file, config,
                      sinew::worker::evaluation_seed_of(replayed, seed), changed, result,
                      recording);
      write_replay(replay, recording);
    }

    if (json) {
      std::string text;
      pbu::JsonPrintOptions opts;
      opts.add_whitespace = true;
      opts.always_print_primitive_fields = true;
      opts.preserve_proto_field_names = true;
      const auto status = pbu::MessageToJsonString(result, &text, opts);
      if (!status.ok())
        throw sinew::Error("cannot print the result as JSON");
      std::cout << text;
    } else {
      print_text(result);
    }
    // The result is printed whatever it is; only a sound evaluation is a success.
    if (result.outcome() != sinew::v1::OUTCOME_OK) {
      std::cerr << "sinew-eval: the evaluation ended " << sinew::v1::Outcome_Name(result.outcome())
                << (result.has_error() ? ": " + result.error() : std::string()) << '\n';
      return sinew::kExitFailure;
    }
    return 0;
  } catch (const sinew::ConfigError& e) {
    std::cerr << "sinew-eval: " << e.what() << '\n';
    return sinew::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "sinew-eval: " << e.what() << '\n';
    return sinew::kExitFailure;
  }
}
