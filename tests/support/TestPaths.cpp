#include "support/TestPaths.hpp"

#include <unistd.h>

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

}  // namespace sinew::test
