// sinew_bench_worker: what one task costs a worker beyond its evaluation
// (docs/performance.md, "Per-task overhead"). A real worker loop
// (run_worker, as sinew-worker runs it) serves a scripted master over
// loopback TCP with one-step tasks of the chapter 6 quadruped, the master
// keeping `credit` tasks at the worker (1 slot + dispatch.prefetch); and
// the same evaluation called directly, the floor no messaging can beat.
//
//   sinew_bench_worker [Google Benchmark flags]
//
// Counters: results_per_s (wall time), worker_cpu_us (CPU time of the
// worker's own threads per result: the one that owns its socket, the one
// that evaluates and its watchdog) and process_cpu_us (CPU time of the
// whole process per result: worker, scripted master and both sides'
// ZeroMQ threads).

#include <benchmark/benchmark.h>
#include <dirent.h>
#include <pthread.h>
#include <time.h>

#include <array>
#include <atomic>
#include <chrono>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "bench_support.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/worker/Simulation.hpp"
#include "sinew/worker/WorkerLoop.hpp"

namespace {

using namespace sinew;

double seconds_of(clockid_t clock) {
  timespec t{};
  ::clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// CPU seconds of this process's threads named in `names` (/proc/self/task,
// and each thread's CPU clock, as pthread_getcpuclockid makes it).
double threads_cpu(const std::set<std::string>& names) {
  double total = 0;
  DIR* tasks = ::opendir("/proc/self/task");
  if (tasks == nullptr)
    return 0;
  while (dirent* e = ::readdir(tasks)) {
    const int tid = std::atoi(e->d_name);
    if (tid <= 0)
      continue;
    std::ifstream comm(std::string("/proc/self/task/") + e->d_name + "/comm");
    std::string name;
    std::getline(comm, name);
    if (names.contains(name))
      total += seconds_of(static_cast<clockid_t>((~static_cast<unsigned>(tid) << 3) | 6));
  }
  ::closedir(tasks);
  return total;
}

// The worker loop's threads: the one run_worker runs on (named here), its
// evaluation thread and its watchdog.
const std::set<std::string> kWorkerThreads = {"bench-worker", "sinew-evaluate", "sinew-watchdog"};

// The chapter 6 quadruped evaluated for one physics step (5 ms).
v1::ScenarioConfig one_step_scenario() {
  return bench::chapter6_scenario({"scenario.duration=0.005"});
}

// The scripted master: binds a ROUTER, welcomes one worker, then keeps
// `credit` tasks at it, sending one for every result.
class Master {
 public:
  Master() : socket_(ctx_, zmq::socket_type::router) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::rcvtimeo, 30000);
    socket_.bind("tcp://127.0.0.1:*");
    endpoint_ = socket_.get(zmq::sockopt::last_endpoint);
    scenario_ = one_step_scenario();
    hash_ = scenario_hash(scenario_);
    genome_ = bench::random_genome(scenario_, 7);
  }

  const std::string& endpoint() const { return endpoint_; }

  bool welcome() {
    v1::Envelope hello;
    if (!receive(hello) || !hello.has_hello())
      return false;
    v1::Envelope w;
    w.mutable_welcome()->set_run_id("bench");
    send(w);
    return true;
  }

  void send_task() {
    v1::Envelope env;
    v1::Task* t = env.mutable_task();
    t->mutable_id()->set_individual(next_++);
    t->set_scenario_hash(hash_);
    if (!scenario_sent_)
      *t->mutable_scenario() = scenario_;
    scenario_sent_ = true;
    *t->mutable_genome() = genome_;
    t->set_seed(next_);
    send(env);
  }

  // The next result (heartbeats skipped); false on a timeout or an error result.
  bool next_result() {
    v1::Envelope env;
    while (receive(env)) {
      if (env.has_result())
        return env.result().outcome() == v1::OUTCOME_OK;
    }
    return false;
  }

 private:
  bool receive(v1::Envelope& env) {
    std::vector<zmq::message_t> frames;
    if (!zmq::recv_multipart(socket_, std::back_inserter(frames)) || frames.size() != 3)
      return false;
    identity_ = frames[0].to_string();
    return decode_envelope(frames[1].to_string_view(), frames[2].to_string_view(), 64u << 20,
                           env) == DecodeStatus::kOk;
  }

  void send(const v1::Envelope& env) {
    const std::string body = encode_envelope(env);
    std::array<zmq::const_buffer, 3> frames = {zmq::buffer(identity_), zmq::buffer(kProtocolHeader),
                                               zmq::buffer(body)};
    zmq::send_multipart(socket_, frames);
  }

  zmq::context_t ctx_{1};
  zmq::socket_t socket_;
  std::string endpoint_;
  std::string identity_;
  v1::ScenarioConfig scenario_;
  std::uint64_t hash_ = 0;
  v1::Genome genome_;
  std::uint32_t next_ = 0;
  bool scenario_sent_ = false;
};

// One-step tasks through a real worker loop; state.range(0) is the credit.
void BM_WorkerOneStepTasks(benchmark::State& state) {
  const auto credit = static_cast<int>(state.range(0));
  Master master;
  std::atomic<bool> stop{false};
  worker::WorkerOptions options;
  options.endpoint = master.endpoint();
  options.id = "bench";
  options.stop = &stop;
  std::thread worker([&] {
    ::pthread_setname_np(::pthread_self(), "bench-worker");
    worker::run_worker(options);
  });
  if (!master.welcome()) {
    state.SkipWithError("the worker did not say hello");
  } else {
    for (int i = 0; i < credit; ++i)
      master.send_task();
    for (int i = 0; i < 200; ++i) {  // warm up: the scenario compiled, the pipeline full
      master.next_result();
      master.send_task();
    }
    const double worker0 = threads_cpu(kWorkerThreads);
    const double process0 = seconds_of(CLOCK_PROCESS_CPUTIME_ID);
    for (auto _ : state) {
      if (!master.next_result()) {
        state.SkipWithError("no result, or a failed one");
        break;
      }
      master.send_task();
    }
    const double n = static_cast<double>(state.iterations());
    state.counters["results_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
    state.counters["worker_cpu_us"] = 1e6 * (threads_cpu(kWorkerThreads) - worker0) / n;
    state.counters["process_cpu_us"] = 1e6 * (seconds_of(CLOCK_PROCESS_CPUTIME_ID) - process0) / n;
    for (int i = 0; i < credit; ++i)  // the tasks still out, so the worker is idle
      master.next_result();
  }
  stop = true;
  worker.join();
}

// The same evaluation called directly: scenario compiled once, then per task
// a fresh world, one step and the fitness.
void BM_OneStepEvaluation(benchmark::State& state) {
  worker::init_physics();
  const v1::ScenarioConfig scenario = one_step_scenario();
  const auto compiled = worker::compile(scenario);
  const v1::Genome genome = bench::random_genome(scenario, 7);
  std::uint64_t seed = 0;
  const double cpu0 = seconds_of(CLOCK_THREAD_CPUTIME_ID);
  for (auto _ : state) {
    benchmark::DoNotOptimize(worker::evaluate(*compiled, genome, ++seed));
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["results_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["worker_cpu_us"] = 1e6 * (seconds_of(CLOCK_THREAD_CPUTIME_ID) - cpu0) / n;
}

BENCHMARK(BM_OneStepEvaluation)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
// Credit 2: one slot and a queue of 1 (prefetch 1); 17: a queue of 16.
BENCHMARK(BM_WorkerOneStepTasks)
    ->Arg(2)
    ->Arg(17)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(2.0)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
