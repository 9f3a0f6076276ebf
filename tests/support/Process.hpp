#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace sinew::test {

struct Finished {
  int exit_code = -1;  // 128 + signal if killed by one
  std::string out;     // standard output
  std::string err;     // standard error
};

// Runs a program to completion (argv[0] is a path), capturing its output.
Finished run_program(const std::vector<std::string>& argv,
                     std::chrono::seconds timeout = std::chrono::seconds(300));

// A program running in the background; killed (SIGKILL) if still running
// when destroyed.
class Background {
 public:
  Background(const std::vector<std::string>& argv, const std::filesystem::path& log);
  ~Background();
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int sig) const;
  // Waits for exit; returns the exit code (128 + signal), or -1 on timeout.
  int wait(std::chrono::milliseconds timeout);

 private:
  pid_t pid_ = 0;
  bool reaped_ = false;
};

std::string read_file(const std::filesystem::path& path);

// The live (not zombie) child processes of `parent`, from /proc.
std::vector<pid_t> children_of(pid_t parent);

// Fails the calling test (ADD_FAILURE) for every difference between two run
// directories' deterministic outputs; returns the number of files compared.
int expect_same_outputs(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace sinew::test
