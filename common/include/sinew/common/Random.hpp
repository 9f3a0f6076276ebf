#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace sinew {

// splitmix64's finaliser: a bijective 64-bit mixer. Counter-based seeds and
// hashes are built from it.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// xoshiro256** with distributions written out here rather than taken from
// <random>, whose distributions differ between standard libraries. Its whole
// state (including the cached normal deviate) saves and restores exactly, so
// a resumed run draws the same numbers as one that never stopped.
//
// Not thread-safe; give each thread its own.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  void reseed(std::uint64_t seed);

  std::uint64_t next_u64();
  // Uniform in [0, 1), 53 random bits.
  double uniform();
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n); n must be > 0. Unbiased (Lemire's method).
  std::uint64_t below(std::uint64_t n);
  // True with probability p.
  bool chance(double p) { return uniform() < p; }
  // Standard normal deviate (Marsaglia's polar method).
  double normal();
  double normal(double mean, double sd) { return mean + sd * normal(); }

  // Exact state, as text for checkpoints ("s0 s1 s2 s3 has_spare spare_bits").
  std::string state() const;
  // Restores a state() string; throws sinew::Error if it is malformed.
  void set_state(const std::string& text);

  bool operator==(const Rng& other) const = default;

 private:
  std::array<std::uint64_t, 4> s_{};
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace sinew
