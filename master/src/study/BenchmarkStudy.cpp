#include "sinew/master/study/BenchmarkStudy.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <set>

#include "sinew/common/Error.hpp"

namespace sinew::master {

namespace fs = std::filesystem;

std::vector<v1::BenchmarkStudy> load_benchmark_studies(const fs::path& file) {
  const YAML::Node root = load_yaml_file(file, "study");
  v1::BenchmarkStudies studies;
  const std::string where = file.string();
  yaml_to_message(root, studies, where);
  materialize_defaults(studies);
  validate_ranges(studies, where);
  if (studies.studies_size() == 0)
    throw ConfigError(where + ": studies: a study file needs at least one study");
  std::set<std::string> names;
  for (int i = 0; i < studies.studies_size(); ++i) {
    const v1::BenchmarkStudy& s = studies.studies(i);
    const std::string p = where + ": studies[" + std::to_string(i) + "]";
    if (s.name().empty() || s.name().find_first_of(" \t") != std::string::npos ||
        s.name().starts_with("-")) {
      throw ConfigError(p + ".name: give each study a name without spaces, not starting with '-'");
    }
    if (!names.insert(s.name()).second)
      throw ConfigError(p + ".name: '" + s.name() + "' is used twice");
    if (s.config().empty())
      throw ConfigError(p + ".config: give the study's experiment config file");
    for (int k = 0; k < s.set_size(); ++k) {
      try {
        parse_override(s.set(k));
      } catch (const ConfigError& e) {
        throw ConfigError(p + ".set[" + std::to_string(k) + "]: " + e.what());
      }
    }
  }
  return {studies.studies().begin(), studies.studies().end()};
}

std::vector<std::string> default_benchmark_studies(const std::vector<v1::BenchmarkStudy>& studies) {
  std::vector<std::string> names;
  for (const v1::BenchmarkStudy& s : studies) {
    if (s.default_())
      names.push_back(s.name());
  }
  return names;
}

const v1::BenchmarkStudy& find_benchmark_study(const std::vector<v1::BenchmarkStudy>& studies,
                                               const std::string& name) {
  const auto it = std::find_if(studies.begin(), studies.end(),
                               [&](const v1::BenchmarkStudy& s) { return s.name() == name; });
  if (it == studies.end())
    throw ConfigError("unknown study '" + name + "' (see --list)");
  return *it;
}

v1::ExperimentConfig benchmark_experiment(const fs::path& study_file,
                                          const v1::BenchmarkStudy& study,
                                          const std::vector<ConfigOverride>& extra) {
  std::vector<ConfigOverride> sets;
  for (int k = 0; k < study.set_size(); ++k) {
    sets.push_back(parse_override(study.set(k)));
    sets.back().source = "set[" + std::to_string(k) + "]";
  }
  sets.insert(sets.end(), extra.begin(), extra.end());
  const fs::path config = study_file.parent_path() / study.config();
  v1::ExperimentConfig experiment;
  try {
    experiment = load_experiment(config, sets);
  } catch (const ConfigError& e) {
    throw ConfigError(study_file.string() + ": study " + study.name() + ": " + e.what());
  }
  if (!experiment.scenario().has_task())
    throw ConfigError(config.string() + ": not a benchmark task config");
  experiment.set_stop_when_solved(true);  // a run ends at its first solver
  return experiment;
}

}  // namespace sinew::master
