#pragma once

#include <cstdint>

#include "sinew/common/Random.hpp"

namespace sinew {

// The evaluation seed of one trial of one individual: a counter-based hash of
// where it sits in the run, so it never depends on evaluation order, worker
// count or restarts (docs/architecture.md, "Determinism").
constexpr std::uint64_t evaluation_seed(std::uint64_t run_seed, std::uint32_t generation,
                                        std::uint32_t individual, std::uint32_t trial) {
  std::uint64_t h = mix64(run_seed ^ 0x5eed5eed5eed5eedULL);
  h = mix64(h ^ generation);
  h = mix64(h ^ individual);
  return mix64(h ^ trial);
}

// The seed of the master's evolutionary random stream for a run.
constexpr std::uint64_t evolution_seed(std::uint64_t run_seed) {
  return mix64(run_seed ^ 0xe401e401e401e401ULL);
}

// The seed of a run's calibration task (master/Calibration.hpp): a stream
// of its own, so calibrating draws nothing from the run's.
constexpr std::uint64_t calibration_seed(std::uint64_t run_seed) {
  return mix64(run_seed ^ 0xca11b8a7ca11b8a7ULL);
}

}  // namespace sinew
