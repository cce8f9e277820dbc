#include "plot.hpp"

#include <fmt/format.h>

#include <cstdlib>

#include "output_dir.hpp"

namespace relsafe::cli {

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

std::string gp_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

bool render_gnuplot(const std::filesystem::path& dir, const std::string& name, const std::string& body, int width,
                    int height) {
  const std::string script = fmt::format(
      "# Regenerate with: gnuplot {0}.gp\n"
      "set terminal pngcairo size {1},{2} enhanced font 'DejaVu Sans,11'\n"
      "set output '{0}.png'\n"
      "set datafile separator ','\n"
      "set grid\n{3}\n",
      name, width, height, body);
  write_file_atomic(dir / (name + ".gp"), script);
  if (!gnuplot_available()) return false;
  const std::string cmd = fmt::format("cd {} && gnuplot {}.gp >/dev/null 2>{}.gp.log", gp_quote(dir.string()),
                                      name, name);
  const bool ok = std::system(cmd.c_str()) == 0 && std::filesystem::exists(dir / (name + ".png"));
  if (ok) std::filesystem::remove(dir / (name + ".gp.log"));
  return ok;
}

}  // namespace relsafe::cli
