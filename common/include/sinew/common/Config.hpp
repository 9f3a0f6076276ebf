#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sinew/v1/config.pb.h"

namespace YAML {
class Node;
}
namespace google::protobuf {
class Message;
}

namespace sinew {

using v1::ExperimentConfig;

// YAML <-> protobuf through reflection: the proto config messages are the
// schema. Every failure throws ConfigError with one line that names the
// source and the key path, e.g.
//   "quick.yaml: ga.crossover_rate: 1.5 is above the maximum 1".

// Fills `msg` from a YAML mapping. Unknown keys, wrong types and values that
// do not fit the field are errors. `where` prefixes messages (a file name).
void yaml_to_message(const YAML::Node& node, google::protobuf::Message& msg,
                     const std::string& where);

// The YAML document in `file`. ConfigError "FILE: cannot open the KIND file"
// (KIND: config, plan, ...), "FILE: line N: what" on a syntax error, or if
// the file is a directory, is empty, or gives a key twice in one mapping.
YAML::Node load_yaml_file(const std::filesystem::path& file, const std::string& kind);

// Checks every set numeric field against its (range_min)/(range_max) options.
void validate_ranges(const google::protobuf::Message& msg, const std::string& where);

// Sets every unset singular field to its default, recursively, so that the
// message printed shows every value in force. Unset oneofs stay unset.
void materialize_defaults(google::protobuf::Message& msg);

// Clears every singular field that holds its default value, recursively
// (the undoing of materialize_defaults), keeping which sub-messages and
// oneof members are set: what is left is what differs from the schema's
// defaults, so a key added later with a default does not change it.
void clear_defaults(google::protobuf::Message& msg);

// YAML text of a message: every set field, numbers in shortest round-trip
// form, so that parsing the text gives back an identical message.
std::string message_to_yaml(const google::protobuf::Message& msg);

// A dotted-path override such as "ga.population=50", applied to the YAML
// before conversion, so it is checked exactly like a key in the file.
struct ConfigOverride {
  std::string path;
  std::string value;
  std::string source = "--set";  // where it came from, for errors: "--set PATH: unknown key"
};
// Parses "a.b.c=value"; throws ConfigError if there is no '='.
ConfigOverride parse_override(const std::string& text);

// Loads, checks and resolves an experiment: parses YAML, applies overrides,
// fills defaults (including the default robot and controller), checks ranges
// and cross-field rules. The result is what a run saves as its config.
ExperimentConfig load_experiment(const std::filesystem::path& file,
                                 const std::vector<ConfigOverride>& overrides = {});
ExperimentConfig parse_experiment(const std::string& yaml_text, const std::string& where,
                                  const std::vector<ConfigOverride>& overrides = {});

// The same resolution and checks for a message built in code (tests, tools).
void resolve_experiment(ExperimentConfig& config, const std::string& where);

}  // namespace sinew

namespace sinew {

// A Markdown table of every config key of `ExperimentConfig`: dotted path,
// type, default, range, unit and help, from the schema itself. The docs'
// configuration reference is this text (`sinew keys`).
std::string config_reference_markdown();

}  // namespace sinew
