#pragma once

// A run directory's files read back as the tests that run whole processes
// check them: a CSV file as rows of named cells, and the checkpoint.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sinew/v1/checkpoint.pb.h"

namespace sinew::test {

// Each line after the header as a map from column name to cell (empty
// cells, a trailing one too, as "").
inline std::vector<std::map<std::string, std::string>> read_csv_rows(
    const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');)
    header.push_back(cell);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream l(line);
    std::map<std::string, std::string> row;
    std::size_t i = 0;
    for (std::string cell; std::getline(l, cell, ',') && i < header.size(); ++i)
      row[header[i]] = cell;
    for (; i < header.size(); ++i)
      row[header[i]] = "";  // getline drops the empty cell after a trailing comma
    rows.push_back(row);
  }
  return rows;
}

// The run's checkpoint.pb; fails the calling test if it does not parse.
inline v1::RunCheckpoint read_run_checkpoint(const std::filesystem::path& run) {
  v1::RunCheckpoint c;
  std::ifstream in(run / "checkpoint.pb", std::ios::binary);
  EXPECT_TRUE(c.ParseFromIstream(&in)) << run;
  return c;
}

}  // namespace sinew::test
