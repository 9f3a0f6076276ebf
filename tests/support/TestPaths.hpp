#pragma once

#include <filesystem>
#include <string>

namespace sinew::test {

// The source and build trees of this checkout, for tests that read configs
// or start the built binaries.
std::filesystem::path source_dir();
std::filesystem::path binary_dir();

// A fresh, empty directory under the build tree, unique to this test.
std::filesystem::path scratch_dir(const std::string& name);

}  // namespace sinew::test
