// The sweep's heat-map data and its report in words (docs/sweep.md, "Outputs").
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <map>

#include "relsafe/certify/sweep.hpp"

namespace relsafe::certify {
namespace {

int verdict_code(const std::string& v) { return v == "proved" ? 0 : v == "unknown" ? 1 : 2; }

struct Cell {
  std::vector<double> values;
  std::string verdict;
  std::optional<double> margin;
};

std::vector<Cell> cells_of(const std::string& claim, const std::vector<std::string>& records) {
  std::vector<Cell> out;
  for (const auto& r : records) {
    const nlohmann::json rec = nlohmann::json::parse(r);
    const auto& c = rec.at("claims").at(claim);
    Cell cell{rec.at("values").get<std::vector<double>>(), c.at("verdict").get<std::string>(), std::nullopt};
    if (!c.at("margin").is_null()) cell.margin = c.at("margin").get<double>();
    out.push_back(std::move(cell));
  }
  return out;
}

/// "for every cell with a <= x and b >= y" when the cells with `verdict` fill the box their values span
/// (a condition is dropped where the box spans the whole swept range), else the span and the exceptions.
std::string region_words(const std::vector<std::string>& keys, const std::vector<Cell>& cells,
                         const std::string& verdict) {
  const std::size_t d = keys.size();
  std::vector<double> lo(d, std::numeric_limits<double>::infinity()), hi(d, -lo[0]), all_lo = lo, all_hi = hi;
  long long n = 0;
  for (const Cell& c : cells)
    for (std::size_t k = 0; k < d; ++k) {
      all_lo[k] = std::min(all_lo[k], c.values[k]);
      all_hi[k] = std::max(all_hi[k], c.values[k]);
      if (c.verdict == verdict) {
        lo[k] = std::min(lo[k], c.values[k]);
        hi[k] = std::max(hi[k], c.values[k]);
      }
    }
  for (const Cell& c : cells) n += c.verdict == verdict;
  long long others_inside = 0;
  for (const Cell& c : cells) {
    if (c.verdict == verdict) continue;
    bool inside = true;
    for (std::size_t k = 0; k < d; ++k) inside = inside && c.values[k] >= lo[k] && c.values[k] <= hi[k];
    others_inside += inside;
  }
  std::vector<std::string> conditions;
  for (std::size_t k = 0; k < d; ++k) {
    const bool from_start = lo[k] == all_lo[k], to_end = hi[k] == all_hi[k];
    if (from_start && to_end) continue;
    if (lo[k] == hi[k]) conditions.push_back(fmt::format("{} = {}", keys[k], lo[k]));
    else if (from_start) conditions.push_back(fmt::format("{} <= {}", keys[k], hi[k]));
    else if (to_end) conditions.push_back(fmt::format("{} >= {}", keys[k], lo[k]));
    else conditions.push_back(fmt::format("{} <= {} <= {}", lo[k], keys[k], hi[k]));
  }
  const std::string where =
      conditions.empty() ? "over the whole swept range" : fmt::format("{}", fmt::join(conditions, " and "));
  if (others_inside == 0)
    return conditions.empty() ? fmt::format("in every cell ({})", n)
                              : fmt::format("for every cell with {} ({} cells), and no other", where, n);
  return fmt::format("in {} cells, spanning {}, where {} other cells are not {} (not one box: see the heat maps)", n,
                     where, others_inside, verdict);
}

}  // namespace

std::vector<SweepHeatmap> sweep_heatmaps(const SweepSpec& spec, const std::vector<std::string>& records) {
  const std::vector<std::string> keys = sweep_keys(spec);
  std::vector<SweepHeatmap> out;
  for (const auto& claim : spec.claims) {
    const std::vector<Cell> cells = cells_of(claim, records);
    for (std::size_t x = 0; x < keys.size(); ++x)
      for (std::size_t y = x + 1; y < keys.size(); ++y) {
        std::map<std::pair<double, double>, std::pair<int, std::optional<double>>>
            grid;  // worst verdict, smallest margin
        for (const Cell& c : cells) {
          auto [it, fresh] = grid.try_emplace({c.values[x], c.values[y]}, verdict_code(c.verdict), c.margin);
          if (fresh) continue;
          it->second.first = std::max(it->second.first, verdict_code(c.verdict));
          if (c.margin) it->second.second = it->second.second ? std::min(*it->second.second, *c.margin) : *c.margin;
        }
        std::string csv = fmt::format("{},{},verdict,margin\n", keys[x], keys[y]);
        for (const auto& [xy, vm] : grid)
          csv += fmt::format("{},{},{},{}\n", xy.first, xy.second, vm.first,
                             vm.second ? fmt::format("{}", *vm.second + 0.0) : "");
        out.push_back({claim, x, y, fmt::format("{}__{}__{}", claim, keys[x], keys[y]), std::move(csv)});
      }
  }
  return out;
}

std::string sweep_report_markdown(const SweepSpec& spec, const std::vector<std::string>& records,
                                  const std::vector<std::pair<std::string, std::string>>& figures) {
  const std::vector<std::string> keys = sweep_keys(spec);
  std::string md = fmt::format("# Sweep: {}\n\n", spec.name.empty() ? spec.spec_file : spec.name);
  md += fmt::format(
      "Base `{}`; {} cells over {} ({}); spec hash `{}`. Per cell: claims {} with at most {} prover boxes per pass "
      "and {} witness-search evaluations per claim{}{}.\n\n",
      spec.base, records.size(), fmt::join(keys, ", "),
      spec.sample ? fmt::format("a Halton sample of {} points, seed {}", spec.sample->count, spec.sample->seed)
                  : "a grid",
      spec.hash, spec.claims.empty() ? "none" : fmt::format("{}", fmt::join(spec.claims, ", ")), spec.max_boxes,
      spec.search_budget, spec.feasibility ? "; the QP infeasibility radii" : "",
      spec.monte_carlo ? fmt::format("; a Monte Carlo campaign of {} runs", spec.monte_carlo->runs) : "");
  md +=
      "proved: a sound proof over the whole domain; falsified: a witness checked exactly; unknown: the cell's box budget ran "
      "out first (a larger `max_boxes` may decide it).\n\n";
  for (const auto& claim : spec.claims) {
    const std::vector<Cell> cells = cells_of(claim, records);
    std::map<std::string, long long> count;
    std::optional<double> smallest;
    std::size_t at = 0;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      ++count[cells[i].verdict];
      if (cells[i].verdict == "proved" && cells[i].margin && (!smallest || *cells[i].margin < *smallest)) {
        smallest = cells[i].margin;
        at = i;
      }
    }
    md += fmt::format("## {}\n\n{} proved, {} falsified, {} unknown.\n\n", claim, count["proved"], count["falsified"],
                      count["unknown"]);
    for (const char* v : {"proved", "falsified", "unknown"})
      if (count[v] > 0) md += fmt::format("- {} is **{}** {}.\n", claim, v, region_words(keys, cells, v));
    if (smallest) {
      std::vector<std::string> where;
      for (std::size_t k = 0; k < keys.size(); ++k)
        where.push_back(fmt::format("{} = {}", keys[k], cells[at].values[k]));
      md += fmt::format("- The smallest certified margin is {:.3g}, at cell {} ({}).\n", *smallest, at,
                        fmt::join(where, ", "));
    }
    md += "\n";
    for (const auto& [c, png] : figures)
      if (c == claim) md += fmt::format("![{}]({})\n\n", claim, png);
  }
  if (spec.feasibility)
    md +=
        "The QP infeasibility radii per family and cell are the `qp.*` columns of `sweep.csv` (sampled, not proved).\n";
  if (spec.monte_carlo)
    md += fmt::format("The collision rate per cell and its {:g} % interval are the `mc.*` columns of `sweep.csv`.\n",
                      100.0 * spec.monte_carlo->confidence);
  return md;
}

}  // namespace relsafe::certify
