// sinew help [COMMAND]: the help of the program or of one command.

#include <iostream>
#include <memory>

#include "app/Commands.hpp"
#include "sinew/common/Error.hpp"

namespace sinew::app {

void add_help_command(CLI::App& app, Action& action) {
  auto topic = std::make_shared<std::vector<std::string>>();
  auto* cmd = app.add_subcommand("help", "Print this help, or a command's: sinew help run");
  cmd->add_option("command", *topic, "The command to explain");
  cmd->final_callback([&action, &app, topic] {
    action = [&app, topic] {
      // app.help() would give the help of the command parsed: `help` itself.
      if (topic->empty()) {
        std::cout << app.get_formatter()->make_help(&app, "sinew", CLI::AppFormatMode::Normal);
        return 0;
      }
      for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
        if (sub->get_name() == topic->front()) {
          std::cout << sub->help("sinew");
          return 0;
        }
      }
      std::cerr << "sinew: help: no command '" << topic->front() << "' (see sinew --help)\n";
      return kExitUsage;
    };
  });
}

}  // namespace sinew::app
