#pragma once

// Private to common/src/Config*.cpp: the helpers the config's files share.
// Config.cpp loads (file, YAML, overrides, message, rules); ConfigYaml.cpp
// is the proto-YAML reflection; ConfigOverrides.cpp the --set overrides and
// the did-you-mean of unknown keys; ConfigRules.cpp Sinew's cross-field
// rules; ConfigReference.cpp the key reference (`sinew keys`).

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <string>

#include "sinew/common/Config.hpp"

namespace sinew::config_internal {

namespace pb = google::protobuf;
using FD = pb::FieldDescriptor;

// Throws ConfigError "WHERE: PATH: WHAT" (each part only if not empty).
[[noreturn]] void fail(const std::string& where, const std::string& path, const std::string& what);

// "path.key", or "key" at the root.
std::string join(const std::string& path, const std::string& key);

// A number in shortest round-trip form.
std::string format_number(double v);

// "unknown key", with the nearest key of `message` when one is close enough
// to be a slip of the fingers: "unknown key; did you mean ga.population?".
std::string unknown_key(const pb::Descriptor& message, const std::string& path,
                        const std::string& key);

// Fills `msg` from the YAML mapping `node` at `path` (ConfigYaml.cpp).
void fill(const YAML::Node& node, pb::Message& msg, const std::string& where,
          const std::string& path);

// Refuses a key given twice in one mapping, naming both lines.
void check_duplicate_keys(const YAML::Node& node, const std::string& where,
                          const std::string& path);

// Applies an override to the YAML before conversion (ConfigOverrides.cpp).
void apply_override(YAML::Node& root, const ConfigOverride& o);

}  // namespace sinew::config_internal
