#pragma once
// Each subcommand lives in its own file and registers itself here: it declares its options on the
// app and returns the action to run when it was the one parsed. main.cpp only dispatches.
#include <CLI/CLI.hpp>

#include <functional>
#include <vector>

namespace relsafe::cli {

using CommandAction = std::function<int()>;

struct Command {
  CLI::App* app = nullptr;
  CommandAction run;
};

Command add_simulate_command(CLI::App& app);
Command add_replay_command(CLI::App& app);
Command add_consistency_command(CLI::App& app);  // see consistency_command.cpp (docs/trust.md)
Command add_observability_command(CLI::App& app);  // verify layer, see observability_command.cpp
Command add_falsify_command(CLI::App& app);        // verify layer, see falsify_command.cpp
Command add_counterexample_command(CLI::App& app);
Command add_certify_command(CLI::App& app);        // certify layer, see certify_command.cpp

/// Sets up the top-level app (version flag, one subcommand required) and registers every command. Parsing
/// the app runs nothing: main.cpp then runs the parsed command (and the CLI fuzz target only parses).
std::vector<Command> set_up_app(CLI::App& app);

}  // namespace relsafe::cli
