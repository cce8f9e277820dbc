#pragma once
// Figures: a gnuplot script is written next to the CSV it plots and run with the pngcairo terminal,
// so every PNG can be regenerated (and edited) from the files beside it. gnuplot runs without a
// shell, in the figure's directory, with the script's relative name as its argument (docs/security.md).
#include <filesystem>
#include <string>

namespace relsafe::cli {

/// True when a gnuplot executable is in one of the absolute directories of PATH.
bool gnuplot_available();

/// Writes `dir/name.gp` (prefixed with the terminal setup for `name.png`) and runs gnuplot in `dir`
/// (killed after two minutes). Returns false (and leaves the script, and gnuplot's messages in
/// `name.gp.log`) if gnuplot is missing or fails.
bool render_gnuplot(const std::filesystem::path& dir, const std::string& name, const std::string& body,
                    int width = 900, int height = 700);

/// Quotes a string for a gnuplot double-quoted literal.
std::string gp_quote(const std::string& s);

}  // namespace relsafe::cli
