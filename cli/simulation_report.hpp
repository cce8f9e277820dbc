#pragma once
// Files written by `relsafe simulate`: the per-run CSV, summary.json and the gnuplot figures.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"

namespace relsafe::cli {

struct VariantResult {
  std::string dir_name;  ///< sub-directory of the output holding this variant's files
  Scenario scenario;
  CampaignResult campaign;
};

/// CSV header and rows of one run (units: m, rad, m/s; frames in docs/simulate.md).
std::string run_csv(const Scenario& sc, const RunResult& run);
nlohmann::json run_summary_json(const RunSummary& s, int run_index);
nlohmann::json campaign_totals_json(const CampaignSummary& t);
/// NEES over a campaign with its χ² band, and the Thm 6 violation rates (docs/trust.md).
nlohmann::json nees_json(const NeesConsistency& n);
nlohmann::json violation_json(const CampaignSummary& t);

/// Writes every variant's runs and min-distance table under `dir`; with `logs`, also each run's
/// robot-1 UWB log (docs/replay.md) under `<variant>/logs/`, replayable with `relsafe replay`.
/// `final_dir` is where `dir` will be renamed to (the logs name their parameter set relative to it).
void write_variant_files(const std::filesystem::path& dir, const VariantResult& v, bool logs = false,
                         const std::filesystem::path& final_dir = {});


/// Writes the figures; returns the PNG names produced (empty when gnuplot is unavailable).
std::vector<std::string> write_figures(const std::filesystem::path& dir, const std::vector<VariantResult>& variants);

}  // namespace relsafe::cli
