#pragma once

// Small helpers the Ledger's files share (dispatch/ledger/*.cpp).

#include <algorithm>
#include <cstdint>
#include <vector>

namespace sinew::master::ledger {

// splitmix64's finaliser.
inline std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

inline bool contains(const std::vector<std::uint64_t>& serials, std::uint64_t serial) {
  return std::find(serials.begin(), serials.end(), serial) != serials.end();
}

inline std::vector<std::uint64_t> distinct(std::vector<std::uint64_t> serials) {
  std::sort(serials.begin(), serials.end());
  serials.erase(std::unique(serials.begin(), serials.end()), serials.end());
  return serials;
}

}  // namespace sinew::master::ledger
