// Fuzz target of the command line: every command registered, the arguments parsed and validated, nothing
// run (fuzz_targets.hpp).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "commands.hpp"
#include "fuzz_targets.hpp"
#include "relsafe/sim/input_error.hpp"

namespace relsafe::fuzz {

int cli(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> args;
  for (std::size_t start = 0; start <= text.size() && args.size() < 64;) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    args.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  CLI::App app{"relsafe"};
  const std::vector<cli::Command> commands = cli::set_up_app(app);
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last first
  try {
    app.parse(args);
  } catch (const CLI::ParseError&) {
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace relsafe::fuzz
