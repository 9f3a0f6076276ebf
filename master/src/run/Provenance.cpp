#include "sinew/master/run/Provenance.hpp"

#include <algorithm>

#include "sinew/common/Error.hpp"
#include "sinew/common/Scenario.hpp"

namespace sinew::master {

void Provenance::note_sources(std::uint32_t generation, std::span<const std::uint64_t> sources,
                              const v1::RunCheckpoint* state_before) {
  for (const std::uint64_t source : sources) {
    if (source == 0 || liars_.contains(source) || first_generation_.contains(source))
      continue;
    first_generation_[source] = generation;
    if (points_.contains(generation))
      continue;
    if (points_.size() >= kMaxPoints) {
      // Full: drop the latest point before this one (never the first), so
      // workers that began there go back a little further instead.
      auto latest = std::prev(points_.end());
      if (latest != points_.begin())
        points_.erase(latest);
    }
    points_[generation] = state_before != nullptr ? State(*state_before) : State();
  }
}

std::string Provenance::key(const v1::Task& task) {
  const std::string genome = task.genome().SerializeAsString();
  std::string k(sizeof(std::uint64_t) * 3 + 1, '\0');
  const std::uint64_t parts[3] = {fnv1a(genome), fnv1a(std::to_string(genome.size()) + genome),
                                  task.seed()};
  std::copy_n(reinterpret_cast<const char*>(parts), sizeof parts, k.data());
  k.back() = task.solve_test() ? 's' : 'e';
  return k;
}

void Provenance::keep(std::uint32_t generation, const v1::Task& task, const v1::Result& result,
                      std::uint64_t source) {
  if (source == 0 || liars_.contains(source) || result.outcome() == v1::OUTCOME_FAILED)
    return;
  std::string k = key(task);
  if (kept_.contains(k))
    return;
  while (kept_.size() >= kMaxResults && !order_.empty()) {
    kept_.erase(order_.front().second);
    order_.pop_front();
  }
  kept_.emplace(k, Kept{result, source});
  order_.emplace_back(generation, std::move(k));
}

const Provenance::Kept* Provenance::find(const v1::Task& task) const {
  if (kept_.empty())
    return nullptr;
  auto it = kept_.find(key(task));
  return it == kept_.end() ? nullptr : &it->second;
}

std::optional<std::uint32_t> Provenance::forget_liar(std::uint64_t source) {
  if (source == 0)
    return std::nullopt;
  liars_.insert(source);
  std::erase_if(kept_, [source](const auto& entry) { return entry.second.source == source; });
  std::erase_if(order_, [this](const auto& entry) { return !kept_.contains(entry.second); });
  auto it = first_generation_.find(source);
  if (it == first_generation_.end())
    return std::nullopt;
  const std::uint32_t generation = it->second;
  first_generation_.erase(it);
  return generation;
}

std::pair<std::uint32_t, Provenance::State> Provenance::point_at_or_before(
    std::uint32_t generation) const {
  auto it = points_.upper_bound(generation);
  if (it == points_.begin())
    throw Error("no state of the run is kept at or before generation " +
                std::to_string(generation));
  --it;
  return {it->first, it->second};
}

void Provenance::went_back_to(std::uint32_t generation) {
  points_.erase(points_.upper_bound(generation), points_.end());
  std::erase_if(first_generation_,
                [generation](const auto& entry) { return entry.second > generation; });
}

}  // namespace sinew::master
