#include "support/Process.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace sinew::test {
namespace {

pid_t spawn(const std::vector<std::string>& argv, const std::string& out, const std::string& err) {
  std::vector<char*> args;
  for (const auto& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    return -1;
  return pid;
}

int decode_status(int status) {
  if (WIFEXITED(status))
    return WEXITSTATUS(status);
  if (WIFSIGNALED(status))
    return 128 + WTERMSIG(status);
  return -1;
}

int wait_for(pid_t pid, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (true) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid)
      return decode_status(status);
    if (r < 0)
      return -1;
    if (std::chrono::steady_clock::now() > end)
      return -2;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Finished run_program(const std::vector<std::string>& argv, std::chrono::seconds timeout) {
  char out_name[] = "/tmp/sinew-test-out-XXXXXX";
  char err_name[] = "/tmp/sinew-test-err-XXXXXX";
  ::close(::mkstemp(out_name));
  ::close(::mkstemp(err_name));
  Finished f;
  const pid_t pid = spawn(argv, out_name, err_name);
  if (pid > 0) {
    f.exit_code = wait_for(pid, timeout);
    if (f.exit_code == -2) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
      f.exit_code = -1;
    }
  }
  f.out = read_file(out_name);
  f.err = read_file(err_name);
  std::filesystem::remove(out_name);
  std::filesystem::remove(err_name);
  return f;
}

Background::Background(const std::vector<std::string>& argv, const std::filesystem::path& log)
    : pid_(spawn(argv, log.string() + ".out", log.string())) {}

Background::~Background() {
  if (pid_ > 0 && !reaped_) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
}

void Background::signal(int sig) const {
  if (pid_ > 0 && !reaped_)
    ::kill(pid_, sig);
}

int Background::wait(std::chrono::milliseconds timeout) {
  if (pid_ <= 0 || reaped_)
    return -1;
  const int code = wait_for(pid_, timeout);
  if (code == -2)
    return -1;
  reaped_ = true;
  return code;
}

int expect_same_outputs(const std::filesystem::path& a, const std::filesystem::path& b) {
  int compared = 0;
  for (const std::string name : {"generations.csv", "config.yaml"}) {
    EXPECT_EQ(read_file(a / name), read_file(b / name)) << name << " differs";
    ++compared;
  }
  // NEAT runs only.
  if (std::filesystem::exists(a / "species.csv") || std::filesystem::exists(b / "species.csv")) {
    EXPECT_EQ(read_file(a / "species.csv"), read_file(b / "species.csv")) << "species.csv differs";
    ++compared;
  }
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(a / "champions")) {
    names.push_back(e.path().filename().string());
  }
  std::size_t count_b = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(b / "champions")) {
    ++count_b;
  }
  EXPECT_EQ(names.size(), count_b) << "champion counts differ";
  for (const auto& n : names) {
    EXPECT_EQ(read_file(a / "champions" / n), read_file(b / "champions" / n)) << n << " differs";
    ++compared;
  }
  return compared;
}

std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr)
    return out;
  while (dirent* e = ::readdir(proc)) {
    const pid_t pid = static_cast<pid_t>(std::atoi(e->d_name));
    if (pid <= 0)
      continue;
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    std::getline(stat, line);
    const auto close = line.rfind(')');
    if (close == std::string::npos)
      continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent && state != 'Z')
      out.push_back(pid);
  }
  ::closedir(proc);
  return out;
}

}  // namespace sinew::test
