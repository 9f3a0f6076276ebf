#pragma once

// The live dashboard of a running master (docs/dashboard.md): `sinew run
// --dashboard HOST:PORT` and `sinew experiment --dashboard ...` serve the
// report's page of the run or study, redrawn as generations arrive, with
// the workers table and the dispatch counters, over HTTP on a thread of
// its own. The run and its pool only publish snapshots, plain values (a
// copy under a mutex, once per generation; the pool's at most four times a
// second); the server never holds them up, and nothing a client sends
// reaches the run.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sinew/master/pool/PoolSnapshot.hpp"
#include "sinew/master/run/RunOptions.hpp"
#include "sinew/master/study/Study.hpp"
#include "sinew/master/study/StudyRunner.hpp"

namespace sinew::master {

// Where the dashboard listens: "PORT" (on 127.0.0.1), "HOST:PORT" or
// "[IPv6]:PORT"; HOST an IP address, "localhost" or "*" (every interface).
struct DashboardAddress {
  std::string host;  // as bound: "127.0.0.1", "0.0.0.0", "::1", ...
  int port = 0;      // 0: a free port, chosen when bound
  bool loopback = true;
};
// Throws ConfigError naming --dashboard and the text if it is not one.
DashboardAddress parse_dashboard_address(const std::string& text);

// A random token of 32 hex digits, for --dashboard-token generate.
std::string generate_dashboard_token();

struct DashboardOptions {
  DashboardAddress address;
  // Required of every request (?token=T or "Authorization: Bearer T") if
  // not empty; else only requests naming a loopback host are served (no
  // other site's page can read the dashboard through a name it controls).
  std::string token;
  std::filesystem::path dir;  // the run or study directory
  std::string name;           // of the run or study, for the page
  // A study: its runs (the dashboard shows the study view of those that
  // have finished, and a table of every run); empty for a run.
  std::vector<StudyRun> runs;
};

class Dashboard {
 public:
  // Binds at once, so a port in use fails before the run starts: throws
  // ConfigError naming --dashboard and the address. Then serves on a
  // thread of its own until destroyed.
  explicit Dashboard(DashboardOptions options);
  ~Dashboard();
  Dashboard(const Dashboard&) = delete;
  Dashboard& operator=(const Dashboard&) = delete;

  // http://HOST:PORT/ as bound (the port chosen if 0 was asked).
  std::string url() const;
  int port() const;

  // What the run publishes (any thread; each call copies and returns).
  void publish_generation(const GenerationReport& report);                       // a run's
  void publish_run_generation(std::size_t run, const GenerationReport& report);  // a study run's
  void publish_run_done(std::size_t run, bool failed);
  void publish_progress(const StudyProgress& progress);
  // The pool's workers and counters; at most every 250 ms, else returns at once.
  void publish_pool(const PoolSnapshot& pool);
  // The run is over: "finished", "interrupted" or "failed".
  void finish(const std::string& state);

  struct State;  // shared with the server thread (Dashboard.cpp)

 private:
  std::shared_ptr<State> state_;
  std::chrono::steady_clock::time_point last_dispatch_{};
};

}  // namespace sinew::master
