#pragma once

// sinew-neat-bench's studies (docs/neat.md, "The study file"): a YAML file
// of v1::BenchmarkStudies, each study an experiment config of a benchmark
// task with `sinew run --set` overrides, run over many seeds.

#include <filesystem>
#include <string>
#include <vector>

#include "sinew/common/Config.hpp"
#include "sinew/v1/config.pb.h"

namespace sinew::master {

// The studies of a study file, in its order, every default filled in.
// Throws ConfigError naming the file and the key if the file is missing or
// wrong: an unknown key, a study without a name or config, a name used
// twice, an override that is not KEY=VALUE.
std::vector<v1::BenchmarkStudy> load_benchmark_studies(const std::filesystem::path& file);

// The studies marked `default: true`, by name: what sinew-neat-bench runs
// when given none.
std::vector<std::string> default_benchmark_studies(const std::vector<v1::BenchmarkStudy>& studies);

// The study of that name; ConfigError "unknown study 'NAME' (see --list)".
const v1::BenchmarkStudy& find_benchmark_study(const std::vector<v1::BenchmarkStudy>& studies,
                                               const std::string& name);

// The experiment every run of the study is, seed aside: its config
// (relative to the study file) loaded with its `set` overrides and then
// `extra` (the command line's), as `sinew run CONFIG --set ...` loads it,
// and a run stops at its first solver. Throws ConfigError naming the study
// if the config or an override is wrong, or the config is not of a
// benchmark task.
v1::ExperimentConfig benchmark_experiment(const std::filesystem::path& study_file,
                                          const v1::BenchmarkStudy& study,
                                          const std::vector<ConfigOverride>& extra = {});

}  // namespace sinew::master
