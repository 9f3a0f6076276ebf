#pragma once

#include <cstdint>
#include <memory>
#include <unordered_map>

#include "sinew/common/Scenario.hpp"
#include "sinew/v1/config.pb.h"

namespace sinew::worker {

class CompiledScenario;

// A compiled scenario and the test-only switches that came with it.
struct CachedScenario {
  std::shared_ptr<const CompiledScenario> compiled;
  v1::FaultInjectionConfig faults;
  std::uint64_t session = 0;  // the last master session that used it
};

// Compiled scenarios by hash. The master sends a scenario to a session only
// with the first task of it that the session gets, so the worker must keep
// every scenario of the current session: a study's runs share one pool, and
// their tasks arrive interleaved. Entries outlive their session (the next
// session's first task of a scenario skips the compile), but only those of
// the current session are sure to be needed: when the cache is full, the
// others go; when all of them belong to the current session, a new one is
// refused (an internal error the master charges to this worker).
//
// Used by the evaluation thread alone.
class ScenarioCache {
 public:
  // The scenario, marked as used by `session`; nullptr if unknown.
  const CachedScenario* find(std::uint64_t hash, std::uint64_t session);
  // Throws Error when kMaxWorkerScenarios of `session` are held already.
  const CachedScenario* put(std::uint64_t hash, CachedScenario s, std::uint64_t session);

 private:
  std::unordered_map<std::uint64_t, CachedScenario> entries_;
};

}  // namespace sinew::worker
