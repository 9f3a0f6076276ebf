#pragma once

#include <stdexcept>
#include <string>

namespace sinew {

// An error fit for the user: one line that names what is wrong (the config
// key, the file, the peer). Command-line front ends print what() and exit
// with kExitUsage or kExitFailure. Hot paths never throw.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input from the user: an unknown key, a wrong type, a value out of
// range, a missing file.
class ConfigError : public Error {
 public:
  using Error::Error;
};

inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

}  // namespace sinew
