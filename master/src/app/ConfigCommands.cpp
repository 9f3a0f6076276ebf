// sinew config: a config checked and printed resolved; sinew keys: every key.

#include <iostream>
#include <memory>

#include "app/Commands.hpp"
#include "sinew/common/Config.hpp"

namespace sinew::app {
namespace {

struct ConfigArgs {
  std::string file;
  std::vector<std::string> sets;
};

int command_config(const ConfigArgs& a) {
  std::vector<ConfigOverride> overrides;
  for (const auto& s : a.sets)
    overrides.push_back(parse_override(s));
  std::cout << message_to_yaml(load_experiment(a.file, overrides));
  return 0;
}

}  // namespace

void add_config_commands(CLI::App& app, Action& action) {
  auto a = std::make_shared<ConfigArgs>();
  auto* cfg =
      app.add_subcommand("config", "Check a config and print it resolved, defaults filled in");
  cfg->add_option("config", a->file, "Experiment config (YAML)")->required();
  cfg->add_option("-s,--set", a->sets, "Override a config key: KEY=VALUE");
  cfg->final_callback([&action, a] { action = [a] { return command_config(*a); }; });

  auto* keys = app.add_subcommand(
      "keys", "Print every config key (type, default, range, unit, meaning) as Markdown");
  keys->final_callback([&action] {
    action = [] {
      std::cout << config_reference_markdown();
      return 0;
    };
  });
}

}  // namespace sinew::app
