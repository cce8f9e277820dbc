// relsafe: the command-line tool. Parses arguments and dispatches to the library; holds no math.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <vector>

#include "commands.hpp"
#include "relsafe/sim/input_error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"relsafe — safety filters and their verification for robots under relative state estimation"};
  const std::vector<relsafe::cli::Command> commands = relsafe::cli::set_up_app(app);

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
    fmt::print(stderr, "relsafe: failed: {}\n", e.what());
    return 1;
  }
  return 0;
}
