#pragma once
// Each subcommand lives in its own file and registers itself here: it declares its options on the
// app and returns the action to run when it was the one parsed. main.cpp only dispatches.
#include <CLI/CLI.hpp>

#include <exception>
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
Command add_synth_log_command(CLI::App& app);      // see synth_log_command.cpp
Command add_consistency_command(CLI::App& app);    // see consistency_command.cpp (docs/trust.md)
Command add_observability_command(CLI::App& app);  // verify layer, see observability_command.cpp
Command add_falsify_command(CLI::App& app);        // verify layer, see falsify_command.cpp
Command add_counterexample_command(CLI::App& app);
Command add_certify_command(CLI::App& app);  // certify layer, see certify_command.cpp
Command add_sweep_command(CLI::App& app);    // certify layer, see sweep_command.cpp (docs/sweep.md)
Command add_sweep_merge_command(CLI::App& app);
Command add_check_proof_command(CLI::App& app);  // proofcheck, see check_proof_command.cpp

/// Sets up the top-level app (version flag, one subcommand required) and registers every command. Parsing
/// the app runs nothing: main.cpp then runs the parsed command (and the CLI fuzz target only parses).
std::vector<Command> set_up_app(CLI::App& app);

/// Exit statuses (docs/security.md). 1 is a verdict (`certify`: some claim falsified), never a failure.
inline constexpr int kBadInputStatus = 2;
inline constexpr int kInternalErrorStatus = 70;  ///< EX_SOFTWARE of sysexits.h

/// Prints why a command failed and returns the status to exit with: `relsafe: error: ...` and 2 for bad input
/// (InputError: the file or option, the key and what was expected); `relsafe: internal error: ...` and 70 for
/// anything else — a failed invariant, or an I/O error after the input was validated — so that a CI gate can
/// tell a broken run from a falsified claim.
int report_failure(const std::exception& e);

}  // namespace relsafe::cli
