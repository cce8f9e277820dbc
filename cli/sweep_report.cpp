#include "sweep_report.hpp"

#include <fmt/format.h>

#include "output_dir.hpp"
#include "plot.hpp"

namespace relsafe::cli {

using namespace relsafe::certify;

namespace {

/// Two panels over the pair of keys: the verdict (green proved, grey unknown, red falsified) and the margin.
std::string heatmap_gnuplot(const SweepHeatmap& h, const std::string& xkey, const std::string& ykey) {
  const std::string csv = gp_quote(h.stem + ".csv");
  std::string gp = "set datafile separator ','\nset multiplot layout 1,2\nset grid\nset key off\n";
  gp += fmt::format("set xlabel {} noenhanced\nset ylabel {} noenhanced\n", gp_quote(xkey), gp_quote(ykey));
  gp += "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n";
  gp += fmt::format("set title {} noenhanced\n", gp_quote(h.claim + ": green proved, grey unknown, red falsified"));
  gp += "set palette defined (0 'forest-green', 1 'gray60', 2 'red')\nset cbrange [0:2]\nunset colorbox\n";
  gp += fmt::format("plot {} using 1:2:3 every ::1 with points pt 5 ps 3 palette\n", csv);
  gp += fmt::format("set title {} noenhanced\n", gp_quote(h.claim + ": margin (empty where unknown)"));
  gp += "set palette defined (0 'dark-red', 0.5 'white', 1 'dark-blue')\nset autoscale cb\nset colorbox\n";
  gp += fmt::format("plot {} using 1:2:($4) every ::1 with points pt 5 ps 3 palette\n", csv);
  gp += "unset multiplot\n";
  return gp;
}

}  // namespace

void write_sweep_outputs(const std::filesystem::path& dir, const SweepSpec& spec,
                         const std::vector<std::string>& records, bool plots) {
  write_file_atomic(dir / "sweep.csv", sweep_csv(spec, records));
  write_file_atomic(dir / "sweep.json", sweep_json(spec, records).dump(2) + "\n");
  const std::vector<std::string> keys = sweep_keys(spec);
  std::vector<std::pair<std::string, std::string>> figures;
  for (const SweepHeatmap& h : sweep_heatmaps(spec, records)) {
    write_file_atomic(dir / "heatmaps" / (h.stem + ".csv"), h.csv);
    if (plots && render_gnuplot(dir / "heatmaps", h.stem, heatmap_gnuplot(h, keys[h.x], keys[h.y]), 1200, 500))
      figures.emplace_back(h.claim, "heatmaps/" + h.stem + ".png");
  }
  write_file_atomic(dir / "report.md", sweep_report_markdown(spec, records, figures));
}

void print_sweep_summary(const std::filesystem::path& dir, const SweepSpec& spec,
                         const std::vector<std::string>& records) {
  const nlohmann::json j = sweep_json(spec, records);
  for (const auto& id : spec.claims) {
    const auto& c = j["counts"][id];
    fmt::print("{:<22} {:>6} proved {:>6} falsified {:>6} unknown\n", id, c["proved"].get<long long>(),
               c["falsified"].get<long long>(), c["unknown"].get<long long>());
  }
  fmt::print("sweep: {}\n", (dir / "sweep.csv").string());
}

}  // namespace relsafe::cli
