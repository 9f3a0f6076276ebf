// Loading an experiment: the file's YAML, the overrides applied to it, the
// message filled from it (ConfigYaml.cpp), then resolved and checked
// (ConfigRules.cpp).

#include "sinew/common/Config.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <sstream>

#include "ConfigInternal.hpp"
#include "sinew/common/Error.hpp"

namespace sinew {

using namespace config_internal;

namespace {

YAML::Node parse_yaml(const std::string& text, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  check_duplicate_keys(root, where, "");
  return root;
}

std::string read_file_text(const std::filesystem::path& file, const std::string& kind) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw ConfigError(file.string() + ": is a directory, not a " + kind + " file");
  std::ifstream in(file);
  if (!in)
    throw ConfigError(file.string() + ": cannot open the " + kind + " file");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

ExperimentConfig experiment_from_yaml(YAML::Node root, const std::string& where,
                                      const std::vector<ConfigOverride>& overrides) {
  if (!root || root.IsNull())
    root = YAML::Node(YAML::NodeType::Map);
  for (const auto& o : overrides) {
    try {
      apply_override(root, o);
    } catch (const YAML::Exception& e) {
      throw ConfigError(o.source + " " + o.path + ": " + e.msg);
    }
  }
  ExperimentConfig config;
  fill(root, config, where, "");
  resolve_experiment(config, where);
  return config;
}

}  // namespace

YAML::Node load_yaml_file(const std::filesystem::path& file, const std::string& kind) {
  YAML::Node root = parse_yaml(read_file_text(file, kind), file.string());
  if (!root || root.IsNull()) {
    // Most likely the wrong file, or one cut short: running the defaults
    // (100 x 100) instead would be a surprise.
    throw ConfigError(file.string() + ": the " + kind +
                      " file is empty; write {} to take every default");
  }
  return root;
}

ExperimentConfig parse_experiment(const std::string& yaml_text, const std::string& where,
                                  const std::vector<ConfigOverride>& overrides) {
  return experiment_from_yaml(parse_yaml(yaml_text, where), where, overrides);
}

ExperimentConfig load_experiment(const std::filesystem::path& file,
                                 const std::vector<ConfigOverride>& overrides) {
  return experiment_from_yaml(load_yaml_file(file, "config"), file.string(), overrides);
}

}  // namespace sinew
