#pragma once

// What every Sinew program's command line shares: numbers checked like
// numbers in a config, one exit code per kind of failure, --version.
//
// Exit codes, the same for every binary (README "Exit codes"):
//   0 done, 1 failed while running, 2 usage or input error, 130 interrupted.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <string_view>

namespace google::protobuf {
class Descriptor;
}

namespace sinew::cli {

inline constexpr int kExitInterrupted = 130;
inline constexpr const char* kVersion = "0.1.0";

// A validator for an integer option: decimal digits only (no octal "010",
// no hex, no "1e3"), no value outside [min, max] (nothing clamped). It
// rewrites the text to canonical decimal before CLI11 converts it. On
// failure CLI11 reports "--FLAG: 'TEXT' is not an integer from MIN to MAX".
CLI::Validator integer_range(std::int64_t min, std::int64_t max);
CLI::Validator unsigned_range(std::uint64_t min, std::uint64_t max);

// The same range as the config key `key` (a dotted path into `message`,
// e.g. "generations" of ExperimentConfig): a flag that overrides a key
// accepts exactly what the key accepts.
CLI::Validator range_of_key(const google::protobuf::Descriptor* message, std::string_view key);

// Adds --version ("PROGRAM 0.1.0") to `app`.
void add_version(CLI::App& app, const std::string& program);

// What to do with a parse error: help and --version print and give 0;
// anything else prints "PROGRAM: WHAT (see --help)" on stderr and gives 2.
int parse_error_exit(const CLI::App& app, const CLI::ParseError& e, const std::string& program);

}  // namespace sinew::cli
