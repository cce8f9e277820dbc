#include "commands.hpp"

#include <fmt/format.h>

#include <cstdio>

#include "relsafe/sim/input_error.hpp"
#include "relsafe/version.hpp"

namespace relsafe::cli {

std::vector<Command> set_up_app(CLI::App& app) {
  app.set_version_flag("--version", std::string(kVersion));
  app.require_subcommand(1);
  std::vector<Command> commands;
  commands.push_back(add_certify_command(app));
  commands.push_back(add_check_proof_command(app));
  commands.push_back(add_sweep_command(app));
  commands.push_back(add_sweep_merge_command(app));
  commands.push_back(add_simulate_command(app));
  commands.push_back(add_replay_command(app));
  commands.push_back(add_synth_log_command(app));
  commands.push_back(add_consistency_command(app));
  commands.push_back(add_observability_command(app));
  commands.push_back(add_falsify_command(app));
  commands.push_back(add_counterexample_command(app));
  return commands;
}

int report_failure(const std::exception& e) {
  if (dynamic_cast<const InputError*>(&e) != nullptr) {
    fmt::print(stderr, "relsafe: error: {}\n", e.what());
    return kBadInputStatus;
  }
  fmt::print(stderr, "relsafe: internal error: {}\n", e.what());
  return kInternalErrorStatus;
}

}  // namespace relsafe::cli
