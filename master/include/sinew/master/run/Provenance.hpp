#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>

#include "sinew/v1/checkpoint.pb.h"
#include "sinew/v1/wire.pb.h"

namespace sinew::master {

// Where a run's results came from, kept so that a worker proven to have lied
// (dispatch.verify_fraction; docs/reliability.md, "A liar undone") can be
// undone: the run goes back to the first generation the liar gave a result
// to and goes on from there without it, reusing the results of the others.
//
// For each worker (a result's source, as the pool names it; 0 is none) it
// keeps the first generation that worker gave a result to, and the run's
// state before that generation (at most kMaxPoints states: beyond, a worker
// goes back to the nearest earlier one kept, which costs more evaluations and
// changes nothing else). Results are kept by genome, seed and task kind (at
// most kMaxResults, the oldest generations' dropped first), so that the
// generations redone reuse every one the run still has of honest workers.
//
// A run's own bookkeeping: pure, no clock, no socket.
class Provenance {
 public:
  static constexpr std::size_t kMaxPoints = 32;
  static constexpr std::size_t kMaxResults = 200000;

  // A result kept for reuse, with the worker that gave it.
  struct Kept {
    v1::Result result;
    std::uint64_t source = 0;
  };

  // The run's state before a generation: its checkpoint, or none for the
  // run's start (generation 0, from its config and seed alone).
  using State = std::optional<v1::RunCheckpoint>;

  // The results of generation `generation` came from `sources` (0: none
  // known). `state_before` is the run's state before that generation
  // (nullptr: the run's start), kept if a source gives its first result here.
  void note_sources(std::uint32_t generation, std::span<const std::uint64_t> sources,
                    const v1::RunCheckpoint* state_before);
  // Keeps `result`, which `source` gave for `task` in `generation`.
  void keep(std::uint32_t generation, const v1::Task& task, const v1::Result& result,
            std::uint64_t source);
  // A result kept for `task` (its genome, seed and kind), if any.
  const Kept* find(const v1::Task& task) const;

  // `source` lied: its results are forgotten. The generation the run must
  // go back to, if it gave a result to this run.
  std::optional<std::uint32_t> forget_liar(std::uint64_t source);
  bool is_liar(std::uint64_t source) const { return liars_.contains(source); }

  // The nearest state kept at or before `generation`: its generation and
  // the state. Throws sinew::Error if none is (a programming error).
  std::pair<std::uint32_t, State> point_at_or_before(std::uint32_t generation) const;
  // The run went back to generation `generation`: what the generations
  // after it held (states, first results) belonged to another history.
  void went_back_to(std::uint32_t generation);

  std::size_t results_kept() const { return kept_.size(); }

 private:
  static std::string key(const v1::Task& task);

  std::map<std::uint64_t, std::uint32_t> first_generation_;  // by source
  std::map<std::uint32_t, State> points_;                    // state before each generation
  std::unordered_map<std::string, Kept> kept_;
  std::deque<std::pair<std::uint32_t, std::string>> order_;  // kept_'s keys, oldest first
  std::set<std::uint64_t> liars_;
};

}  // namespace sinew::master
