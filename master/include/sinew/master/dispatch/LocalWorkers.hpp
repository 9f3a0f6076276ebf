#pragma once

#include <sys/types.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace sinew::master {

// Worker processes on this machine, started by `sinew run` so that one
// command runs an experiment. Each is the real sinew-worker binary talking to
// the master over loopback, exactly as a remote one would. A worker that dies,
// or that the master finds silent (kill_silent()), is started again (reap());
// all are stopped with SIGTERM on destruction.
class LocalWorkers {
 public:
  // Finds sinew-worker beside the running binary (or in the build tree's
  // worker/ folder, or $SINEW_WORKER). Throws sinew::Error if none is found.
  static std::filesystem::path find_worker_binary();

  // `extra_args` are passed to every worker (e.g. its CURVE key files).
  LocalWorkers(std::filesystem::path binary, std::string endpoint, std::filesystem::path log_dir,
               std::vector<std::string> extra_args = {});
  ~LocalWorkers();

  LocalWorkers(const LocalWorkers&) = delete;
  LocalWorkers& operator=(const LocalWorkers&) = delete;

  void start(int count);
  // A worker that exited on its own (not killed by kill_silent()): the
  // evidence the master needs to charge the task it was evaluating.
  struct Exit {
    pid_t pid = 0;
    std::string what;  // "killed by signal 6", "exited with status 3"
  };
  // Collects exited workers and starts replacements; returns those that
  // exited on their own. Cheap, call often.
  std::vector<Exit> reap();
  // Kills (SIGKILL) the worker with this pid, if it is one of ours, so that
  // reap() starts another: for a worker the master found silent past its
  // liveness (stopped, or blocked without using CPU time, which its own
  // watchdog does not see).
  void kill_silent(pid_t pid);
  void stop();
  int running() const;
  // Whether `pid` is one of the workers started here (and running).
  bool owns(pid_t pid) const;
  // The pids of the workers running now.
  std::set<std::uint32_t> pids() const;

 private:
  pid_t spawn(int index);

  std::filesystem::path binary_;
  std::string endpoint_;
  std::filesystem::path log_dir_;
  std::vector<std::string> extra_args_;
  std::vector<pid_t> pids_;  // index = worker number; 0 if not running
  std::set<pid_t> killed_;   // by kill_silent(), not yet reaped
  int restarts_ = 0;
};

}  // namespace sinew::master
