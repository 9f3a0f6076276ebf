#include "app/Master.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <iostream>

#include "sinew/common/Cli.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Log.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/master/run/Calibration.hpp"

namespace sinew::app {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxLocalWorkers = 4096;

std::atomic<bool> g_stop{false};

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

// The dashboard asked for, bound, or nothing. Prints its address once,
// with a generated token.
std::unique_ptr<master::Dashboard> open_dashboard(const MasterArgs& a, master::DashboardOptions o) {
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

}  // namespace

void add_master_options(CLI::App* cmd, MasterArgs& a, const std::string& workers_help) {
  cmd->add_option("-w,--workers", a.workers, workers_help)
      ->check(cli::integer_range(0, kMaxLocalWorkers));
  const CLI::Validator bind_endpoint(
      [](std::string& endpoint) { return endpoint_problem(endpoint, true); }, "ENDPOINT");
  cmd->add_option("-b,--bind", a.listen.bind,
                  "ZeroMQ endpoint to listen on; '*' as port picks a free one. Beyond loopback "
                  "it needs --curve-key and --allow-workers, or --insecure")
      ->capture_default_str()
      ->check(bind_endpoint);
  auto* curve_opt = cmd->add_option(
      "--curve-key", a.listen.curve_key,
      "The master's CURVE key pair (from `sinew keygen`): encrypt, and admit only allowed workers");
  cmd->add_option("--allow-workers", a.listen.allow_workers,
                  "File of allowed worker public keys, one per line")
      ->needs(curve_opt);
  curve_opt->needs("--allow-workers");
  cmd->add_flag("--insecure", a.listen.insecure,
                "Bind beyond loopback without CURVE: any host that reaches the port may join as "
                "a worker (a trusted network only)")
      ->excludes(curve_opt);
  auto* dash = cmd->add_option("--dashboard", a.dashboard,
                               "Serve a live view of the run over HTTP at HOST:PORT (PORT alone: "
                               "127.0.0.1:PORT): the report's charts, the workers, the dispatch "
                               "counters. Beyond loopback it needs --dashboard-token");
  cmd->add_option("--dashboard-token", a.dashboard_token,
                  "Every dashboard request must carry this token (?token=TOKEN); 'generate' makes "
                  "one and prints it once. Required beyond loopback")
      ->needs(dash);
}

std::string hms(double seconds) {
  const auto left = static_cast<long>(seconds + 0.5);
  return fmt::format("{}:{:02}:{:02}", left / 3600, left / 60 % 60, left % 60);
}

Master::Master(const MasterArgs& a, const v1::DispatchConfig& dispatch,
               const v1::ScenarioConfig& scenario, const std::string& name,
               master::DashboardOptions dashboard)
    : args_(a), dashboard_(open_dashboard(a, std::move(dashboard))) {
  install_signal_handlers();
  master::WorkerPoolOptions o;
  o.listen = a.listen;
  o.local_workers = a.workers;
  o.dispatch = dispatch;
  o.run_id = name;
  o.stop = &g_stop;
  if (dashboard_) {
    o.on_snapshot = [d = dashboard_.get()](const master::PoolSnapshot& snapshot) {
      d->publish_pool(snapshot);
    };
  }
  pool_ = std::make_unique<master::WorkerPool>(std::move(o), scenario);
}

Master::~Master() = default;

void Master::log_to(const fs::path& log) {
  setup_logging("sinew", parse_log_level(args_.log_level), log);
}

void Master::start(std::vector<v1::Task> calibration, const fs::path& calibration_file,
                   const fs::path& workers_dir) {
  if (!calibration.empty()) {
    references_ = master::read_calibration(calibration_file, calibration);
    for (std::size_t i = 0; i < references_.size(); ++i) {
      if (references_[i].has_result()) {
        spdlog::info("calibration task {}: the reference bits are those recorded in {} (worker {})",
                     i, calibration_file.string(), references_[i].worker_id());
      }
    }
    pool_->calibrate(
        std::move(calibration), references_,
        [this, calibration_file](std::size_t check, const v1::CalibrationReference& r) {
          references_.at(check) = r;
          master::write_calibration(calibration_file, references_);
        });
  }
  pool_->start(workers_dir);
}

void Master::close(const std::string& reason, const std::string& state) {
  pool_->close(reason);
  if (dashboard_)
    dashboard_->finish(state);
}

}  // namespace sinew::app
