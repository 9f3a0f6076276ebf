#pragma once

// Shared by the benchmark and the survey: the chapter 6 scenario and
// reproducible random genomes for it, and evolved-size NEAT genomes for the
// network controllers.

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

// A compiled scenario from an experiment config's text, with `overrides`.
v1::ScenarioConfig scenario_from_yaml(const std::string& yaml,
                                      const std::vector<std::string>& overrides = {});

// A compiled scenario from an experiment config file, with `overrides`.
v1::ScenarioConfig scenario_from_file(const std::string& file,
                                      const std::vector<std::string>& overrides = {});

// The compiled scenario's robot description; for a robot whose shape
// follows its genome (its row's genome_shape), its nominal shape.
v1::RobotDescription nominal_robot(const v1::ScenarioConfig& compiled);

// A genome for a network controller of the size evolution reaches (chapter 7
// champions: about 1,000 links): the seed genome of the scenario's network
// shape with weights uniform in +-weight, `hidden` neurons each splitting a
// random link, then random links (recurrent ones too) up to `links` in all;
// plus DMM genes as random_genome draws them (sc, ic). Valid per
// neat::validate (throws sinew::Error otherwise).
v1::Genome random_network_genome(const v1::ScenarioConfig& compiled, int hidden, int links,
                                 double weight, std::uint64_t seed);

}  // namespace sinew::bench
