// sinew-worker: evaluates genomes for a master. Stateless: everything an
// evaluation needs arrives with the task.

#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <iostream>

#include "sinew/common/Error.hpp"
#include "sinew/common/Log.hpp"
#include "sinew/worker/WorkerLoop.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sinew-worker: evaluates robot genomes for a sinew master"};
  app.set_version_flag("--version", "sinew-worker 0.1.0");
  sinew::worker::WorkerOptions opts;
  std::string log_file;
  std::string log_level = "info";
  int heartbeat_ms = 1000;
  bool exit_with_parent = false;
  app.add_option("-c,--connect", opts.endpoint, "The master's endpoint, e.g. tcp://10.0.0.5:5555")
      ->required();
  app.add_option("--id", opts.id, "Name shown in the master's log (default: HOST:PID)");
  app.add_option("--log-file", log_file, "Also log to this file");
  app.add_option("--log-level", log_level, "debug, info, warn or error")->capture_default_str();
  app.add_option("--heartbeat-ms", heartbeat_ms,
                 "Heartbeat interval until the master's welcome sets it")
      ->capture_default_str()
      ->check(CLI::Range(10, 600000));
  app.add_option("--protocol-version", opts.protocol_version,
                 "Claim another protocol version (for testing the master's checks)")
      ->group("");
  app.add_option("--protocol-header", opts.protocol_header,
                 "Send another protocol header (for testing the master's checks)")
      ->group("");
  app.add_flag("--exit-with-parent", exit_with_parent,
               "Stop when the process that started this one dies (used by `sinew run`)")
      ->group("");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : sinew::kExitUsage;
  }
  try {
    sinew::setup_logging("worker", sinew::parse_log_level(log_level), log_file);
  } catch (const std::exception& e) {
    std::cerr << "sinew-worker: " << e.what() << "\n";
    return sinew::kExitUsage;
  }
  if (opts.id.empty()) {
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    opts.id = std::string(host) + ":" + std::to_string(::getpid());
  }
  opts.heartbeat_interval = std::chrono::milliseconds(heartbeat_ms);
  opts.stop = &g_stop;

  if (exit_with_parent) {
    // A master killed with SIGKILL cannot stop its local workers; the kernel
    // tells them instead.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() == 1)
      return 0;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  try {
    return sinew::worker::run_worker(opts);
  } catch (const std::exception& e) {
    std::cerr << "sinew-worker: " << e.what() << "\n";
    return sinew::kExitFailure;
  }
}
