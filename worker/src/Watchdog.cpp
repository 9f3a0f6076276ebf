#include "Watchdog.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>

#include "sinew/worker/WorkerLoop.hpp"

namespace sinew::worker {

std::chrono::nanoseconds cpu_time(clockid_t clock) {
  timespec t{};
  ::clock_gettime(clock, &t);
  return std::chrono::seconds(t.tv_sec) + std::chrono::nanoseconds(t.tv_nsec);
}

Watchdog::Watchdog(clockid_t clock, OnHung on_hung)
    : clock_(clock), on_hung_(std::move(on_hung)), limit_(kDefaultEvaluationCpuLimit) {
  thread_ = std::thread([this] { watch(); });
}

Watchdog::~Watchdog() {
  {
    std::lock_guard lock(mu_);
    done_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void Watchdog::set_limit(std::chrono::milliseconds limit) {
  {
    std::lock_guard lock(mu_);
    limit_ = limit;
  }
  wake_.notify_all();
}

void Watchdog::begin(const v1::TaskId& id) {
  std::lock_guard lock(mu_);
  id_ = id;
  ++evaluations_;
  running_ = true;
}

void Watchdog::end() {
  std::lock_guard lock(mu_);
  running_ = false;
}

void Watchdog::watch() {
  ::pthread_setname_np(::pthread_self(), "sinew-watchdog");
  std::unique_lock lock(mu_);
  std::uint64_t seen = 0;              // the evaluation the last look saw running
  std::chrono::nanoseconds seen_at{};  // the thread's CPU time at the first look that saw it
  while (!done_) {
    if (running_) {
      const auto now = cpu_time(clock_);
      if (evaluations_ != seen) {
        seen = evaluations_;
        seen_at = now;
      } else if (now - seen_at > limit_) {
        const auto used = std::chrono::duration_cast<std::chrono::milliseconds>(now - seen_at);
        spdlog::error(
            "the evaluation of generation {} individual {} trial {} used over {} ms of CPU time, "
            "more than its limit (dispatch.evaluation_cpu_limit_ms = {}); this process stops so "
            "that a fresh one takes its place",
            id_.generation(), id_.individual(), id_.trial(), used.count(), limit_.count());
        spdlog::default_logger()->flush();
        const v1::TaskId id = id_;
        lock.unlock();
        on_hung_(id, used);
        std::this_thread::sleep_for(std::chrono::seconds(2));
        std::_Exit(kExitEvaluationHung);
      }
    }
    wake_.wait_for(lock, std::clamp<std::chrono::milliseconds>(
                             limit_ / 8, std::chrono::milliseconds(10), std::chrono::seconds(1)));
  }
}

}  // namespace sinew::worker
