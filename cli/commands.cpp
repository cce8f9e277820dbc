#include "commands.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "command_line.hpp"
#include "interrupt.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/input_text.hpp"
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

int run_command_line(int argc, char** argv) {
  install_interrupt_handlers();  // before any thread starts (see interrupt.cpp)
  CLI::App app{"relsafe — safety filters and their verification for robots under relative state estimation"};
  const std::vector<Command> commands = set_up_app(app);

  // Every argument is text that may reach a JSON output or a message: refuse what is not UTF-8 before any work.
  try {
    for (int i = 1; i < argc; ++i) require_utf8(argv[i], fmt::format("command line (argument {})", i));
  } catch (const std::exception& e) {
    return report_failure(e);
  }

  // CLI11 reports an unknown first word as a missing subcommand; name it instead.
  if (argc > 1 && argv[1][0] != '-' &&
      std::none_of(commands.begin(), commands.end(), [&](const auto& c) { return c.app->check_name(argv[1]); })) {
    std::vector<std::string> names;
    for (const auto& c : commands) names.push_back(c.app->get_name());
    std::sort(names.begin(), names.end());
    fmt::print(stderr, "relsafe: error: unknown command '{}'; expected one of: {}\n", argv[1], fmt::join(names, ", "));
    return kBadInputStatus;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kBadInputStatus;
  }

  try {
    for (const auto& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const std::exception& e) {
    return report_failure(e);
  }
  return 0;
}

}  // namespace relsafe::cli
