// relsafe: the command-line tool. Parses arguments and dispatches to the library; holds no math.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <vector>

#include "commands.hpp"
#include "interrupt.hpp"
#include "relsafe/sim/input_text.hpp"

int main(int argc, char** argv) {
  relsafe::cli::install_interrupt_handlers();  // before any thread starts (see interrupt.cpp)
  CLI::App app{"relsafe — safety filters and their verification for robots under relative state estimation"};
  const std::vector<relsafe::cli::Command> commands = relsafe::cli::set_up_app(app);

  // Every argument is text that may reach a JSON output or a message: refuse what is not UTF-8 before any work.
  try {
    for (int i = 1; i < argc; ++i) relsafe::require_utf8(argv[i], fmt::format("command line (argument {})", i));
  } catch (const std::exception& e) {
    return relsafe::cli::report_failure(e);
  }

  // CLI11 reports an unknown first word as a missing subcommand; name it instead.
  if (argc > 1 && argv[1][0] != '-' &&
      std::none_of(commands.begin(), commands.end(), [&](const auto& c) { return c.app->check_name(argv[1]); })) {
    std::vector<std::string> names;
    for (const auto& c : commands) names.push_back(c.app->get_name());
    std::sort(names.begin(), names.end());
    fmt::print(stderr, "relsafe: error: unknown command '{}'; expected one of: {}\n", argv[1], fmt::join(names, ", "));
    return relsafe::cli::kBadInputStatus;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : relsafe::cli::kBadInputStatus;
  }

  try {
    for (const auto& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const std::exception& e) {
    return relsafe::cli::report_failure(e);
  }
  return 0;
}
