#pragma once

// sinew-neat-bench's printed tables, for the tests that run it.

#include <cctype>
#include <sstream>
#include <string>
#include <vector>

namespace sinew::test {

// The cells of the first table row printed under the line "NAME: ..."
// (solved/runs, failures, evaluations mean (sd), median, min, max,
// generations, ...), or none if there is no such row.
inline std::vector<std::string> bench_row(const std::string& out, const std::string& name) {
  std::istringstream in(out);
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind(name + ": ", 0) == 0) {
      inside = true;
    } else if (inside && line.size() > 2 && line[0] == '|' && std::isdigit(line[2])) {
      std::vector<std::string> cells;
      std::string cell;
      std::istringstream row(line.substr(1));
      while (std::getline(row, cell, '|'))
        cells.push_back(cell);
      return cells;
    }
  }
  return {};
}

}  // namespace sinew::test
