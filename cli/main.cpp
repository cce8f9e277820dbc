// relsafe: the command-line tool. Parses arguments and dispatches to the library (commands.cpp); holds no math.
#include "command_line.hpp"

int main(int argc, char** argv) { return relsafe::cli::run_command_line(argc, argv); }
