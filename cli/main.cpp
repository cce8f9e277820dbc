// relsafe: the command-line tool. Parses arguments and dispatches to the library; holds no math.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <vector>

#include "commands.hpp"
#include "interrupt.hpp"
#include "relsafe/sim/input_error.hpp"

namespace {
constexpr int kInternalErrorStatus = 70;
}  // namespace

int main(int argc, char** argv) {
  relsafe::cli::install_interrupt_handlers();  // before any thread starts (see interrupt.cpp)
  CLI::App app{"relsafe — safety filters and their verification for robots under relative state estimation"};
  const std::vector<relsafe::cli::Command> commands = relsafe::cli::set_up_app(app);

  // CLI11 reports an unknown first word as a missing subcommand; name it instead.
  if (argc > 1 && argv[1][0] != '-' &&
      std::none_of(commands.begin(), commands.end(), [&](const auto& c) { return c.app->check_name(argv[1]); })) {
    std::vector<std::string> names;
    for (const auto& c : commands) names.push_back(c.app->get_name());
    std::sort(names.begin(), names.end());
    fmt::print(stderr, "relsafe: error: unknown command '{}'; expected one of: {}\n", argv[1], fmt::join(names, ", "));
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    for (const auto& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const relsafe::InputError& e) {
    fmt::print(stderr, "relsafe: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    // Not the input's fault: a failed invariant or an I/O error after validation. Its own status, so that a
    // CI gate can tell it from "falsified" (1): EX_SOFTWARE of sysexits.h (docs/security.md).
    fmt::print(stderr, "relsafe: internal error: {}\n", e.what());
    return kInternalErrorStatus;
  }
  return 0;
}
