// sinew: runs experiments. `sinew run CONFIG` starts the master and, by
// default, one local worker process per core, and writes a run directory.
// Each command is a file of this folder (Commands.hpp).

#include <iostream>

#include "app/Commands.hpp"
#include "sinew/common/Cli.hpp"
#include "sinew/common/Error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sinew: distributed evolution of robot controllers (master)"};
  app.require_subcommand(1);
  sinew::cli::add_version(app, "sinew");
  sinew::app::Action action;
  sinew::app::add_run_command(app, action);
  sinew::app::add_config_commands(app, action);
  sinew::app::add_experiment_command(app, action);
  sinew::app::add_keygen_command(app, action);
  sinew::app::add_report_command(app, action);
  sinew::app::add_analysis_commands(app, action);
  sinew::app::add_help_command(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return sinew::cli::parse_error_exit(app, e, "sinew");
  }
  try {
    return action ? action() : 0;
  } catch (const sinew::ConfigError& e) {
    std::cerr << "sinew: " << e.what() << "\n";
    return sinew::kExitUsage;
  } catch (const sinew::Error& e) {
    std::cerr << "sinew: " << e.what() << "\n";
    return sinew::kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "sinew: internal error: " << e.what() << "\n";
    return sinew::kExitFailure;
  }
}
