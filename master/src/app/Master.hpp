#pragma once

// What `sinew run` and `sinew experiment` share: the options a master is
// given, and the master they set up (its dashboard, its worker pool, its
// log and its calibration), so the two commands differ only in what they
// run on it.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sinew/master/dashboard/Dashboard.hpp"
#include "sinew/master/dispatch/WorkerPool.hpp"
#include "sinew/v1/config.pb.h"

namespace sinew::app {

struct MasterArgs {
  int workers = -1;  // local worker processes; -1: one per core
  master::ListenOptions listen;
  std::string dashboard;
  std::string dashboard_token;
  std::string log_level = "info";
  bool quiet = false;
};

// -w, --bind, CURVE and --insecure, --dashboard and its token, --log-level, -q.
void add_master_options(CLI::App* cmd, MasterArgs& a, const std::string& workers_help);

// h:mm:ss, for progress lines.
std::string hms(double seconds);

class Master {
 public:
  // Binds the dashboard (if asked) and the worker pool, before anything is
  // written: a port in use or a bad address leaves nothing behind. Signals
  // (SIGINT, SIGTERM) stop the pool from now on. Throws ConfigError for a
  // bad option, Error for an address that cannot be bound.
  Master(const MasterArgs& a, const v1::DispatchConfig& dispatch,
         const v1::ScenarioConfig& scenario, const std::string& name,
         master::DashboardOptions dashboard);
  ~Master();
  Master(const Master&) = delete;
  Master& operator=(const Master&) = delete;

  // Logs into `log` (and the console) from now on.
  void log_to(const std::filesystem::path& log);
  // If `calibration` is not empty, every worker that joins first evaluates
  // its tasks against the bits recorded in `calibration_file` (or records
  // them there); starts the local workers, their logs in `workers_dir`.
  void start(std::vector<v1::Task> calibration, const std::filesystem::path& calibration_file,
             const std::filesystem::path& workers_dir);
  // Tells the workers it is over ("run finished"), and the dashboard
  // ("finished", "interrupted").
  void close(const std::string& reason, const std::string& state);

  master::WorkerPool& pool() { return *pool_; }
  master::Dashboard* dashboard() { return dashboard_.get(); }
  const MasterArgs& args() const { return args_; }

 private:
  MasterArgs args_;
  std::unique_ptr<master::Dashboard> dashboard_;
  std::unique_ptr<master::WorkerPool> pool_;
  std::vector<v1::CalibrationReference> references_;
};

}  // namespace sinew::app
