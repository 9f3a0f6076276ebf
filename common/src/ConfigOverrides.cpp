// Overrides (--set, plan entries) applied to the YAML before conversion,
// and the did-you-mean of unknown keys.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <vector>

#include "ConfigInternal.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"

namespace sinew {

using namespace config_internal;

namespace {

// Edit distance (insertions, deletions, substitutions) between two keys.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

namespace config_internal {

// "unknown key", with the nearest key of `message` when one is close enough
// to be a slip of the fingers: "unknown key; did you mean ga.population?".
std::string unknown_key(const pb::Descriptor& message, const std::string& path,
                        const std::string& key) {
  const FD* nearest = nullptr;
  std::size_t best = std::max<std::size_t>(1, key.size() / 3) + 1;
  for (int i = 0; i < message.field_count(); ++i) {
    const std::size_t d = edit_distance(key, message.field(i)->name());
    if (d < best) {
      best = d;
      nearest = message.field(i);
    }
  }
  return nearest == nullptr ? "unknown key"
                            : "unknown key; did you mean " + join(path, nearest->name()) + "?";
}

// Applies an override to the YAML before conversion, walking the schema
// beside it: a misspelt key is blamed on the flag (or plan entry) it came
// from, and the override wins over everything in the file, so setting one
// member of a oneof (neat.population in a ga file, robot.hexapod where the
// file has a quadruped) drops the file's other member.
void apply_override(YAML::Node& root, const ConfigOverride& o) {
  const pb::Descriptor* message = ExperimentConfig::descriptor();
  YAML::Node node = root;
  std::string path;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = o.path.find('.', start);
    const std::string key = o.path.substr(start, dot == std::string::npos ? dot : dot - start);
    if (key.empty())
      throw ConfigError(o.source + " " + o.path + ": empty key in path");
    const FD* field = message->FindFieldByName(key);
    if (field == nullptr)
      throw ConfigError(o.source + " " + o.path + ": " + unknown_key(*message, path, key));
    path = join(path, key);
    if (const auto* oneof = field->containing_oneof()) {
      for (int i = 0; i < oneof->field_count(); ++i) {
        if (oneof->field(i) != field)
          node.remove(oneof->field(i)->name());
      }
    }
    if (dot == std::string::npos) {
      node[key] = YAML::Load(o.value);
      return;
    }
    if (field->cpp_type() != FD::CPPTYPE_MESSAGE || field->is_repeated())
      throw ConfigError(o.source + " " + o.path + ": '" + path + "' is not a section");
    if (!node[key] || node[key].IsNull())
      node[key] = YAML::Node(YAML::NodeType::Map);
    if (!node[key].IsMap())
      throw ConfigError(o.source + " " + o.path + ": '" + path + "' is not a section");
    node.reset(node[key]);
    message = field->message_type();
    start = dot + 1;
  }
}

}  // namespace config_internal

ConfigOverride parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set '" + text + "': expected KEY=VALUE, e.g. ga.population=50");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

}  // namespace sinew
