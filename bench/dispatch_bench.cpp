// sinew-dispatch-bench: what one master can feed (docs/scaling.md).
//
// The master here is the real Dispatcher, in this process. The workers are
// fake: a child process (forked before this process makes any ZeroMQ
// context) holds many DEALER sockets that speak the real protocol and answer
// every task at once (fake_workers.hpp). So the master's cost per result is
// measured apart from the workers': its thread's CPU clock, this process's
// CPU time (the master thread and its ZeroMQ I/O thread) and its resident
// memory per connected worker.

#include <fmt/core.h>
#include <httplib.h>
#include <malloc.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "bench_support.hpp"
#include "fake_workers.hpp"
#include "sinew/common/Cli.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/Seeds.hpp"
#include "sinew/master/dashboard/Dashboard.hpp"
#include "sinew/master/dispatch/Dispatcher.hpp"

namespace sinew::bench {
namespace {

using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) {
  g_stop.store(true);
}

struct Options {
  std::vector<int> connections = {10, 100, 1000};
  double seconds = 3.0;  // timed per run, after one warm-up batch
  int repeats = 3;
  int batch = 10000;  // tasks per evaluate() (a generation)
  std::string config = SINEW_CONFIGS_DIR "/quickstart.yaml";
  int links = 1000;  // of network genomes
  int hidden = 100;
  int threads = 1;  // of the fake workers
  std::uint32_t slots = 1;
  int prefetch = 1;
  bool wire_sizes = false;
  bool short_mode = false;
  // The live dashboard (docs/dashboard.md): -1 none; else served, with this
  // many HTTP clients each polling it ten times a second.
  int dashboard_clients = -1;
};

// What one run measured.
struct Measurement {
  int connections = 0;
  std::uint64_t results = 0;
  double wall_s = 0;
  double thread_cpu_s = 0;   // the thread calling evaluate()
  double process_cpu_s = 0;  // this process: that thread and ZeroMQ's I/O thread
  double rss_idle = 0;       // bytes, dispatcher bound, nobody connected
  double rss_joined = 0;     // every fake worker welcomed
  double rss_after = 0;      // after the timed batches
  double per_result_us(double cpu_s) const { return cpu_s * 1e6 / static_cast<double>(results); }
};

// --- workloads ------------------------------------------------------------

struct Workload {
  std::string name;
  v1::ScenarioConfig scenario;
  std::vector<v1::Task> tasks;
};

// Tasks as the run loop makes them (master/src/run/Run.cpp): id, genome, seed.
v1::Task make_task(std::uint32_t generation, std::uint32_t individual, const v1::Genome& genome) {
  v1::Task t;
  t.mutable_id()->set_generation(generation);
  t.mutable_id()->set_individual(individual);
  t.mutable_id()->set_trial(0);
  *t.mutable_genome() = genome;
  t.mutable_genome()->set_id((static_cast<std::uint64_t>(generation) << 32) | individual);
  t.set_seed(evaluation_seed(1, generation, individual, 0));
  return t;
}

// The tasks of a config: GA genomes as the first generation draws them, or
// for a network controller NEAT genomes of `links` links and `hidden`
// hidden neurons (bench::random_network_genome). Building a large network
// genome takes a while, so those tasks share 16 of them.
Workload workload(const std::string& config, int links, int hidden, int tasks) {
  Workload w{"", scenario_from_file(config), {}};
  const bool network = w.scenario.controller().has_network();
  std::vector<v1::Genome> genomes;
  for (std::uint64_t s = 1; network && s <= 16; ++s)
    genomes.push_back(random_network_genome(w.scenario, hidden, links, 3.0, s));
  for (int i = 0; i < tasks; ++i) {
    const auto n = static_cast<std::uint32_t>(i);
    w.tasks.push_back(
        make_task(0, n, network ? genomes[n % 16] : random_genome(w.scenario, n + 1)));
  }
  const v1::Genome& g = w.tasks[0].genome();
  const std::string dir = SINEW_CONFIGS_DIR;
  const std::string shown =
      config.starts_with(dir) ? "configs" + config.substr(dir.size()) : config;
  w.name = network ? fmt::format("{} (NEAT genomes of {} links, {} neurons, {} genes)", shown,
                                 g.neat().links_size(), g.neat().neurons_size(), g.genes_size())
                   : fmt::format("{} (GA genomes of {} genes)", shown, g.genes_size());
  return w;
}

// --- wire size --------------------------------------------------------------

double thread_cpu_seconds() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

// Bytes on a TCP connection for one message: ZMTP 3 frames its two frames
// with a flags byte and a 1-byte size (up to 255 bytes) or an 8-byte one.
std::size_t zmtp_bytes(std::size_t body) {
  const auto frame = [](std::size_t n) { return n + (n <= 255 ? 2 : 9); };
  return frame(kProtocolHeader.size()) + frame(body);
}

// A task as the dispatcher sends it (its give(): attempt and scenario hash
// set; the whole scenario the first time a worker sees it).
std::size_t task_bytes(const Workload& w, bool with_scenario) {
  v1::Envelope env;
  *env.mutable_task() = w.tasks[std::min<std::size_t>(57, w.tasks.size() - 1)];
  env.mutable_task()->mutable_id()->set_generation(1234);
  env.mutable_task()->mutable_id()->set_attempt(0);
  env.mutable_task()->set_scenario_hash(scenario_hash(w.scenario));
  if (with_scenario)
    *env.mutable_task()->mutable_scenario() = w.scenario;
  return env.ByteSizeLong();
}

// The robots of docs/scaling.md, with the genome sizes their runs reach.
struct WireCase {
  const char* config;  // under configs/
  int links;
  int hidden;
};
constexpr WireCase kWireCases[] = {
    {"quickstart.yaml", 0, 0},
    {"chapter5/hopper_evolved_tail.yaml", 0, 0},
    {"chapter3/trial1_front.yaml", 60, 10},
    {"chapter7/hexapod_sc.yaml", 1000, 100},
    {"chapter8/worm_sc.yaml", 1000, 100},
};

// CPU microseconds a master spends per task to put it on the wire as the
// dispatcher does (copy the Task into an Envelope, set its attempt and
// scenario hash, serialise, free), and to copy the same bytes already
// serialised: what keeping each task serialised would leave.
struct SendCost {
  double copy_us = 0;
  double bytes_us = 0;
  std::size_t checksum = 0;  // of bytes read from the copies, so that they are made
};

SendCost send_cost(const Workload& w) {
  const std::uint64_t hash = scenario_hash(w.scenario);
  const int rounds = w.tasks[0].ByteSizeLong() > 10000 ? 200 : 2000;
  std::string body;
  double t0 = thread_cpu_seconds();
  for (int i = 0; i < rounds; ++i) {
    v1::Envelope env;
    *env.mutable_task() = w.tasks[static_cast<std::size_t>(i) % w.tasks.size()];
    env.mutable_task()->mutable_id()->set_attempt(0);
    env.mutable_task()->set_scenario_hash(hash);
    env.SerializeToString(&body);
  }
  SendCost c;
  c.copy_us = (thread_cpu_seconds() - t0) * 1e6 / rounds;
  const std::string ready = body;
  t0 = thread_cpu_seconds();
  for (int i = 0; i < rounds; ++i) {
    const std::string copy = ready;  // a frame of the message ZeroMQ sends
    c.checksum += static_cast<unsigned char>(copy[static_cast<std::size_t>(i) % copy.size()]);
  }
  c.bytes_us = (thread_cpu_seconds() - t0) * 1e6 / rounds;
  return c;
}

void print_wire_sizes() {
  v1::TaskId id;
  id.set_generation(1234);
  id.set_individual(57);
  v1::Envelope result;
  *result.mutable_result() = null_result(id);
  v1::Envelope beat;
  beat.mutable_heartbeat();
  const std::size_t result_wire = zmtp_bytes(result.ByteSizeLong());
  fmt::print(
      "Bytes on the wire per message (header frame '{}' + serialised Envelope, ZMTP "
      "framing; TCP/IP headers not counted):\n",
      kProtocolHeader);
  fmt::print("  result (6 metrics): {} B; heartbeat: {} B\n", result_wire,
             zmtp_bytes(beat.ByteSizeLong()));
  for (const WireCase& c : kWireCases) {
    const Workload w =
        workload(std::string(SINEW_CONFIGS_DIR "/") + c.config, c.links, c.hidden, 64);
    const std::size_t task = zmtp_bytes(task_bytes(w, false));
    const SendCost cost = send_cost(w);
    fmt::print(
        "  {}\n    task {} B, first task to a worker (with the scenario) {} B; per 1,000 "
        "tasks/s: {:.2f} MB/s out, {:.2f} MB/s in\n    master CPU per task sent: {:.2f} us "
        "to copy and serialise it, {:.2f} us to copy it serialised\n",
        w.name, task, zmtp_bytes(task_bytes(w, true)), static_cast<double>(task) / 1e3,
        static_cast<double>(result_wire) / 1e3, cost.copy_us, cost.bytes_us);
  }
}

// --- measurement --------------------------------------------------------------

double process_cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  const auto s = [](const timeval& v) {
    return static_cast<double>(v.tv_sec) + static_cast<double>(v.tv_usec) * 1e-6;
  };
  return s(u.ru_utime) + s(u.ru_stime);
}

double resident_bytes() {
  long pages = 0, resident = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2)
      resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

// Each connection costs a socket in both processes, and ZeroMQ a few more
// descriptors: raise the soft limit towards the hard one if needed.
void ensure_descriptors(int connections) {
  const rlim_t needed = static_cast<rlim_t>(connections) * 3 + 256;
  rlimit lim{};
  ::getrlimit(RLIMIT_NOFILE, &lim);
  if (lim.rlim_cur >= needed)
    return;
  if (lim.rlim_max != RLIM_INFINITY && lim.rlim_max < needed) {
    throw Error(
        fmt::format("--connections {} needs about {} file descriptors; the hard limit "
                    "(ulimit -Hn) is {}",
                    connections, needed, lim.rlim_max));
  }
  lim.rlim_cur = needed;
  if (::setrlimit(RLIMIT_NOFILE, &lim) != 0)
    throw Error(std::string("cannot raise the descriptor limit: ") + std::strerror(errno));
}

// The fake workers' process. Forked before this process makes any ZeroMQ
// context; it waits for the endpoint on a pipe (end of file: nothing to do).
pid_t start_fake_workers(const Options& o, int connections, int& endpoint_pipe) {
  int fds[2];
  if (::pipe(fds) != 0)
    throw Error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0)
    throw Error(std::string("fork: ") + std::strerror(errno));
  if (pid > 0) {
    ::close(fds[0]);
    endpoint_pipe = fds[1];
    return pid;
  }
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
  ::close(fds[1]);
  std::string endpoint;
  char c = 0;
  while (::read(fds[0], &c, 1) == 1 && c != '\n')
    endpoint += c;
  if (endpoint.empty())
    ::_exit(0);
  FakeWorkerOptions f;
  f.endpoint = endpoint;
  f.connections = connections;
  f.threads = o.threads;
  f.slots = o.slots;
  try {
    const FakeWorkerCounts n = run_fake_workers(f);
    const bool ok = n.rejects == 0 && n.malformed == 0 && !n.timed_out &&
                    n.welcomes == static_cast<std::uint64_t>(connections) &&
                    n.goodbyes == static_cast<std::uint64_t>(connections);
    if (!ok) {
      std::fprintf(
          stderr,
          "sinew-dispatch-bench: fake workers: %llu welcomes, %llu goodbyes, %llu "
          "rejects, %llu malformed messages%s (expected %d welcomes and goodbyes)\n",
          static_cast<unsigned long long>(n.welcomes), static_cast<unsigned long long>(n.goodbyes),
          static_cast<unsigned long long>(n.rejects), static_cast<unsigned long long>(n.malformed),
          n.timed_out ? ", timed out" : "", connections);
    }
    ::_exit(ok ? 0 : 1);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sinew-dispatch-bench: fake workers: %s\n", e.what());
    ::_exit(1);
  }
}

// Waits up to 30 s for the fake workers to end; kills them after that.
// `master`, if given, serves meanwhile: it is alive until they have read its
// goodbyes (its socket drops unsent messages when it closes).
void end_fake_workers(pid_t pid, bool expect_clean, master::Dispatcher* master = nullptr) {
  int status = 0;
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (!expect_clean || Clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      if (expect_clean)
        throw Error("the fake workers did not end within 30 s of the master's goodbye");
      return;
    }
    if (master != nullptr)
      master->serve_for(std::chrono::milliseconds(5));
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (expect_clean && !(WIFEXITED(status) && WEXITSTATUS(status) == 0))
    throw Error("the fake workers' process failed (its message is above)");
}

void wait_for_workers(master::Dispatcher& d, int connections) {
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (d.workers() < connections) {
    if (Clock::now() > deadline) {
      throw Error(
          fmt::format("only {} of {} fake workers joined within 60 s", d.workers(), connections));
    }
    d.serve_for(std::chrono::milliseconds(10));
  }
}

// Every result is there, in task order, for its own task, as sent.
void check_results(const std::vector<v1::Task>& tasks, const std::vector<v1::Result>& results) {
  if (results.size() != tasks.size())
    throw Error(fmt::format("{} results for {} tasks", results.size(), tasks.size()));
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const auto& a = tasks[i].id();
    const auto& r = results[i];
    if (r.id().generation() != a.generation() || r.id().individual() != a.individual() ||
        r.outcome() != v1::OUTCOME_OK || r.fitness() != null_fitness(a)) {
      throw Error(
          fmt::format("task {} of generation {}: got the result of individual {} of "
                      "generation {}, outcome {}, fitness {}",
                      a.individual(), a.generation(), r.id().individual(), r.id().generation(),
                      static_cast<int>(r.outcome()), r.fitness()));
    }
  }
}

void check_stats(const master::DispatcherStats& s, int connections) {
  if (s.results_invalid != 0 || s.messages_malformed != 0 || s.workers_dropped != 0 ||
      s.tasks_failed != 0 || s.workers_expired != 0 || s.deadlines_missed != 0 ||
      s.tasks_requeued != 0 || s.workers_joined != static_cast<std::uint64_t>(connections)) {
    throw Error(fmt::format(
        "the master counted {} invalid results, {} malformed messages, {} dropped and {} "
        "expired workers, {} failed, {} requeued and {} overdue tasks, {} of {} joined",
        s.results_invalid, s.messages_malformed, s.workers_dropped, s.workers_expired,
        s.tasks_failed, s.tasks_requeued, s.deadlines_missed, s.workers_joined, connections));
  }
}

// Threads that poll a dashboard as its page does, ten times as often: its
// state and workers every 100 ms, its page every second.
class DashboardClients {
 public:
  DashboardClients(const master::Dashboard* dashboard, int n) {
    for (int i = 0; dashboard != nullptr && i < n; ++i) {
      threads_.emplace_back([this, port = dashboard->port()] {
        httplib::Client client("127.0.0.1", port);
        for (int k = 0; !done_; ++k) {
          if (!client.Get("/api/run") || !client.Get("/api/workers") ||
              (k % 10 == 0 && !client.Get("/api/page")))
            failed_ = true;
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      });
    }
  }
  ~DashboardClients() { join(); }
  void stop() {
    join();
    if (failed_)
      throw Error("a dashboard client's request failed");
  }

 private:
  void join() {
    done_ = true;
    for (auto& t : threads_)
      if (t.joinable())
        t.join();
  }

  std::atomic<bool> done_{false};
  std::atomic<bool> failed_{false};
  std::vector<std::thread> threads_;
};

// One generation after another until `seconds` have passed.
void timed_batches(master::Dispatcher& d, std::vector<v1::Task>& tasks, const Options& o,
                   Measurement& m, const std::function<void(std::uint32_t)>& after_batch) {
  const double cpu0 = thread_cpu_seconds();
  const double proc0 = process_cpu_seconds();
  const auto start = Clock::now();
  std::uint32_t generation = 1;
  do {
    for (auto& t : tasks)
      t.mutable_id()->set_generation(generation);
    const auto results = d.evaluate(tasks);
    check_results(tasks, results);
    m.results += results.size();
    if (after_batch)
      after_batch(generation);
    ++generation;
  } while (std::chrono::duration<double>(Clock::now() - start).count() < o.seconds);
  m.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  m.thread_cpu_s = thread_cpu_seconds() - cpu0;
  m.process_cpu_s = process_cpu_seconds() - proc0;
}

Measurement measure_with(master::Dispatcher& d, int pipe_fd, int connections, Workload& w,
                         const Options& o,
                         const std::function<void(std::uint32_t)>& after_batch = {}) {
  Measurement m;
  m.connections = connections;
  ::malloc_trim(0);  // what earlier runs freed is not counted as this one's
  m.rss_idle = resident_bytes();
  const std::string line = d.endpoint() + "\n";
  if (::write(pipe_fd, line.data(), line.size()) != static_cast<ssize_t>(line.size()))
    throw Error("cannot tell the fake workers the endpoint");
  ::close(pipe_fd);
  wait_for_workers(d, connections);
  m.rss_joined = resident_bytes();
  // Warm-up: every session gets the scenario and ends its probation.
  for (auto& t : w.tasks)
    t.mutable_id()->set_generation(0);
  check_results(w.tasks, d.evaluate(w.tasks));
  timed_batches(d, w.tasks, o, m, after_batch);
  m.rss_after = resident_bytes();
  check_stats(d.stats(), connections);
  d.say_goodbye("benchmark over");
  return m;
}

Measurement measure(int connections, Workload& w, const Options& o) {
  ensure_descriptors(connections);
  int pipe_fd = -1;
  const pid_t child = start_fake_workers(o, connections, pipe_fd);
  try {
    master::DispatcherOptions d_opts;
    d_opts.bind = "tcp://127.0.0.1:*";
    d_opts.run_id = "dispatch-bench";
    d_opts.stop = &g_stop;
    d_opts.config.set_prefetch(o.prefetch);
    // The dashboard as `sinew run --dashboard` feeds it: the pool's
    // snapshots (at most 4 a second), each generation its summary.
    std::unique_ptr<master::Dashboard> dashboard;
    if (o.dashboard_clients >= 0) {
      master::DashboardOptions dash;
      dash.address = master::parse_dashboard_address("127.0.0.1:0");
      dash.dir = std::filesystem::temp_directory_path();  // no run there: a notice page
      dash.name = "dispatch-bench";
      dashboard = std::make_unique<master::Dashboard>(dash);
    }
    master::Dispatcher d(d_opts, w.scenario);
    DashboardClients clients(dashboard.get(), std::max(0, o.dashboard_clients));
    const auto after_batch = [&](std::uint32_t generation) {
      if (dashboard) {
        dashboard->publish_pool(d.snapshot());
        master::GenerationReport g;
        g.generation = generation;
        dashboard->publish_generation(g);
      }
    };
    const Measurement m = measure_with(d, pipe_fd, connections, w, o, after_batch);
    clients.stop();
    end_fake_workers(child, true, &d);
    return m;
  } catch (...) {
    end_fake_workers(child, false);
    throw;
  }
}

// --- report ------------------------------------------------------------------

// One line of the table: per-result figures of a run, or medians of runs.
struct Row {
  int connections = 0;
  std::string results;  // count, or "-" for a median row
  double wall_s = 0;
  double results_per_s = 0;
  double main_us = 0;    // per result, the thread calling evaluate()
  double io_us = 0;      // per result, the rest of this process: ZeroMQ's I/O thread
  double kb_joined = 0;  // resident memory per connected worker
  double mb_after = 0;   // growth after the batches (their bookkeeping, not per connection)
};

Row row_of(const Measurement& m) {
  const double main_us = m.per_result_us(m.thread_cpu_s);
  return {m.connections,
          std::to_string(m.results),
          m.wall_s,
          static_cast<double>(m.results) / m.wall_s,
          main_us,
          m.per_result_us(m.process_cpu_s) - main_us,
          (m.rss_joined - m.rss_idle) / static_cast<double>(m.connections) / 1024,
          (m.rss_after - m.rss_idle) / (1024.0 * 1024.0)};
}

void print_header() {
  fmt::print("{:>11} {:>4} {:>9} {:>7} {:>10} {:>10} {:>9} {:>10} {:>11} {:>8} {:>9}\n",
             "connections", "run", "results", "wall s", "results/s", "main us/r", "io us/r",
             "1 core/s", "2 cores/s", "kB/conn", "MB after");
}

void print_row(const Row& r, const std::string& run) {
  fmt::print(
      "{:>11} {:>4} {:>9} {:>7.2f} {:>10.0f} {:>10.2f} {:>9.2f} {:>10.0f} {:>11.0f} "
      "{:>8.1f} {:>9.1f}\n",
      r.connections, run, r.results, r.wall_s, r.results_per_s, r.main_us, r.io_us,
      1e6 / (r.main_us + r.io_us), 1e6 / std::max(r.main_us, r.io_us), r.kb_joined, r.mb_after);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 == 1 ? v[h] : (v[h - 1] + v[h]) / 2;
}

// The median of each column over the runs (each column on its own).
Row median_of(const std::vector<Row>& rows) {
  const auto med = [&](double Row::*field) {
    std::vector<double> v;
    for (const auto& r : rows)
      v.push_back(r.*field);
    return median(v);
  };
  return {rows[0].connections,  "-",
          med(&Row::wall_s),    med(&Row::results_per_s),
          med(&Row::main_us),   med(&Row::io_us),
          med(&Row::kb_joined), med(&Row::mb_after)};
}

int run(Options& o) {
  if (o.wire_sizes) {
    print_wire_sizes();
    return 0;
  }
  Workload w = workload(o.config, o.links, o.hidden, o.batch);
  fmt::print(
      "{}; {} tasks per batch, {} s per run, fake workers: {} thread(s), {} slot(s), "
      "prefetch {}; {}\n",
      w.name, o.batch, o.seconds, o.threads, o.slots, o.prefetch,
      o.dashboard_clients < 0
          ? std::string("no dashboard")
          : fmt::format("dashboard with {} client(s) polling it at 10 Hz", o.dashboard_clients));
  fmt::print(
      "main us/r: CPU time of the thread calling evaluate() per result; io us/r: the rest of "
      "the master's process (ZeroMQ's I/O thread); 1 core/s: results a second the master could "
      "take on one core of its own (1e6 / both), 2 cores/s: on two (1e6 / the larger); kB/conn: "
      "resident memory per connected worker; MB after: growth after the batches\n");
  print_header();
  std::uint64_t total = 0;
  for (int n : o.connections) {
    std::vector<Row> runs;
    for (int r = 0; r < o.repeats; ++r) {
      const Measurement m = measure(n, w, o);
      total += m.results;
      runs.push_back(row_of(m));
      print_row(runs.back(), std::to_string(r + 1));
      std::fflush(stdout);
    }
    if (runs.size() > 1)
      print_row(median_of(runs), "med");
  }
  fmt::print("all {} results arrived, each for its own task\n", total);
  return 0;
}

}  // namespace
}  // namespace sinew::bench

namespace sinew::bench {
namespace {

void add_options(CLI::App& app, Options& o) {
  cli::add_version(app, "sinew-dispatch-bench");
  app.add_option("--connections", o.connections,
                 "fake workers (one socket each), one case per value")
      ->check(cli::integer_range(1, 5000))
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--seconds", o.seconds, "timed seconds per run, after one warm-up batch")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  app.add_option("--repeats", o.repeats, "runs per case; a median row follows")
      ->check(cli::integer_range(1, 100))
      ->capture_default_str();
  app.add_option("--batch", o.batch, "tasks per evaluate() call (one generation)")
      ->check(cli::integer_range(1, 1000000))
      ->capture_default_str();
  app.add_option("--config", o.config,
                 "experiment config whose scenario and genomes the tasks carry (its controller "
                 "decides: GA genes, or a network genome of --links links)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--links", o.links, "links of each network genome (network controllers)")
      ->check(cli::integer_range(1, 100000))
      ->capture_default_str();
  app.add_option("--hidden", o.hidden, "hidden neurons of each network genome")
      ->check(cli::integer_range(0, 10000))
      ->capture_default_str();
  app.add_option("--threads", o.threads, "threads of the fake workers' process")
      ->check(cli::integer_range(1, 64))
      ->capture_default_str();
  app.add_option("--slots", o.slots, "slots each fake worker declares in its hello")
      ->check(cli::unsigned_range(1, 64))
      ->capture_default_str();
  app.add_option("--prefetch", o.prefetch, "dispatch.prefetch: tasks queued beyond the slots")
      ->check(cli::range_of_key(v1::ExperimentConfig::descriptor(), "dispatch.prefetch"))
      ->capture_default_str();
  app.add_option("--dashboard", o.dashboard_clients,
                 "serve the live dashboard while measuring, with this many HTTP clients polling "
                 "it ten times a second (0: served, nobody polls; docs/dashboard.md)")
      ->check(CLI::Range(0, 64));
  app.add_flag("--wire-sizes", o.wire_sizes, "print the size of each message on the wire and exit");
  app.add_flag("--short", o.short_mode,
               "a check that runs in seconds: 10 and 100 connections, 0.2 s, one run each");
}

}  // namespace
}  // namespace sinew::bench

int main(int argc, char** argv) {
  using namespace sinew;
  bench::Options o;
  CLI::App app{
      "Measures what one master can feed: the real Dispatcher in this process, fake workers that "
      "answer every task at once in a child process (docs/scaling.md). Prints results per "
      "second, the master's CPU time per result and its memory per connected worker.\nExit "
      "status: 0 when every result arrived for its own task, 1 when one did not or either side "
      "counted a bad message, 2 for a bad flag or config, 130 when interrupted."};
  bench::add_options(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e, "sinew-dispatch-bench");
  }
  if (o.short_mode) {
    o.connections = {10, 100};
    o.seconds = 0.2;
    o.repeats = 1;
    o.batch = std::min(o.batch, 1000);
  }
  ::signal(SIGINT, bench::on_signal);
  ::signal(SIGTERM, bench::on_signal);
  spdlog::set_level(spdlog::level::warn);
  try {
    return bench::run(o);
  } catch (const master::Interrupted&) {
    std::fprintf(stderr, "sinew-dispatch-bench: interrupted\n");
    return cli::kExitInterrupted;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "sinew-dispatch-bench: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sinew-dispatch-bench: %s\n", e.what());
    return 1;
  }
}
