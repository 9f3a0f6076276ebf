// sinew-worker: evaluates genomes for a master. Stateless: everything an
// evaluation needs arrives with the task.

#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <optional>
#include <thread>
#include <vector>

#include "sinew/common/Cli.hpp"
#include "sinew/common/Curve.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Fingerprint.hpp"
#include "sinew/common/Log.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/worker/WorkerLoop.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

int run_one(const sinew::worker::WorkerOptions& opts) {
  try {
    return sinew::worker::run_worker(opts);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return sinew::kExitFailure;
  }
}

// --processes N: N evaluation processes under one supervisor, so a machine
// needs one command. A child that crashes (a genome that kills it, an OOM
// kill) or ends itself on a hung evaluation (status 3) is started again, and
// tells the master in its hello how the one it replaces ended: evidence
// against the task that one was evaluating. One that the master rejected for
// good is not started again.
// SIGINT/SIGTERM reach the children, which finish their evaluation and stop.
int supervise(sinew::worker::WorkerOptions opts, int processes) {
  std::vector<pid_t> pids(static_cast<std::size_t>(processes), 0);
  const std::string base_id = opts.id;
  auto start = [&](std::size_t k, std::optional<sinew::worker::WorkerOptions::Predecessor> before) {
    opts.id = base_id + "/" + std::to_string(k);
    opts.predecessor = std::move(before);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      std::_Exit(run_one(opts));
    }
    if (pid < 0) {
      spdlog::error("cannot start an evaluation process: {}", std::strerror(errno));
    }
    pids[k] = pid > 0 ? pid : 0;
  };
  for (std::size_t k = 0; k < pids.size(); ++k) {
    start(k, std::nullopt);
  }
  spdlog::info("supervising {} evaluation process{}", processes, processes == 1 ? "" : "es");
  int rejected = 0;
  while (true) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno != EINTR) {
        break;  // no children left
      }
      if (g_stop.load()) {
        for (pid_t p : pids) {
          if (p > 0) {
            ::kill(p, SIGTERM);
          }
        }
      }
      continue;
    }
    const auto it = std::find(pids.begin(), pids.end(), pid);
    if (it == pids.end()) {
      continue;
    }
    const auto k = static_cast<std::size_t>(it - pids.begin());
    *it = 0;
    if (g_stop.load()) {
      continue;
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 1) {
      ++rejected;  // rejected by the master: its reason is in the log
      continue;
    }
    const std::string ended =
        std::string(WIFSIGNALED(status) ? "killed by signal " : "exited with status ") +
        std::to_string(WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status));
    spdlog::warn("evaluation process {} {}; starting it again", k, ended);
    // Pace restarts so a genome that kills every process cannot spin the CPU.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (!g_stop.load()) {
      start(k, sinew::worker::WorkerOptions::Predecessor{static_cast<std::uint32_t>(pid), ended});
    }
  }
  return rejected == processes ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sinew-worker: evaluates robot genomes for a sinew master"};
  sinew::cli::add_version(app, "sinew-worker");
  sinew::worker::WorkerOptions opts;
  std::string log_file;
  std::string log_level = "info";
  int heartbeat_ms = 1000;
  bool exit_with_parent = false;
  int processes = 1;
  std::string curve_key_file;
  std::string master_key_file;
  app.add_option("-c,--connect", opts.endpoint, "The master's endpoint, e.g. tcp://10.0.0.5:5555")
      ->required()
      ->check(CLI::Validator(
          [](std::string& endpoint) { return sinew::endpoint_problem(endpoint, false); },
          "ENDPOINT"));
  app.add_option("--id", opts.id, "Name shown in the master's log (default: HOST:PID)");
  app.add_option("--log-file", log_file, "Also log to this file");
  app.add_option("--log-level", log_level, "debug, info, warn or error")->capture_default_str();
  app.add_option("--heartbeat-ms", heartbeat_ms,
                 "Heartbeat interval until the master's welcome sets it")
      ->capture_default_str()
      ->check(sinew::cli::integer_range(10, 600000));
  app.add_option("--protocol-version", opts.protocol_version,
                 "Claim another protocol version (for testing the master's checks)")
      ->group("");
  app.add_option("--protocol-header", opts.protocol_header,
                 "Send another protocol header (for testing the master's checks)")
      ->group("");
  app.add_flag("--test-flip-fitness-bit", opts.test_flip_fitness_bit,
               "TEST ONLY: flip the lowest mantissa bit of every fitness, as a worker of another "
               "build might (the master's calibration refuses it)")
      ->group("");
  app.add_option("--test-lie-every", opts.test_lie_every,
                 "TEST ONLY: multiply the fitness of every Nth evaluation by 1.3, as a plausible "
                 "liar would (the master's verification catches it)")
      ->group("")
      ->check(sinew::cli::integer_range(1, 1000000));
  app.add_option("--test-lie-after", opts.test_lie_after,
                 "TEST ONLY: with --test-lie-every, tell the truth for this many evaluations first")
      ->group("")
      ->check(sinew::cli::integer_range(0, 100000000));
  app.add_option("--test-fingerprint", opts.test_fingerprint,
                 "TEST ONLY: claim FIELD=VALUE in this worker's build fingerprint (e.g. "
                 "compiler=gcc-1.0)")
      ->group("")
      ->check(CLI::Validator(
          [](std::string& entry) {
            sinew::v1::BuildFingerprint f;
            return sinew::set_fingerprint_field(f, entry)
                       ? std::string()
                       : "--test-fingerprint " + entry +
                             ": not FIELD=VALUE of a build fingerprint field";
          },
          "FIELD=VALUE"));
  app.add_option("-p,--processes", processes,
                 "Evaluation processes to run under a supervisor that starts again any that "
                 "crash or hang (e.g. one per core; 1 for a supervised single process). Without "
                 "it, this process evaluates and a crash ends it")
      ->capture_default_str()
      ->check(sinew::cli::integer_range(1, 4096));
  auto* curve_opt =
      app.add_option("--curve-key", curve_key_file,
                     "This worker's CURVE key pair (from `sinew keygen`): encrypt and "
                     "authenticate to the master");
  app.add_option("--master-key", master_key_file, "The master's CURVE public key file (.pub)")
      ->needs(curve_opt);
  curve_opt->needs("--master-key");
  app.add_flag("--exit-with-parent", exit_with_parent,
               "Stop when the process that started this one dies (used by `sinew run`)")
      ->group("");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return sinew::cli::parse_error_exit(app, e, "sinew-worker");
  }
  try {
    sinew::setup_logging("worker", sinew::parse_log_level(log_level), log_file);
  } catch (const std::exception& e) {
    std::cerr << "sinew-worker: " << e.what() << "\n";
    return sinew::kExitUsage;
  }
  if (opts.id.empty()) {
    opts.id = sinew::host_name() + ":" + std::to_string(::getpid());
  }
  opts.heartbeat_interval = std::chrono::milliseconds(heartbeat_ms);
  if (!curve_key_file.empty()) {
    try {
      const auto pair = sinew::read_curve_secret(curve_key_file);
      opts.curve_public_key = pair.public_key;
      opts.curve_secret_key = pair.secret_key;
      opts.curve_server_key = sinew::read_curve_public(master_key_file);
    } catch (const std::exception& e) {
      std::cerr << "sinew-worker: " << e.what() << "\n";
      return sinew::kExitUsage;
    }
  }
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
  // --processes, even 1, means a supervisor that starts crashed processes
  // again; without it this process evaluates, and a crash ends it.
  return app.count("--processes") > 0 ? supervise(opts, processes) : run_one(opts);
}
