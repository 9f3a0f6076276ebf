#pragma once

// The sinew command line (app/): one file per command. Each add_*_command
// adds its subcommand and its options to the program; when that
// subcommand is the one parsed, `action` is set to run it. main.cpp runs
// the action and turns what it throws into one line and an exit code.

#include <CLI/CLI.hpp>
#include <functional>

namespace sinew::app {

using Action = std::function<int()>;

void add_run_command(CLI::App& app, Action& action);         // RunCommand.cpp
void add_experiment_command(CLI::App& app, Action& action);  // ExperimentCommand.cpp
void add_config_commands(CLI::App& app, Action& action);     // ConfigCommands.cpp: config, keys
void add_keygen_command(CLI::App& app, Action& action);      // KeygenCommand.cpp
void add_report_command(CLI::App& app, Action& action);      // ReportCommand.cpp
void add_analysis_commands(CLI::App& app, Action& action);   // AnalysisCommands.cpp: tails, fins
void add_help_command(CLI::App& app, Action& action);        // HelpCommand.cpp

}  // namespace sinew::app
