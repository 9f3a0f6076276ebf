// sinew experiment: a study, every treatment x replicate of a plan, several
// runs at once on one master, then its summaries.

#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <set>

#include "app/Commands.hpp"
#include "app/Master.hpp"
#include "sinew/common/Cli.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Log.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/run/Calibration.hpp"
#include "sinew/master/study/Study.hpp"
#include "sinew/master/study/StudyFiles.hpp"
#include "sinew/master/study/StudyRunner.hpp"

namespace sinew::app {
namespace {

namespace fs = std::filesystem;

struct StudyArgs {
  MasterArgs master;
  std::string plan;
  std::vector<std::string> sets;
  std::string out;
  std::optional<int> generations;
  int replicates = 0;
  std::optional<int> concurrent_runs;
  bool summary_only = false;
};

// The runs of a study share one pool; its dispatch settings are the first
// run's, and every treatment must agree on them.
const v1::DispatchConfig& study_dispatch(const std::vector<master::StudyRun>& runs) {
  const v1::DispatchConfig& first = runs.front().config.dispatch();
  for (const auto& r : runs) {
    if (r.config.dispatch().SerializeAsString() != first.SerializeAsString()) {
      throw ConfigError("treatment " + r.treatment +
                        ": its dispatch.* keys differ from treatment " + runs.front().treatment +
                        "'s, but a study's runs share one worker pool: give every treatment the "
                        "same dispatch settings");
    }
  }
  return first;
}

// One calibration task per scenario of the study (a treatment may change
// the robot or the world), from its first run.
std::vector<v1::Task> calibration_tasks(const std::vector<master::StudyRun>& runs,
                                        master::TaskPool& pool) {
  std::vector<v1::Task> tasks;
  std::set<std::uint64_t> seen;
  for (const auto& r : runs) {
    const std::uint64_t hash = pool.add_scenario(compile_scenario(r.config.scenario()));
    if (seen.insert(hash).second)
      tasks.push_back(master::calibration_task(r.config, hash));
  }
  return tasks;
}

// What the study tells of itself as it goes: a line per run done or
// failed, the progress line, and the dashboard's view.
master::StudyRunOptions study_observers(const std::vector<master::StudyRun>& runs,
                                        const StudyArgs& a, master::Dashboard* dashboard) {
  master::StudyRunOptions options;
  const std::size_t width = std::to_string(runs.size()).size();
  const auto name = [&runs](std::size_t i) {
    return runs[i].treatment + " seed " + std::to_string(runs[i].config.seed());
  };
  options.on_run_done = [&runs, width, name, dashboard](std::size_t i,
                                                        const master::RunSummary& s) {
    if (dashboard)
      dashboard->publish_run_done(i, false);
    spdlog::info("[{:>{}}/{}] {} done: best {:.5g} (generation {})", i + 1, width, runs.size(),
                 name(i), s.best_fitness, s.best_generation);
  };
  options.on_run_failed = [&runs, width, name, dashboard](std::size_t i, const std::string& why) {
    if (dashboard)
      dashboard->publish_run_done(i, true);
    spdlog::error("[{:>{}}/{}] {} failed: {}", i + 1, width, runs.size(), name(i), why);
  };
  if (dashboard) {
    options.observe_run = [dashboard](std::size_t i) {
      return master::observe_generations(
          [dashboard, i](const master::GenerationReport& g, const master::GenerationView&) {
            dashboard->publish_run_generation(i, g);
          });
    };
  }
  if (!a.master.quiet || dashboard) {
    options.on_progress = [quiet = a.master.quiet, dashboard](const master::StudyProgress& p) {
      if (dashboard)
        dashboard->publish_progress(p);
      if (quiet)
        return;
      spdlog::info(
          "study: {}/{} runs done, {} running, {:.1f} evals/s, {} worker{}, {:.0f}% busy, "
          "{} left",
          p.done, p.runs, p.running, p.evaluations_per_second, p.workers, p.workers == 1 ? "" : "s",
          100 * p.utilisation, hms(p.remaining_seconds));
    };
  }
  return options;
}

// Runs every treatment x replicate of a plan not finished yet, several at
// once on one worker pool, each in OUT/TREATMENT/seed_N; finished runs are
// skipped and unfinished ones resumed, so the same command continues an
// interrupted study.
int run_study_runs(const std::vector<master::StudyRun>& runs, const v1::ExperimentPlan& plan,
                   const fs::path& out, const StudyArgs& a) {
  Master m(a.master, study_dispatch(runs), runs.front().config.scenario(), plan.name(),
           {{}, {}, out, plan.name(), runs});
  // Each open run keeps its log and CSV files open (5 descriptors), beside
  // one socket per worker: take what the hard limit allows.
  rlimit files{};
  if (::getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < files.rlim_max) {
    files.rlim_cur = files.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &files);
  }
  const master::StudyFiles study(out);
  m.log_to(study.log());
  m.start(runs.front().config.dispatch().calibrate() ? calibration_tasks(runs, m.pool())
                                                     : std::vector<v1::Task>{},
          study.calibration(), study.workers());
  master::StudyRunOptions options = study_observers(runs, a, m.dashboard());
  options.concurrent_runs = a.concurrent_runs ? *a.concurrent_runs : plan.concurrent_runs();
  const master::StudyOutcome outcome = master::run_study(runs, m.pool(), options);
  m.close(outcome.interrupted ? "study interrupted" : "study finished",
          outcome.interrupted ? "interrupted" : "finished");
  spdlog::info("pool: {:.1f} worker-seconds busy in {} ({:.1f}% utilisation), {} evaluations",
               outcome.busy_seconds, hms(outcome.wall_seconds), 100 * outcome.utilisation,
               outcome.evaluations);
  master::append_study_session(out, outcome);
  if (outcome.interrupted) {
    std::cout << "study interrupted; run the same command again to continue\n";
    return cli::kExitInterrupted;
  }
  return outcome.runs_failed > 0 ? 1 : 0;  // 1: failed while running
}

int command_experiment(const StudyArgs& a) {
  setup_logging("sinew", parse_log_level(a.master.log_level));
  master::check_protected_mode(a.master.listen);
  master::StudyOverrides o;
  o.replicates = a.replicates;
  for (const auto& s : a.sets)
    o.sets.push_back(parse_override(s));
  if (a.generations)
    o.sets.push_back({"generations", std::to_string(*a.generations)});
  v1::ExperimentPlan plan;
  auto runs = master::plan_study(a.plan, o, {}, &plan);
  const fs::path out = a.out.empty() ? fs::path("studies") / plan.name() : fs::path(a.out);
  for (auto& r : runs)
    r.dir = out / r.dir;
  master::check_study_directory(out, runs);
  std::vector<master::RunState> states;
  for (const auto& r : runs)
    states.push_back(master::run_state(r));  // a wrong directory fails before any run
  fs::create_directories(out);
  if (!a.summary_only) {
    master::write_study_plan(out, plan);
    for (std::size_t i = 0; i < runs.size(); ++i) {
      if (states[i] == master::RunState::kShorter) {
        master::extend_study_run(runs[i]);
        states[i] = master::run_state(runs[i]);
      }
    }
  }
  const auto done = std::count(states.begin(), states.end(), master::RunState::kDone);
  std::cout << "study " << out.string() << ": " << runs.size() << " runs ("
            << plan.treatments_size() << " treatment config"
            << (plan.treatments_size() == 1 ? "" : "s") << ", " << plan.replicates()
            << " replicates), " << done << " done" << std::endl;
  int code = 0;
  if (!a.summary_only && done < static_cast<long>(runs.size())) {
    code = run_study_runs(runs, plan, out, a);
    if (code == cli::kExitInterrupted)
      return code;
  }
  const master::StudyFiles files(out);
  std::cout << master::write_study_summary(out, runs) << "\nwrote " << files.summary().string()
            << ", " << files.curves().string() << " and " << files.comparison().string() << "\n";
  return code;
}

}  // namespace

void add_experiment_command(CLI::App& app, Action& action) {
  const auto* experiment = v1::ExperimentConfig::descriptor();
  const auto* plan = v1::ExperimentPlan::descriptor();
  auto a = std::make_shared<StudyArgs>();
  auto* cmd = app.add_subcommand(
      "experiment",
      "Run a study: every treatment of a plan file x its replicates, then summaries and "
      "Wilcoxon tests (docs/experiments.md); run it again to continue an interrupted study");
  cmd->add_option("plan", a->plan, "Plan file (YAML): treatments and replicates")->required();
  cmd->add_option("-r,--replicates", a->replicates, "Override the replicates per treatment")
      ->check(cli::range_of_key(plan, "replicates"));
  cmd->add_option("-j,--concurrent-runs", a->concurrent_runs,
                  "Runs evolving at once on the worker pool (default: the plan's "
                  "concurrent_runs; 0 or unset: enough to fill the pool twice over)")
      ->check(cli::range_of_key(plan, "concurrent_runs"));
  cmd->add_option("-g,--generations", a->generations, "Override the generations of every run")
      ->check(cli::range_of_key(experiment, "generations"));
  cmd->add_option("-s,--set", a->sets, "Override a config key of every treatment: KEY=VALUE");
  add_master_options(cmd, a->master,
                     "Local worker processes (default: one per core; 0: external workers)");
  cmd->add_option("-o,--out", a->out, "Study directory (default: studies/NAME)");
  cmd->add_option("--log-level", a->master.log_level, "debug, info, warn or error")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", a->master.quiet, "No progress line");
  cmd->add_flag("--summary-only", a->summary_only,
                "Run nothing; summarise the runs already in the study directory");
  cmd->final_callback([&action, a] { action = [a] { return command_experiment(*a); }; });
}

}  // namespace sinew::app
