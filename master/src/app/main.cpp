// sinew: runs experiments. `sinew run CONFIG` starts the master and, by
// default, one local worker process per core, and writes a run directory.

#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <optional>
#include <set>
#include <thread>

#include "sinew/common/Cli.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Curve.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Fingerprint.hpp"
#include "sinew/common/Log.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/analysis/FinAnalysis.hpp"
#include "sinew/master/analysis/TailAnalysis.hpp"
#include "sinew/master/dashboard/Dashboard.hpp"
#include "sinew/master/dispatch/Dispatcher.hpp"
#include "sinew/master/dispatch/LocalWorkers.hpp"
#include "sinew/master/report/Report.hpp"
#include "sinew/master/run/Calibration.hpp"
#include "sinew/master/run/Run.hpp"
#include "sinew/master/run/RunDirectory.hpp"
#include "sinew/master/run/RunFiles.hpp"
#include "sinew/master/study/Study.hpp"
#include "sinew/master/study/StudyFiles.hpp"
#include "sinew/master/study/StudyRunner.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sinew;

std::atomic<bool> g_stop{false};
constexpr int kMaxLocalWorkers = 4096;

void on_signal(int) {
  g_stop.store(true);
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

// Whether only this machine can reach the endpoint: ipc, or tcp on
// localhost, [::1] or an address 127.x.y.z (not a name that merely starts so).
bool is_loopback(const std::string& endpoint) {
  if (endpoint.starts_with("ipc://") || endpoint.starts_with("inproc://"))
    return true;
  const std::optional<TcpEndpoint> tcp = split_tcp_endpoint(endpoint);
  if (!tcp)
    return false;
  const std::string_view host = tcp->host;
  if (host == "localhost" || host == "[::1]")
    return true;
  return host.starts_with("127.") && std::count(host.begin(), host.end(), '.') == 3 &&
         host.find_first_not_of("0123456789.") == std::string::npos;
}

struct RunArgs {
  std::string config;
  std::vector<std::string> sets;
  int workers = -1;
  std::string bind = "tcp://127.0.0.1:*";
  std::string out;
  std::optional<int> generations;
  std::optional<std::uint64_t> seed;
  std::string log_level = "info";
  bool quiet = false;
  std::string resume;
  std::string curve_key;
  std::string allow_workers;
  bool insecure = false;
  std::string dashboard;
  std::string dashboard_token;
};

// Protected mode: a master reachable from other hosts admits only workers
// with an allowed CURVE key, unless the user says the network is trusted.
void check_protected_mode(const RunArgs& a) {
  if (a.curve_key.empty() && !a.insecure && !is_loopback(a.bind)) {
    throw ConfigError("--bind " + a.bind +
                      " reaches beyond loopback without encryption, so any host could join and "
                      "answer tasks: give --curve-key KEY --allow-workers FILE (keys from `sinew "
                      "keygen`), or --insecure to accept any worker on a trusted network");
  }
}

// The options by which a master listens and whom it admits, the same for
// `sinew run` and `sinew experiment`.
void add_listen_options(CLI::App* cmd, RunArgs& a) {
  const CLI::Validator bind_endpoint(
      [](std::string& endpoint) { return sinew::endpoint_problem(endpoint, true); }, "ENDPOINT");
  cmd->add_option("-b,--bind", a.bind,
                  "ZeroMQ endpoint to listen on; '*' as port picks a free one. Beyond loopback "
                  "it needs --curve-key and --allow-workers, or --insecure")
      ->capture_default_str()
      ->check(bind_endpoint);
  auto* curve_opt = cmd->add_option(
      "--curve-key", a.curve_key,
      "The master's CURVE key pair (from `sinew keygen`): encrypt, and admit only allowed workers");
  cmd->add_option("--allow-workers", a.allow_workers,
                  "File of allowed worker public keys, one per line")
      ->needs(curve_opt);
  curve_opt->needs("--allow-workers");
  cmd->add_flag("--insecure", a.insecure,
                "Bind beyond loopback without CURVE: any host that reaches the port may join as "
                "a worker (a trusted network only)")
      ->excludes(curve_opt);
}

// The live dashboard's options (docs/dashboard.md), the same for a run and a study.
void add_dashboard_options(CLI::App* cmd, RunArgs& a) {
  auto* dash = cmd->add_option("--dashboard", a.dashboard,
                               "Serve a live view of the run over HTTP at HOST:PORT (PORT alone: "
                               "127.0.0.1:PORT): the report's charts, the workers, the dispatch "
                               "counters. Beyond loopback it needs --dashboard-token");
  cmd->add_option("--dashboard-token", a.dashboard_token,
                  "Every dashboard request must carry this token (?token=TOKEN); 'generate' makes "
                  "one and prints it once. Required beyond loopback")
      ->needs(dash);
}

// The dashboard asked for, bound (before the run writes anything, so a
// port in use leaves no empty run), or nothing. Prints its address once,
// with a generated token.
std::unique_ptr<master::Dashboard> open_dashboard(const RunArgs& a, master::DashboardOptions o) {
  if (a.dashboard.empty())
    return nullptr;
  o.address = master::parse_dashboard_address(a.dashboard);
  const bool generated = a.dashboard_token == "generate";
  o.token = generated ? master::generate_dashboard_token() : a.dashboard_token;
  if (!generated && !o.token.empty() &&
      (o.token.size() < 16 ||
       o.token.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmno"
                                 "pqrstuvwxyz0123456789-._~") != std::string::npos)) {
    throw ConfigError(
        "--dashboard-token: give 16 or more letters, digits or -._~ (or 'generate' for one)");
  }
  if (!o.address.loopback && o.token.empty()) {
    throw ConfigError("--dashboard " + a.dashboard +
                      " reaches beyond loopback, and the dashboard shows the run: give "
                      "--dashboard-token TOKEN (16 or more characters) or --dashboard-token "
                      "generate");
  }
  const std::string token = o.token;
  auto dashboard = std::make_unique<master::Dashboard>(std::move(o));
  spdlog::info("dashboard on {}{}", dashboard->url(), token.empty() ? "" : " (give its token)");
  if (generated)  // on the terminal only, not into log.txt
    std::cout << "dashboard: " << dashboard->url() << "?token=" << token << std::endl;
  return dashboard;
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

// The master's side of a worker pool, the same for a run and a study: the
// dispatcher bound to its address (before anything is written, so a bad
// address leaves no empty run), CURVE keys, and local worker processes.
class MasterPool {
 public:
  MasterPool(const RunArgs& a, const v1::DispatchConfig& dispatch,
             const v1::ScenarioConfig& scenario, const std::string& name)
      : workers_(a.workers >= 0
                     ? a.workers
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))) {
    install_signal_handlers();
    opts_.bind = a.bind;
    opts_.config = dispatch;
    opts_.run_id = name;
    opts_.stop = &g_stop;
    if (!a.curve_key.empty()) {
      master_keys_ = read_curve_secret(a.curve_key);
      opts_.curve = true;
      opts_.curve_secret_key = master_keys_.secret_key;
      opts_.curve_allowed_keys = read_curve_allowlist(a.allow_workers);
      if (workers_ > 0) {
        // Local workers get a key pair of their own for this run.
        local_keys_ = generate_curve_keypair();
        opts_.curve_allowed_keys.insert(local_keys_.public_key);
        opts_.curve_own_key = local_keys_.public_key;
      }
    }
    opts_.on_tick = [this, host = host_name()] {
      if (local_) {
        for (const master::LocalWorkers::Exit& e : local_->reap())
          dispatcher_->worker_died(host, static_cast<std::uint32_t>(e.pid), e.what);
      }
      if (dashboard_ != nullptr)
        dashboard_->publish_pool(dispatcher_->snapshot());
    };
    opts_.on_silent_worker = [this, host = host_name()](const std::string& worker_host,
                                                        std::uint32_t pid) {
      if (local_ && worker_host == host)
        local_->kill_silent(static_cast<pid_t>(pid));
    };
    opts_.is_local_worker = [this, host = host_name()](const std::string& worker_host,
                                                       std::uint32_t pid) {
      return local_ && worker_host == host && local_->owns(static_cast<pid_t>(pid));
    };
    dispatcher_ = std::make_unique<master::Dispatcher>(opts_, compile_scenario(scenario));
    if (workers_ > 0)
      worker_binary_ = master::LocalWorkers::find_worker_binary();
  }

  master::Dispatcher& dispatcher() { return *dispatcher_; }
  // The dashboard gets the workers and counters from now on (may be null).
  void show_on(master::Dashboard* dashboard) { dashboard_ = dashboard; }

  // Every worker that joins first evaluates `tasks` (docs/reliability.md,
  // "Determinism across machines"); their bits are those recorded in
  // `file`, or else the first workers' (this master's own, when it has
  // any), then recorded there.
  void calibrate(std::vector<v1::Task> tasks, const fs::path& file) {
    references_ = master::read_calibration(file, tasks);
    for (std::size_t i = 0; i < references_.size(); ++i) {
      if (references_[i].has_result()) {
        spdlog::info("calibration task {}: the reference bits are those recorded in {} (worker {})",
                     i, file.string(), references_[i].worker_id());
      }
    }
    dispatcher_->calibrate(std::move(tasks), references_, workers_ > 0,
                           [this, file](std::size_t check, const v1::CalibrationReference& r) {
                             references_.at(check) = r;
                             master::write_calibration(file, references_);
                           });
  }

  // Says where the master listens and starts the local workers, their logs
  // (and CURVE keys) in `workers_dir`.
  void start(const fs::path& workers_dir) {
    const std::string& endpoint = dispatcher_->endpoint();
    spdlog::info("master listening on {}", endpoint);
    spdlog::debug("master build: {}", describe_fingerprint(build_fingerprint()));
    if (opts_.curve) {
      spdlog::info("CURVE on: {} allowed worker key{}", opts_.curve_allowed_keys.size(),
                   opts_.curve_allowed_keys.size() == 1 ? "" : "s");
    } else if (!is_loopback(endpoint)) {
      spdlog::warn(
          "--insecure: bound beyond loopback ({}) without encryption: any host that reaches it "
          "can join as a worker",
          endpoint);
    }
    if (workers_ == 0) {
      spdlog::info("waiting for workers: sinew-worker --connect {}", endpoint);
      return;
    }
    std::vector<std::string> extra;
    if (opts_.curve) {
      fs::create_directories(workers_dir);
      write_curve_keypair(workers_dir / "local", local_keys_);
      write_curve_keypair(workers_dir / "master", {master_keys_.public_key, ""});
      fs::remove(workers_dir / "master.key");  // only the public half is needed
      extra = {"--curve-key", (workers_dir / "local.key").string(), "--master-key",
               (workers_dir / "master.pub").string()};
    }
    local_ = std::make_unique<master::LocalWorkers>(worker_binary_, endpoint, workers_dir, extra);
    local_->start(workers_);
  }

  // Tells the workers it is over, stops the local ones, logs what peers did.
  void close(const std::string& reason) {
    dispatcher_->say_goodbye(reason);
    if (local_)
      local_->stop();
    const auto& st = dispatcher_->stats();
    spdlog::info(
        "dispatch: {} tasks sent, {} results, {} duplicates dropped, {} invalid, {} "
        "malformed messages, {} requeued, {} failed, {} workers joined, {} dropped, {} backup "
        "tasks, {} results verified, {} verification mismatches, {} workers calibrated, {} "
        "refused",
        st.tasks_sent, st.results_accepted, st.results_duplicate, st.results_invalid,
        st.messages_malformed, st.tasks_requeued, st.tasks_failed, st.workers_joined,
        st.workers_dropped, st.backups_sent, st.results_verified, st.verify_mismatches,
        st.workers_calibrated, st.workers_refused);
  }

 private:
  int workers_;
  master::DispatcherOptions opts_;
  CurveKeyPair master_keys_;
  CurveKeyPair local_keys_;
  std::unique_ptr<master::Dispatcher> dispatcher_;
  fs::path worker_binary_;
  std::unique_ptr<master::LocalWorkers> local_;
  std::vector<v1::CalibrationReference> references_;
  master::Dashboard* dashboard_ = nullptr;
};

std::string hms(double seconds) {
  const auto left = static_cast<long>(seconds + 0.5);
  return fmt::format("{}:{:02}:{:02}", left / 3600, left / 60 % 60, left % 60);
}

// Runs one experiment into `dir` (a new run, or resumes the one there) with
// the master, the dispatcher and local workers set up as `a` says. Returns
// the exit code: 0 done, 130 interrupted.
int execute_run(const v1::ExperimentConfig& config, const fs::path& dir, bool resuming,
                const RunArgs& a) {
  const auto dashboard = open_dashboard(a, {{}, {}, dir, dir.filename().string(), {}});
  MasterPool pool(a, config.dispatch(), config.scenario(), dir.filename().string());
  pool.show_on(dashboard.get());
  if (!resuming)
    master::prepare_run_directory(dir, config);
  setup_logging("sinew", parse_log_level(a.log_level), master::RunFiles(dir).log());
  spdlog::info("run {}: {} generations of {} ({}, {}), seed {}", dir.string(), config.generations(),
               config.has_neat() ? config.neat().population() : config.ga().population(),
               config.name(), config.has_neat() ? "NEAT" : "GA", config.seed());
  if (config.dispatch().calibrate())
    pool.calibrate({master::calibration_task(config)}, master::RunFiles(dir).calibration());
  pool.start(master::RunFiles(dir).workers());

  master::RunOptions run_opts;
  run_opts.out_dir = dir;
  run_opts.resume = resuming;
  {
    const bool network = config.has_neat();
    run_opts.observers.push_back(master::observe_generations(
        [network, quiet = a.quiet, dashboard = dashboard.get()](const master::GenerationReport& r,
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
              "gen {:>{}} ({}/{})  best {:.5g}{}  mean {:.5g}  {:.1f} evals/s  {} worker{}  "
              "{} left",
              r.generation, std::to_string(r.generations - 1).size(), r.generation + 1,
              r.generations, r.best, shape, r.mean, r.evaluations_per_second, r.workers,
              r.workers == 1 ? "" : "s", hms(r.remaining_seconds));
        }));
  }
  const master::RunSummary summary = master::run_experiment(config, pool.dispatcher(), run_opts);
  pool.close(summary.interrupted ? "run interrupted" : "run finished");
  if (dashboard)
    dashboard->finish(summary.interrupted ? "interrupted" : "finished");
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
            << "check the champion: sinew-eval --config " << master::RunFiles(dir).config().string()
            << " --champion " << master::RunFiles(dir).best().string() << "\n";
  return 0;
}

int command_run(const RunArgs& a) {
  setup_logging("sinew", parse_log_level(a.log_level));
  check_protected_mode(a);
  const bool resuming = !a.resume.empty();
  if (resuming && (!a.config.empty() || !a.sets.empty() || a.seed || !a.out.empty())) {
    throw ConfigError(
        "--resume takes the run's own config: give no CONFIG, --set, --seed or --out with it "
        "(--generations N extends a run to N generations)");
  }
  if (!resuming && a.config.empty()) {
    throw ConfigError("run: give a CONFIG file (or --resume RUN_DIR)");
  }
  v1::ExperimentConfig config =
      resuming ? master::load_run_config(a.resume) : load_experiment(a.config, overrides_of(a));
  if (resuming && a.generations)
    config = master::extend_run(a.resume, config, *a.generations);
  const fs::path dir = resuming        ? fs::path(a.resume)
                       : a.out.empty() ? fs::path("runs") / (config.name() + "-" + timestamp())
                                       : fs::path(a.out);
  return execute_run(config, dir, resuming, a);
}

struct StudyArgs {
  RunArgs run;  // workers, bind, sets, generations, log level, quiet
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

// Runs every treatment x replicate of a plan not finished yet, several at
// once on one worker pool, each in OUT/TREATMENT/seed_N; finished runs are
// skipped and unfinished ones resumed, so the same command continues an
// interrupted study. Then writes the summaries.
int run_study_runs(const std::vector<master::StudyRun>& runs, const v1::ExperimentPlan& plan,
                   const fs::path& out, const StudyArgs& a) {
  const auto dashboard = open_dashboard(a.run, {{}, {}, out, plan.name(), runs});
  MasterPool pool(a.run, study_dispatch(runs), runs.front().config.scenario(), plan.name());
  pool.show_on(dashboard.get());
  // Each open run keeps its log and CSV files open (5 descriptors), beside
  // one socket per worker: take what the hard limit allows.
  rlimit files{};
  if (::getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < files.rlim_max) {
    files.rlim_cur = files.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &files);
  }
  setup_logging("sinew", parse_log_level(a.run.log_level), master::RunFiles(out).log());
  if (runs.front().config.dispatch().calibrate()) {
    // One calibration task per scenario of the study (a treatment may
    // change the robot or the world), from its first run.
    std::vector<v1::Task> tasks;
    std::set<std::uint64_t> seen;
    for (const auto& r : runs) {
      const std::uint64_t hash =
          pool.dispatcher().add_scenario(compile_scenario(r.config.scenario()));
      if (seen.insert(hash).second)
        tasks.push_back(master::calibration_task(r.config, hash));
    }
    pool.calibrate(std::move(tasks), master::RunFiles(out).calibration());
  }
  pool.start(master::RunFiles(out).workers());
  master::StudyRunOptions options;
  options.concurrent_runs = a.concurrent_runs ? *a.concurrent_runs : plan.concurrent_runs();
  const std::size_t width = std::to_string(runs.size()).size();
  const auto name = [&runs](std::size_t i) {
    return runs[i].treatment + " seed " + std::to_string(runs[i].config.seed());
  };
  options.on_run_done = [&](std::size_t i, const master::RunSummary& s) {
    if (dashboard)
      dashboard->publish_run_done(i, false);
    spdlog::info("[{:>{}}/{}] {} done: best {:.5g} (generation {})", i + 1, width, runs.size(),
                 name(i), s.best_fitness, s.best_generation);
  };
  options.on_run_failed = [&](std::size_t i, const std::string& why) {
    if (dashboard)
      dashboard->publish_run_done(i, true);
    spdlog::error("[{:>{}}/{}] {} failed: {}", i + 1, width, runs.size(), name(i), why);
  };
  if (dashboard) {
    options.observe_run = [&dashboard](std::size_t i) {
      return master::observe_generations(
          [&dashboard, i](const master::GenerationReport& g, const master::GenerationView&) {
            dashboard->publish_run_generation(i, g);
          });
    };
  }
  if (!a.run.quiet || dashboard) {
    options.on_progress = [quiet = a.run.quiet, &dashboard](const master::StudyProgress& p) {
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
  const master::StudyOutcome outcome = master::run_study(runs, pool.dispatcher(), options);
  pool.close(outcome.interrupted ? "study interrupted" : "study finished");
  if (dashboard)
    dashboard->finish(outcome.interrupted ? "interrupted" : "finished");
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
  setup_logging("sinew", parse_log_level(a.run.log_level));
  check_protected_mode(a.run);
  master::StudyOverrides o;
  o.replicates = a.replicates;
  for (const auto& s : a.run.sets)
    o.sets.push_back(parse_override(s));
  if (a.run.generations)
    o.sets.push_back({"generations", std::to_string(*a.run.generations)});
  v1::ExperimentPlan plan;
  auto runs = master::plan_study(a.run.config, o, {}, &plan);
  const fs::path out = a.run.out.empty() ? fs::path("studies") / plan.name() : fs::path(a.run.out);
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
  std::cout << master::write_study_summary(out, runs) << "\nwrote "
            << master::StudyFiles(out).summary().string() << ", "
            << master::StudyFiles(out).curves().string() << " and "
            << master::StudyFiles(out).comparison().string() << "\n";
  return code;
}

// `sinew help [COMMAND]`: the help of the program or of one command.
int command_help(const CLI::App& app, const std::vector<std::string>& topic) {
  // app.help() would give the help of the command parsed: `help` itself.
  if (topic.empty()) {
    std::cout << app.get_formatter()->make_help(&app, "sinew", CLI::AppFormatMode::Normal);
    return 0;
  }
  for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == topic.front()) {
      std::cout << sub->help("sinew");
      return 0;
    }
  }
  std::cerr << "sinew: help: no command '" << topic.front() << "' (see sinew --help)\n";
  return kExitUsage;
}

// A secret key is not replaced by accident: `sinew keygen` over an existing
// pair needs --force.
void refuse_to_overwrite_keys(const std::string& prefix, bool force) {
  for (const char* ext : {".key", ".pub"}) {
    if (!force && fs::exists(prefix + ext)) {
      throw ConfigError(prefix + ext +
                        ": already exists; give --force to replace the key pair (workers and "
                        "masters holding the old public key will no longer be admitted)");
    }
  }
}

int command_config(const std::string& file, const std::vector<std::string>& sets) {
  std::vector<ConfigOverride> overrides;
  for (const auto& s : sets)
    overrides.push_back(parse_override(s));
  std::cout << message_to_yaml(load_experiment(file, overrides));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sinew: distributed evolution of robot controllers (master)"};
  app.require_subcommand(1);
  sinew::cli::add_version(app, "sinew");
  const auto* experiment = sinew::v1::ExperimentConfig::descriptor();
  const CLI::Validator generations_range = sinew::cli::range_of_key(experiment, "generations");
  const CLI::Validator seed_range = sinew::cli::range_of_key(experiment, "seed");
  const CLI::Validator workers_range = sinew::cli::integer_range(0, kMaxLocalWorkers);

  RunArgs run;
  auto* run_cmd = app.add_subcommand("run", "Run an experiment: the master plus local workers");
  run_cmd->add_option("config", run.config, "Experiment config (YAML)");
  run_cmd->add_option("--resume", run.resume,
                      "Continue the run in this directory from its last checkpoint");
  run_cmd
      ->add_option("-w,--workers", run.workers,
                   "Local worker processes to start (default: one per core; 0: wait for "
                   "external workers to connect)")
      ->check(workers_range);
  add_listen_options(run_cmd, run);
  add_dashboard_options(run_cmd, run);
  run_cmd->add_option("-o,--out", run.out, "Run directory (default: runs/NAME-TIMESTAMP)");
  run_cmd
      ->add_option("-g,--generations", run.generations,
                   "Override the number of generations (with --resume: extend a run to this many)")
      ->check(generations_range);
  run_cmd->add_option("--seed", run.seed, "Override the run seed")->check(seed_range);
  run_cmd->add_option("-s,--set", run.sets,
                      "Override a config key: KEY=VALUE, e.g. ga.population=50");
  run_cmd->add_option("--log-level", run.log_level, "debug, info, warn or error")
      ->capture_default_str();
  run_cmd->add_flag("-q,--quiet", run.quiet, "No progress line");

  std::string config_file;
  std::vector<std::string> config_sets;
  auto* cfg_cmd =
      app.add_subcommand("config", "Check a config and print it resolved, defaults filled in");
  cfg_cmd->add_option("config", config_file, "Experiment config (YAML)")->required();
  cfg_cmd->add_option("-s,--set", config_sets, "Override a config key: KEY=VALUE");

  StudyArgs study;
  auto* exp_cmd = app.add_subcommand(
      "experiment",
      "Run a study: every treatment of a plan file x its replicates, then summaries and "
      "Wilcoxon tests (docs/experiments.md); run it again to continue an interrupted study");
  exp_cmd->add_option("plan", study.run.config, "Plan file (YAML): treatments and replicates")
      ->required();
  exp_cmd->add_option("-r,--replicates", study.replicates, "Override the replicates per treatment")
      ->check(sinew::cli::range_of_key(sinew::v1::ExperimentPlan::descriptor(), "replicates"));
  exp_cmd
      ->add_option("-j,--concurrent-runs", study.concurrent_runs,
                   "Runs evolving at once on the worker pool (default: the plan's "
                   "concurrent_runs; 0 or unset: enough to fill the pool twice over)")
      ->check(sinew::cli::range_of_key(sinew::v1::ExperimentPlan::descriptor(), "concurrent_runs"));
  exp_cmd
      ->add_option("-g,--generations", study.run.generations,
                   "Override the generations of every run")
      ->check(generations_range);
  exp_cmd->add_option("-s,--set", study.run.sets,
                      "Override a config key of every treatment: KEY=VALUE");
  exp_cmd
      ->add_option("-w,--workers", study.run.workers,
                   "Local worker processes (default: one per core; 0: external workers)")
      ->check(workers_range);
  add_listen_options(exp_cmd, study.run);
  add_dashboard_options(exp_cmd, study.run);
  exp_cmd->add_option("-o,--out", study.run.out, "Study directory (default: studies/NAME)");
  exp_cmd->add_option("--log-level", study.run.log_level, "debug, info, warn or error")
      ->capture_default_str();
  exp_cmd->add_flag("-q,--quiet", study.run.quiet, "No progress line");
  exp_cmd->add_flag("--summary-only", study.summary_only,
                    "Run nothing; summarise the runs already in the study directory");

  std::string keygen_prefix;
  auto* keygen_cmd = app.add_subcommand(
      "keygen", "Write a CURVE key pair: PREFIX.key (secret, mode 0600) and PREFIX.pub");
  keygen_cmd->add_option("prefix", keygen_prefix, "Path prefix of the two files")->required();
  bool keygen_force = false;
  keygen_cmd->add_flag("--force", keygen_force, "Replace a key pair that is already there");

  std::string report_dir, report_out;
  auto* report_cmd = app.add_subcommand(
      "report",
      "Write one self-contained HTML page of a run or a study directory: charts, the "
      "champion's network, the statistics (docs/report.md); it opens offline");
  report_cmd->add_option("dir", report_dir, "Run directory (runs/NAME) or study directory")
      ->required();
  report_cmd->add_option("-o,--out", report_out, "HTML file to write (default: DIR/report.html)");

  std::string tails_dir, tails_out;
  double tails_top = 0.1;
  auto* tails_cmd = app.add_subcommand(
      "tails",
      "The hopper's tails, as the dissertation's section 5.3.7 analyses them: tail against leg "
      "frequency, tail mass share and moment of inertia in each run's final generation, the top "
      "fraction against the rest (docs/study-hopper.md)");
  tails_cmd
      ->add_option("dir", tails_dir,
                   "A hopper run with a driven tail, or a directory of runs of one treatment "
                   "(e.g. STUDY/evolved-tail)")
      ->required();
  tails_cmd->add_option("-o,--out", tails_out,
                        "CSV file of every individual (default: DIR/tails.csv)");
  tails_cmd->add_option("--top", tails_top,
                        "Fraction of the individuals, by fitness, that is the top (default 0.1)");

  std::string fins_dir, fins_out;
  auto* fins_cmd = app.add_subcommand(
      "fins",
      "The amphibian's fins and strokes, as the dissertation's section 4.3 analyses them: each "
      "treatment's champions, water against land fins, the paired test of the water against the "
      "land frequency, and the water frequency's regression on fin area (docs/study-amphibian.md)");
  fins_cmd
      ->add_option("dir", fins_dir,
                   "An amphibian run, or a study directory holding its treatments' runs (e.g. "
                   "studies/amphibian-reduced)")
      ->required();
  fins_cmd->add_option("-o,--out", fins_out,
                       "CSV file of every final individual (default: DIR/fins.csv)");
  double fins_amphibious = sinew::master::kDefaultAmphibiousShare;
  fins_cmd
      ->add_option("--amphibious", fins_amphibious,
                   "Share of each reference (terr and aqua) a treatment 3 champion must reach to "
                   "count as amphibious in the second paired test (default 0.5)")
      ->check(CLI::Range(0.0, 1.0));

  auto* keys_cmd = app.add_subcommand(
      "keys", "Print every config key (type, default, range, unit, meaning) as Markdown");

  std::vector<std::string> help_topic;
  auto* help_cmd = app.add_subcommand("help", "Print this help, or a command's: sinew help run");
  help_cmd->add_option("command", help_topic, "The command to explain");

  try {
    app.parse(argc, argv);
    if (*help_cmd)
      return command_help(app, help_topic);
  } catch (const CLI::ParseError& e) {
    return sinew::cli::parse_error_exit(app, e, "sinew");
  }
  try {
    if (*run_cmd) {
      return command_run(run);
    }
    if (*exp_cmd) {
      return command_experiment(study);
    }
    if (*cfg_cmd) {
      return command_config(config_file, config_sets);
    }
    if (*keygen_cmd) {
      refuse_to_overwrite_keys(keygen_prefix, keygen_force);
      sinew::write_curve_keypair(keygen_prefix, sinew::generate_curve_keypair());
      std::cout << "wrote " << keygen_prefix << ".key (secret) and " << keygen_prefix
                << ".pub (public)\n";
      return 0;
    }
    if (*report_cmd) {
      const auto r = sinew::master::write_report(report_dir, report_out);
      std::cout << "wrote " << r.file.string() << " (" << r.kind << " report, " << r.charts
                << " charts)\n";
      return 0;
    }
    if (*tails_cmd) {
      const auto rows = sinew::master::analyse_tails(tails_dir, tails_top);
      const fs::path csv =
          tails_out.empty() ? fs::path(tails_dir) / "tails.csv" : fs::path(tails_out);
      sinew::master::write_tail_csv(csv, rows);
      std::cout << sinew::master::tail_summary(rows) << "\nwrote " << csv.string() << " ("
                << rows.size() << " individuals)\n";
      return 0;
    }
    if (*fins_cmd) {
      const auto rows = sinew::master::analyse_fins(fins_dir);
      const fs::path csv = fins_out.empty() ? fs::path(fins_dir) / "fins.csv" : fs::path(fins_out);
      sinew::master::write_fin_csv(csv, rows);
      std::cout << sinew::master::fin_summary(rows, fins_amphibious) << "\nwrote " << csv.string()
                << " (" << rows.size() << " individuals)\n";
      return 0;
    }
    if (*keys_cmd) {
      std::cout << sinew::config_reference_markdown();
      return 0;
    }
  } catch (const sinew::ConfigError& e) {
    std::cerr << "sinew: " << e.what() << "\n";
    return sinew::kExitUsage;
  } catch (const sinew::Error& e) {
    std::cerr << "sinew: " << e.what() << "\n";
    return sinew::kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "sinew: internal error: " << e.what() << "\n";
    return sinew::kExitFailure;
  }
  return 0;
}
