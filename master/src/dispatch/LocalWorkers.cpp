#include "sinew/master/dispatch/LocalWorkers.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>

#include "sinew/common/Error.hpp"

extern char** environ;

namespace sinew::master {

namespace fs = std::filesystem;

fs::path LocalWorkers::find_worker_binary() {
  if (const char* env = std::getenv("SINEW_WORKER"); env != nullptr && *env != '\0') {
    if (!fs::exists(env))
      throw Error(std::string("SINEW_WORKER=") + env + ": no such file");
    return env;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& candidate : {self.parent_path() / "sinew-worker",
                                      self.parent_path() / ".." / "worker" / "sinew-worker"}) {
      if (fs::exists(candidate))
        return fs::weakly_canonical(candidate);
    }
  }
  throw Error("cannot find the sinew-worker binary beside " + self.string() +
              "; set SINEW_WORKER to its path");
}

LocalWorkers::LocalWorkers(fs::path binary, std::string endpoint, fs::path log_dir,
                           std::vector<std::string> extra_args)
    : binary_(std::move(binary)),
      endpoint_(std::move(endpoint)),
      log_dir_(std::move(log_dir)),
      extra_args_(std::move(extra_args)) {}

LocalWorkers::~LocalWorkers() {
  stop();
}

pid_t LocalWorkers::spawn(int index) {
  const std::string id = "local-" + std::to_string(index);
  const std::string log = (log_dir_ / (id + ".log")).string();
  std::vector<std::string> args = {
      binary_.string(), "--connect", endpoint_,     "--id", id,
      "--log-file",     log,         "--log-level", "warn", "--exit-with-parent"};
  args.insert(args.end(), extra_args_.begin(), extra_args_.end());
  std::vector<char*> argv;
  for (auto& a : args)
    argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  // The worker's console output joins its log file, not the master's terminal.
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, binary_.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    throw Error("cannot start " + binary_.string() + ": " + std::strerror(rc));
  return pid;
}

void LocalWorkers::start(int count) {
  fs::create_directories(log_dir_);
  for (int i = 0; i < count; ++i)
    pids_.push_back(spawn(static_cast<int>(pids_.size())));
  spdlog::info("started {} local worker{} ({})", count, count == 1 ? "" : "s", binary_.string());
}

std::vector<LocalWorkers::Exit> LocalWorkers::reap() {
  std::vector<Exit> exits;
  for (std::size_t i = 0; i < pids_.size(); ++i) {
    if (pids_[i] == 0)
      continue;
    int status = 0;
    if (::waitpid(pids_[i], &status, WNOHANG) == pids_[i]) {
      const bool signalled = WIFSIGNALED(status);
      const std::string what =
          std::string(signalled ? "killed by signal " : "exited with status ") +
          std::to_string(signalled ? WTERMSIG(status) : WEXITSTATUS(status));
      spdlog::warn("local worker {} {}; starting it again", i, what);
      if (!killed_.erase(pids_[i]))
        exits.push_back({pids_[i], what});  // not one this master killed itself
      ++restarts_;
      pids_[i] = spawn(static_cast<int>(i));
    }
  }
  return exits;
}

void LocalWorkers::kill_silent(pid_t pid) {
  const auto it = std::find(pids_.begin(), pids_.end(), pid);
  if (pid <= 0 || it == pids_.end()) {
    return;
  }
  spdlog::warn(
      "local worker {} (pid {}) is silent past its liveness; killing it so that a fresh "
      "one takes its place",
      it - pids_.begin(), pid);
  killed_.insert(pid);
  ::kill(pid, SIGKILL);
}

void LocalWorkers::stop() {
  for (pid_t pid : pids_) {
    if (pid != 0)
      ::kill(pid, SIGTERM);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (pid_t& pid : pids_) {
    if (pid == 0)
      continue;
    while (::waitpid(pid, nullptr, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, nullptr, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    pid = 0;
  }
  pids_.clear();
}

bool LocalWorkers::owns(pid_t pid) const {
  return pid > 0 && std::find(pids_.begin(), pids_.end(), pid) != pids_.end();
}

std::set<std::uint32_t> LocalWorkers::pids() const {
  std::set<std::uint32_t> out;
  for (pid_t pid : pids_) {
    if (pid > 0)
      out.insert(static_cast<std::uint32_t>(pid));
  }
  return out;
}

int LocalWorkers::running() const {
  int n = 0;
  for (pid_t pid : pids_)
    n += pid != 0;
  return n;
}

}  // namespace sinew::master
