#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sinew::test {

// The source and build trees of this checkout, for tests that read configs
// or start the built binaries.
std::filesystem::path source_dir();
std::filesystem::path binary_dir();

// A fresh, empty directory under the build tree, unique to this test.
std::filesystem::path scratch_dir(const std::string& name);

// The built programs, and the quick-start config.
std::string sinew();
std::string worker();
std::string evaluator();
std::string neat_bench();
std::string delay_relay();  // tests/netns/delay_relay.cpp
std::string quickstart();
// `sinew run` of the quickstart into `out`: `generations` of population 24,
// heartbeats every 100 ms (a dead worker is noticed in 0.5 s), `workers`
// local workers, no progress line; `extra` appended.
std::vector<std::string> quick_run(const std::filesystem::path& out, int generations, int workers,
                                   const std::vector<std::string>& extra = {});

// A loopback endpoint on a port that differs per test process and `salt`,
// below the range the kernel hands out to outgoing connections.
std::string loopback_endpoint(int salt);

// Data rows of a CSV file (lines after the header).
int csv_rows(const std::filesystem::path& csv);

}  // namespace sinew::test
