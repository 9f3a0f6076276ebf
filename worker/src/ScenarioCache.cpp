#include "ScenarioCache.hpp"

#include <spdlog/spdlog.h>

#include <string>

#include "sinew/common/Error.hpp"
#include "sinew/worker/Simulation.hpp"
#include "sinew/worker/WorkerLoop.hpp"

namespace sinew::worker {

const CachedScenario* ScenarioCache::find(std::uint64_t hash, std::uint64_t session) {
  auto it = entries_.find(hash);
  if (it == entries_.end())
    return nullptr;
  it->second.session = session;
  return &it->second;
}

const CachedScenario* ScenarioCache::put(std::uint64_t hash, CachedScenario s,
                                         std::uint64_t session) {
  if (entries_.size() >= kMaxWorkerScenarios)
    std::erase_if(entries_, [&](const auto& entry) { return entry.second.session != session; });
  if (entries_.size() >= kMaxWorkerScenarios) {
    const std::string why = "this worker already holds " + std::to_string(entries_.size()) +
                            " scenarios for this master session (its limit); scenario " +
                            std::to_string(hash) + " refused";
    spdlog::error("{}", why);
    throw Error(why);
  }
  s.session = session;
  return &(entries_[hash] = std::move(s));
}

}  // namespace sinew::worker
