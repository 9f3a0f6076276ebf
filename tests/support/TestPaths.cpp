#include "support/TestPaths.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iterator>

namespace sinew::test {

std::filesystem::path source_dir() {
  return SINEW_SOURCE_DIR;
}
std::filesystem::path binary_dir() {
  return SINEW_BINARY_DIR;
}

std::filesystem::path scratch_dir(const std::string& name) {
  auto dir = binary_dir() / "test-scratch" / (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string sinew() {
  return (binary_dir() / "master" / "sinew").string();
}
std::string worker() {
  return (binary_dir() / "worker" / "sinew-worker").string();
}
std::string evaluator() {
  return (binary_dir() / "worker" / "sinew-eval").string();
}
std::string neat_bench() {
  return (binary_dir() / "master" / "sinew-neat-bench").string();
}
std::string delay_relay() {
  return (binary_dir() / "tests" / "sinew-delay-relay").string();
}
std::string quickstart() {
  return (source_dir() / "configs" / "quickstart.yaml").string();
}

std::vector<std::string> quick_run(const std::filesystem::path& out, int generations, int workers,
                                   const std::vector<std::string>& extra) {
  std::vector<std::string> a = {sinew(),
                                "run",
                                quickstart(),
                                "--generations",
                                std::to_string(generations),
                                "--set",
                                "ga.population=24",
                                "--set",
                                "dispatch.heartbeat_interval_ms=100",
                                "--workers",
                                std::to_string(workers),
                                "--out",
                                out.string(),
                                "--quiet"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

std::string loopback_endpoint(int salt) {
  // Below the kernel's ephemeral range (32768 and up), so no outgoing
  // connection of another program holds it.
  return "tcp://127.0.0.1:" + std::to_string(20000 + (::getpid() * 131 + salt * 17) % 12000);
}

int csv_rows(const std::filesystem::path& csv) {
  std::ifstream in(csv, std::ios::binary);
  const auto lines = std::count(std::istreambuf_iterator<char>(in), {}, '\n');
  return static_cast<int>(lines) - 1;
}

}  // namespace sinew::test
