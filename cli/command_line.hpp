#pragma once
// The relsafe command line as a function of its arguments (commands.cpp), so that main.cpp is one call and
// compiles in a second: CLI11 and the command table are compiled once, in the library's batches.

namespace relsafe::cli {

/// Refuses arguments that are not UTF-8, parses them, runs the parsed command and returns the exit status
/// (report_failure in commands.hpp); installs the interrupt handlers first, before any thread starts.
int run_command_line(int argc, char** argv);

}  // namespace relsafe::cli
