#include "sinew/master/dispatch/WorkerPool.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <thread>

#include "sinew/common/Error.hpp"
#include "sinew/common/Fingerprint.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/dispatch/LocalWorkers.hpp"

namespace sinew::master {

namespace fs = std::filesystem;

namespace {

// How often the dashboard is told the pool's workers and counters.
constexpr std::chrono::milliseconds kSnapshotInterval{250};
// A wait is served in slices this long, with the pool's own work between.
constexpr std::chrono::milliseconds kSlice{50};

}  // namespace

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

void check_protected_mode(const ListenOptions& listen) {
  if (listen.curve_key.empty() && !listen.insecure && !is_loopback(listen.bind)) {
    throw ConfigError("--bind " + listen.bind +
                      " reaches beyond loopback without encryption, so any host could join and "
                      "answer tasks: give --curve-key KEY --allow-workers FILE (keys from `sinew "
                      "keygen`), or --insecure to accept any worker on a trusted network");
  }
}

WorkerPool::WorkerPool(WorkerPoolOptions options, const v1::ScenarioConfig& scenario)
    : options_(std::move(options)),
      local_workers_(options_.local_workers >= 0
                         ? options_.local_workers
                         : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))),
      host_(host_name()) {
  DispatcherOptions d;
  d.bind = options_.listen.bind;
  d.config = options_.dispatch;
  d.run_id = options_.run_id;
  d.stop = options_.stop;
  if (!options_.listen.curve_key.empty()) {
    master_keys_ = read_curve_secret(options_.listen.curve_key.string());
    d.curve = true;
    d.curve_secret_key = master_keys_.secret_key;
    d.curve_allowed_keys = read_curve_allowlist(options_.listen.allow_workers.string());
    if (local_workers_ > 0) {
      // Local workers get a key pair of their own for this run.
      local_keys_ = generate_curve_keypair();
      d.curve_allowed_keys.insert(local_keys_.public_key);
      d.curve_own_key = local_keys_.public_key;
    }
    allowed_keys_ = d.curve_allowed_keys.size();
  }
  dispatcher_ = std::make_unique<Dispatcher>(std::move(d), compile_scenario(scenario));
  if (local_workers_ > 0)
    worker_binary_ = LocalWorkers::find_worker_binary();
}

WorkerPool::~WorkerPool() = default;

void WorkerPool::calibrate(std::vector<v1::Task> tasks,
                           std::vector<v1::CalibrationReference> references,
                           Dispatcher::OnReference on_reference) {
  dispatcher_->calibrate(std::move(tasks), std::move(references), local_workers_ > 0,
                         std::move(on_reference));
}

void WorkerPool::start(const fs::path& workers_dir) {
  const std::string& at = dispatcher_->endpoint();
  spdlog::info("master listening on {}", at);
  spdlog::debug("master build: {}", describe_fingerprint(build_fingerprint()));
  if (!options_.listen.curve_key.empty()) {
    spdlog::info("CURVE on: {} allowed worker key{}", allowed_keys_, allowed_keys_ == 1 ? "" : "s");
  } else if (!is_loopback(at)) {
    spdlog::warn(
        "--insecure: bound beyond loopback ({}) without encryption: any host that reaches it "
        "can join as a worker",
        at);
  }
  if (local_workers_ == 0) {
    spdlog::info("waiting for workers: sinew-worker --connect {}", at);
    return;
  }
  start_local_workers(workers_dir);
}

void WorkerPool::start_local_workers(const fs::path& workers_dir) {
  std::vector<std::string> extra;
  if (!options_.listen.curve_key.empty()) {
    fs::create_directories(workers_dir);
    write_curve_keypair(workers_dir / "local", local_keys_);
    write_curve_keypair(workers_dir / "master", {master_keys_.public_key, ""});
    fs::remove(workers_dir / "master.key");  // only the public half is needed
    extra = {"--curve-key", (workers_dir / "local.key").string(), "--master-key",
             (workers_dir / "master.pub").string()};
  }
  local_ =
      std::make_unique<LocalWorkers>(worker_binary_, dispatcher_->endpoint(), workers_dir, extra);
  local_->start(local_workers_);
  dispatcher_->own_workers(host_, local_->pids());
}

void WorkerPool::close(const std::string& reason) {
  dispatcher_->say_goodbye(reason);
  if (local_)
    local_->stop();
  const DispatcherStats& st = dispatcher_->stats();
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

void WorkerPool::tick() {
  if (local_) {
    for (const LocalWorkers::Exit& e : local_->reap())
      dispatcher_->worker_died(host_, static_cast<std::uint32_t>(e.pid), e.what);
    for (const auto& [host, pid] : dispatcher_->take_silent()) {
      if (host == host_)
        local_->kill_silent(static_cast<pid_t>(pid));
    }
    dispatcher_->own_workers(host_, local_->pids());
  }
  const auto now = std::chrono::steady_clock::now();
  if (options_.on_snapshot && now - last_snapshot_ >= kSnapshotInterval) {
    last_snapshot_ = now;
    options_.on_snapshot(dispatcher_->snapshot());
  }
}

std::uint64_t WorkerPool::add_scenario(const v1::ScenarioConfig& compiled) {
  return dispatcher_->add_scenario(compiled);
}

TaskPool::BatchId WorkerPool::submit(std::vector<v1::Task> tasks, std::uint64_t priority) {
  return dispatcher_->submit(std::move(tasks), priority);
}

std::vector<TaskPool::BatchId> WorkerPool::wait(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    std::vector<BatchId> done =
        dispatcher_->wait(std::clamp(left, std::chrono::milliseconds(0), kSlice));
    tick();
    if (!done.empty() || std::chrono::steady_clock::now() >= end)
      return done;
  }
}

std::vector<v1::Result> WorkerPool::take(BatchId batch) {
  return dispatcher_->take(batch);
}

std::vector<std::uint64_t> WorkerPool::sources(BatchId batch) const {
  return dispatcher_->sources(batch);
}

std::vector<std::uint64_t> WorkerPool::take_liars() {
  return dispatcher_->take_liars();
}

double WorkerPool::busy_seconds() const {
  return dispatcher_->busy_seconds();
}

int WorkerPool::workers() const {
  return dispatcher_->workers();
}

}  // namespace sinew::master
