#pragma once
// Figures: a gnuplot script is written next to the CSV it plots and run with the pngcairo terminal,
// so every PNG can be regenerated (and edited) from the files beside it. gnuplot runs without a
// shell, in the figure's directory, with the script's relative name as its argument (docs/security.md).
#include <filesystem>
#include <string>
#include <string_view>

namespace relsafe::cli {

/// True when a gnuplot executable is in one of the absolute directories of PATH.
bool gnuplot_available();

/// Writes `dir/name.gp` (prefixed with the terminal setup for `name.png`) and runs gnuplot in `dir`
/// (killed after two minutes). Returns false (and leaves the script, and gnuplot's messages in
/// `name.gp.log`) if gnuplot is missing or fails.
bool render_gnuplot(const std::filesystem::path& dir, const std::string& name, const std::string& body, int width = 900,
                    int height = 700);

/// `s` as a gnuplot single-quoted string literal, the only form in which gnuplot substitutes
/// nothing (no `command` backquotes, no @macros): ' is doubled, control characters become spaces
/// so the string cannot end the command. Text from the user goes into scripts only through this,
/// and titles or keys holding it are set `noenhanced` so that ^ _ @ { } & ~ print as written.
std::string gp_quote(std::string_view s);

}  // namespace relsafe::cli
