#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sinew/v1/config.pb.h"
#include "sinew/v1/wire.pb.h"
#include "sinew/worker/Simulation.hpp"

namespace sinew::worker {

// One evaluation outside a run, as sinew-eval and the Python module
// (python/, docs/python.md) make it: the config's scenario compiled as the
// master sends it to a worker (compile_scenario, then compile) and the
// genome evaluated by the worker's evaluate(). The seed is `seed` if given,
// else the champion's, else 0; a champion of a run with several trials and
// no `seed` is replayed trial by trial (the seeds the run gave them) and the
// result is their combination, as the run recorded it, which options.trace
// and options.recording cannot follow (the caller refuses them). Throws
// sinew::ConfigError if the scenario cannot be compiled.
v1::Result evaluate_one(const v1::ExperimentConfig& config, const v1::Genome& genome,
                        const v1::ChampionRecord* champion, std::optional<std::uint64_t> seed,
                        const EvaluationOptions& options = {});

// The seed evaluate_one uses for one trial: `seed`, else the champion's,
// else 0.
std::uint64_t evaluation_seed_of(const v1::ChampionRecord* champion,
                                 std::optional<std::uint64_t> seed);

// Whether evaluate_one replays every trial of the champion (and so cannot
// fill a trace or a recording).
bool replays_all_trials(const v1::ExperimentConfig& config, const v1::ChampionRecord* champion,
                        std::optional<std::uint64_t> seed);

// An evaluation's trace as named columns, one value per step, in the order
// and with the names of `sinew-eval --trace`'s CSV: time, torso_x/y/z,
// torso_up, joint_gap, contacts, touch_i, target_i, angle_i, input_i.
// `integer` columns (contacts, touch_i) hold whole numbers.
struct TraceColumn {
  std::string name;
  bool integer = false;
  std::vector<double> values;
};
std::vector<TraceColumn> trace_columns(const EvaluationTrace& trace);

}  // namespace sinew::worker
