// sinew run: one experiment, a new run or one resumed, with its master.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <ctime>
#include <iostream>
#include <memory>
#include <optional>

#include "app/Commands.hpp"
#include "app/Master.hpp"
#include "sinew/common/Cli.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Log.hpp"
#include "sinew/master/run/Calibration.hpp"
#include "sinew/master/run/Run.hpp"
#include "sinew/master/run/RunDirectory.hpp"
#include "sinew/master/run/RunFiles.hpp"

namespace sinew::app {
namespace {

namespace fs = std::filesystem;

struct RunArgs {
  MasterArgs master;
  std::string config;
  std::vector<std::string> sets;
  std::string out;
  std::optional<int> generations;
  std::optional<std::uint64_t> seed;
  std::string resume;
};

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

std::vector<ConfigOverride> overrides_of(const RunArgs& a) {
  std::vector<ConfigOverride> out;
  for (const auto& s : a.sets)
    out.push_back(parse_override(s));
  if (a.generations)
    out.push_back({"generations", std::to_string(*a.generations)});
  if (a.seed)
    out.push_back({"seed", std::to_string(*a.seed)});
  return out;
}

// The progress line of each generation, and the dashboard's view of it.
std::shared_ptr<master::RunObserver> progress(bool network, bool quiet,
                                              master::Dashboard* dashboard) {
  return master::observe_generations([network, quiet, dashboard](const master::GenerationReport& r,
                                                                 const master::GenerationView&) {
    if (dashboard != nullptr)
      dashboard->publish_generation(r);
    if (quiet)
      return;
    const std::string shape =
        network ? fmt::format("  ({} links, {} hidden, {} species{})", r.connections,
                              r.hidden_nodes, r.species, r.solved > 0 ? ", solved" : "")
                : std::string();
    spdlog::info(
        "gen {:>{}} ({}/{})  best {:.5g}{}  mean {:.5g}  {:.1f} evals/s  {} worker{}  {} left",
        r.generation, std::to_string(r.generations - 1).size(), r.generation + 1, r.generations,
        r.best, shape, r.mean, r.evaluations_per_second, r.workers, r.workers == 1 ? "" : "s",
        hms(r.remaining_seconds));
  });
}

// Runs one experiment into `dir` (a new run, or resumes the one there).
// Returns the exit code: 0 done, 130 interrupted.
int execute_run(const v1::ExperimentConfig& config, const fs::path& dir, bool resuming,
                const MasterArgs& args) {
  const master::RunFiles files(dir);
  Master m(args, config.dispatch(), config.scenario(), dir.filename().string(),
           {{}, {}, dir, dir.filename().string(), {}});
  if (!resuming)
    master::prepare_run_directory(dir, config);
  m.log_to(files.log());
  spdlog::info("run {}: {} generations of {} ({}, {}), seed {}", dir.string(), config.generations(),
               config.has_neat() ? config.neat().population() : config.ga().population(),
               config.name(), config.has_neat() ? "NEAT" : "GA", config.seed());
  std::vector<v1::Task> calibration;
  if (config.dispatch().calibrate())
    calibration.push_back(master::calibration_task(config));
  m.start(std::move(calibration), files.calibration(), files.workers());

  master::RunOptions options;
  options.out_dir = dir;
  options.resume = resuming;
  options.observers.push_back(progress(config.has_neat(), args.quiet, m.dashboard()));
  const master::RunSummary summary = master::run_experiment(config, m.pool(), options);
  m.close(summary.interrupted ? "run interrupted" : "run finished",
          summary.interrupted ? "interrupted" : "finished");
  if (summary.interrupted) {
    // Generations are numbered from 0, in the log as in the files.
    spdlog::warn("interrupted {}; results so far are in {}; continue with: sinew run --resume {}",
                 summary.generations_done == 0
                     ? std::string("before generation 0 was recorded")
                     : fmt::format("after generation {}", summary.generations_done - 1),
                 dir.string(), dir.string());
    return cli::kExitInterrupted;
  }
  std::cout << "results: " << dir.string() << "\n"
            << "best fitness " << summary.best_fitness << " (generation " << summary.best_generation
            << ")\n"
            << "check the champion: sinew-eval --config " << files.config().string()
            << " --champion " << files.best().string() << "\n";
  return 0;
}

int command_run(const RunArgs& a) {
  setup_logging("sinew", parse_log_level(a.master.log_level));
  master::check_protected_mode(a.master.listen);
  const bool resuming = !a.resume.empty();
  if (resuming && (!a.config.empty() || !a.sets.empty() || a.seed || !a.out.empty())) {
    throw ConfigError(
        "--resume takes the run's own config: give no CONFIG, --set, --seed or --out with it "
        "(--generations N extends a run to N generations)");
  }
  if (!resuming && a.config.empty())
    throw ConfigError("run: give a CONFIG file (or --resume RUN_DIR)");
  v1::ExperimentConfig config =
      resuming ? master::load_run_config(a.resume) : load_experiment(a.config, overrides_of(a));
  if (resuming && a.generations)
    config = master::extend_run(a.resume, config, *a.generations);
  const fs::path dir = resuming        ? fs::path(a.resume)
                       : a.out.empty() ? fs::path("runs") / (config.name() + "-" + timestamp())
                                       : fs::path(a.out);
  return execute_run(config, dir, resuming, a.master);
}

}  // namespace

void add_run_command(CLI::App& app, Action& action) {
  const auto* experiment = v1::ExperimentConfig::descriptor();
  auto a = std::make_shared<RunArgs>();
  auto* cmd = app.add_subcommand("run", "Run an experiment: the master plus local workers");
  cmd->add_option("config", a->config, "Experiment config (YAML)");
  cmd->add_option("--resume", a->resume,
                  "Continue the run in this directory from its last checkpoint");
  add_master_options(cmd, a->master,
                     "Local worker processes to start (default: one per core; 0: wait for "
                     "external workers to connect)");
  cmd->add_option("-o,--out", a->out, "Run directory (default: runs/NAME-TIMESTAMP)");
  cmd->add_option("-g,--generations", a->generations,
                  "Override the number of generations (with --resume: extend a run to this many)")
      ->check(cli::range_of_key(experiment, "generations"));
  cmd->add_option("--seed", a->seed, "Override the run seed")
      ->check(cli::range_of_key(experiment, "seed"));
  cmd->add_option("-s,--set", a->sets, "Override a config key: KEY=VALUE, e.g. ga.population=50");
  cmd->add_option("--log-level", a->master.log_level, "debug, info, warn or error")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", a->master.quiet, "No progress line");
  cmd->final_callback([&action, a] { action = [a] { return command_run(*a); }; });
}

}  // namespace sinew::app
