#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sinew/common/Curve.hpp"
#include "sinew/master/dispatch/Dispatcher.hpp"
#include "sinew/master/pool/PoolSnapshot.hpp"
#include "sinew/master/pool/TaskPool.hpp"
#include "sinew/v1/config.pb.h"

namespace sinew::master {

class LocalWorkers;

// How a master listens and whom it admits, as `sinew run` and `sinew
// experiment` are told it (docs/reliability.md, "Protected mode").
struct ListenOptions {
  std::string bind = "tcp://127.0.0.1:*";
  std::filesystem::path curve_key;      // the master's key pair (`sinew keygen`); empty: plaintext
  std::filesystem::path allow_workers;  // allowed worker public keys, one per line
  bool insecure = false;                // beyond loopback without CURVE, on purpose
};

// Whether only this machine can reach the endpoint: ipc, or tcp on
// localhost, [::1] or an address 127.x.y.z (not a name that merely starts so).
bool is_loopback(const std::string& endpoint);

// Protected mode: a master reachable from other hosts admits only workers
// with an allowed CURVE key, unless it is told the network is trusted.
// Throws ConfigError naming --bind otherwise.
void check_protected_mode(const ListenOptions& listen);

struct WorkerPoolOptions {
  ListenOptions listen;
  int local_workers = -1;  // processes started here (-1: one per core; 0: external workers only)
  v1::DispatchConfig dispatch;
  std::string run_id;
  const std::atomic<bool>* stop = nullptr;  // set by a signal handler
  // Told the pool's workers and counters while it serves, at most every
  // 250 ms (the dashboard); may be empty.
  std::function<void(const PoolSnapshot&)> on_snapshot;
};

// The master's worker pool, the same for a run and a study: the dispatcher
// bound to its address (at construction, before anything is written, so a
// bad address leaves no empty run), CURVE keys, and the local worker
// processes, restarted when they die. Between the dispatcher's rounds of
// service it reaps its local workers (their deaths are evidence against the
// task they were evaluating: Dispatcher::worker_died), kills a local worker
// found silent (stopped, or blocked without using CPU time), and publishes
// snapshots.
class WorkerPool final : public TaskPool {
 public:
  WorkerPool(WorkerPoolOptions options, const v1::ScenarioConfig& scenario);
  ~WorkerPool() override;
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Every worker that joins first evaluates `tasks` (docs/reliability.md,
  // "Determinism across machines"); `references[i]` has tasks[i]'s bits if
  // they are known, else the first workers define them (this master's own,
  // when it has any) and `on_reference` records them.
  void calibrate(std::vector<v1::Task> tasks, std::vector<v1::CalibrationReference> references,
                 Dispatcher::OnReference on_reference);
  // Says where the master listens and starts the local workers, their logs
  // (and CURVE keys) in `workers_dir`.
  void start(const std::filesystem::path& workers_dir);
  // Tells the workers it is over, stops the local ones, logs what peers did.
  void close(const std::string& reason);

  const std::string& endpoint() const { return dispatcher_->endpoint(); }
  bool has_local_workers() const { return local_workers_ > 0; }

  // TaskPool.
  std::uint64_t add_scenario(const v1::ScenarioConfig& compiled) override;
  BatchId submit(std::vector<v1::Task> tasks, std::uint64_t priority) override;
  std::vector<BatchId> wait(std::chrono::milliseconds timeout) override;
  std::vector<v1::Result> take(BatchId batch) override;
  std::vector<std::uint64_t> sources(BatchId batch) const override;
  std::vector<std::uint64_t> take_liars() override;
  double busy_seconds() const override;
  int workers() const override;

 private:
  // Between rounds of service: local workers reaped and killed, a snapshot.
  void tick();
  void start_local_workers(const std::filesystem::path& workers_dir);

  WorkerPoolOptions options_;
  int local_workers_ = 0;
  std::string host_;
  std::size_t allowed_keys_ = 0;  // CURVE: the allowlist's, and the local workers' key
  CurveKeyPair master_keys_;
  CurveKeyPair local_keys_;
  std::unique_ptr<Dispatcher> dispatcher_;
  std::filesystem::path worker_binary_;
  std::unique_ptr<LocalWorkers> local_;
  std::chrono::steady_clock::time_point last_snapshot_{};
};

}  // namespace sinew::master
