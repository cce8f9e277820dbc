#pragma once
/// @file summary_json.hpp
/// The JSON documents of the sim layer. A simulation's summary.json (docs/simulate.md): one run, a campaign's
/// totals, its NEES consistency and Theorem 6 violation rates, a variant, and the document's header; a replay's
/// replay.json (docs/replay.md): the report and the estimator used. `relsafe simulate` and `relsafe replay` write
/// them (adding their file names and figures); the Python module returns the same documents as dicts.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "relsafe/sim/consistency.hpp"
#include "relsafe/sim/replay.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"

namespace relsafe {

/// One run's entry of a variant's `runs` (run_index from 0).
nlohmann::json run_summary_json(const RunSummary& s, int run_index);
/// A variant's `totals`.
nlohmann::json campaign_totals_json(const CampaignSummary& t);
/// NEES over a campaign with its χ² band, and the Thm 6 violation rates (docs/trust.md).
nlohmann::json nees_json(const NeesConsistency& n);
nlohmann::json violation_json(const CampaignSummary& t);

/// The document without its variants (`variants` is an empty array): tool, version, scenario, parameter
/// set, overrides, seed, runs (of `first`, the first variant), collision distance and the run-seed rule.
nlohmann::json simulation_summary_json(const std::string& scenario_file, const std::vector<std::string>& overrides,
                                       const Scenario& first);
/// One entry of `variants`: name, filter, estimator, its β, moment inflation, γ, totals, and the `runs`
/// entries of the first `series` runs.
nlohmann::json variant_summary_json(const std::string& name, const Scenario& sc, const CampaignSummary& totals,
                                    int series, const std::vector<nlohmann::json>& runs);
/// replay.json's report: rows, duration, ground truth rows, RMSEs, NEES with its band, the error bound's
/// quantiles, rejected measurements, per pair and per family (non-finite numbers as null).
/// One view's results (replay.json: at the top level for the first view, and under "views").
nlohmann::json replay_report_json(const ReplayReport& rep, const ReplayOptions& ro);
/// replay.json's `options.robots`: {model: holonomic} or {model: unicycle, offset, offset_source} (the
/// caller's option when `offset_from_option`, else the log's `# unicycle:` line).
nlohmann::json replay_robots_json(const ReplayOptions& ro, bool offset_from_option);
/// replay.json's `estimator`: Q, V, P0, β, gate and bias of the replay.
nlohmann::json replay_estimator_json(const ReplayOptions& ro);

/// A variant's name: the scenario's variant, else its filter family (the output sub-directory of `simulate`).
std::string variant_name(const Scenario& sc);

}  // namespace relsafe
