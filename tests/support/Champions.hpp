#pragma once

// Champion records and sinew-eval's output, for the tests that run whole
// processes (integration tests link the protobuf schema).

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "sinew/v1/wire.pb.h"
#include "support/Process.hpp"

namespace sinew::test {

// A champions/*.json file; fails the calling test if it does not parse.
inline v1::ChampionRecord read_champion(const std::filesystem::path& file) {
  v1::ChampionRecord record;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(read_file(file), &record).ok()) << file;
  return record;
}

// The value of sinew-eval's "fitness <value>" line (printed to round-trip
// precision), or NaN with a test failure if there is none.
inline double printed_fitness(const std::string& out) {
  const auto pos = out.find("fitness ");
  EXPECT_NE(pos, std::string::npos) << out;
  if (pos == std::string::npos)
    return std::nan("");
  return std::stod(out.substr(pos + 8, out.find('\n', pos) - pos - 8));
}

}  // namespace sinew::test
