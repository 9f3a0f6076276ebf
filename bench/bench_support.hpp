#pragma once

// Shared by the benchmark and the survey: the chapter 6 scenario and
// reproducible random genomes for it.

#include <cstdint>
#include <string>
#include <vector>

#include "sinew/common/Config.hpp"
#include "sinew/v1/wire.pb.h"

namespace sinew::bench {

// The default experiment (chapter 6 quadruped, DMM) with `overrides`
// ("scenario.timestep=0.01"), compiled for the worker.
v1::ScenarioConfig chapter6_scenario(const std::vector<std::string>& overrides = {});

// A genome drawn as the GA's first generation draws it: genes uniform in
// their bounds, or at their initial value where the layout gives one
// (theta), unless random_theta.
v1::Genome random_genome(const v1::ScenarioConfig& compiled, std::uint64_t seed,
                         bool random_theta = false);

}  // namespace sinew::bench
