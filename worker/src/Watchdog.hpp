#pragma once

#include <time.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>

#include "sinew/v1/wire.pb.h"

namespace sinew::worker {

// Watches the CPU time of the evaluations one thread runs, and calls
// `on_hung` (from its own thread) once an evaluation has used more than its
// limit: a simulation that never ends would otherwise hold the process, and
// its core, for good. CPU time, not wall time: a loaded machine, or a worker
// stopped (SIGSTOP) and continued, does not make a sound evaluation look
// hung. `on_hung` is expected to end the process; if the process is still
// there two seconds later, the watchdog ends it (exit status
// kExitEvaluationHung).
//
// The evaluating thread only notes each evaluation's start and end, under an
// uncontended lock: no system call and no wake-up per task, which a worker
// of one-step tasks does tens of thousands of times a second. The watchdog
// looks every limit / 8 (at least 10 ms, at most 1 s) and measures an
// evaluation's CPU time from the first look that saw it running: it never
// stops an evaluation before the limit, and stops a hung one within
// 1.125 x the limit (plus a second).
class Watchdog {
 public:
  using OnHung = std::function<void(const v1::TaskId& task, std::chrono::milliseconds used)>;

  // Watches the thread whose CPU clock is `clock` (pthread_getcpuclockid).
  Watchdog(clockid_t clock, OnHung on_hung);
  ~Watchdog();
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  void set_limit(std::chrono::milliseconds limit);
  void begin(const v1::TaskId& id);
  void end();

 private:
  void watch();

  clockid_t clock_{};
  OnHung on_hung_;
  std::mutex mu_;
  std::condition_variable wake_;
  bool done_ = false;
  bool running_ = false;           // an evaluation is under way
  std::uint64_t evaluations_ = 0;  // begun so far
  std::chrono::milliseconds limit_;
  v1::TaskId id_;
  std::thread thread_;
};

// CPU time used so far by the thread behind `clock`.
std::chrono::nanoseconds cpu_time(clockid_t clock);

}  // namespace sinew::worker
