#pragma once
// Files written by `relsafe observability` (grid CSV, flags.json, heat maps, layout comparison) and by
// `relsafe simulate --gramian-window` (per-step Gramian CSV, coloured trajectory figure, poor windows).
// Holds no math: everything is computed by relsafe::verify; this formats and plots it.
#include <filesystem>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "relsafe/sim/params.hpp"
#include "relsafe/verify/observability.hpp"
#include "relsafe/verify/observability_gramian.hpp"
#include "relsafe/verify/sensor_geometry.hpp"
#include "simulation_report.hpp"

namespace relsafe::cli {

/// Degrees per radian (the CSV and JSON outputs give ψ in degrees).
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

/// A finite double, or null in JSON (for +∞ condition numbers and bounds).
nlohmann::json json_number(double v);
nlohmann::json layout_json(const TagLayout& layout);
nlohmann::json witness_json(const verify::GeometryWitness& w);

/// grid.csv: one row per grid cell, x fastest, then y, then ψ.
std::string observability_grid_csv(const verify::ObservabilityMap& map);
/// worst.csv: one row per (x, y), worst case over the sampled headings.
std::string observability_worst_csv(const verify::ObservabilityMap& map, const verify::WorstOverHeading& w);
/// flags.json content: every flagged cell with its kinds, triples and pairs (exact predicates).
nlohmann::json observability_flags_json(const verify::ObservabilityMap& map);

/// Colour range of the λ_min heat maps: [lo, hi] with hi the largest λ_min over the maps and lo
/// max(smallest positive λ_min, hi · 1e-9); cells below lo (λ_min = 0 included) are drawn at lo.
struct ColourRange {
  double lo = 1e-9, hi = 1.0;
};
ColourRange lambda_colour_range(const std::vector<const verify::ObservabilityMap*>& maps);

/// File stem of a heading slice's map, e.g. map_psi045, map_psim090, map_psi022p5.
std::string slice_figure_name(double psi_deg);

/// Heat maps of `map` (grid.csv and worst.csv already written in `dir`): one per heading slice and
/// the worst case over heading. Returns the PNG names produced.
std::vector<std::string> write_observability_figures(const std::filesystem::path& dir, const std::string& title,
                                                     const verify::ObservabilityMap& map, double two_R,
                                                     const ColourRange& range);

/// Layout comparison files under `dir` (layouts.csv, worst_<k>.csv) and the side-by-side figure;
/// returns the PNG names produced.
std::vector<std::string> write_layout_comparison(const std::filesystem::path& dir, const std::string& title,
                                                 const std::vector<verify::LayoutScore>& scores,
                                                 const std::vector<verify::ObservabilityMap>& maps, double two_R);
/// The comparison table as text (terminal, Markdown-compatible).
std::string layout_comparison_table(const std::vector<verify::LayoutScore>& scores);

// ---- simulate: the Gramian along each run --------------------------------------------------------

struct GramianReportOptions {
  int window = 0;              ///< steps; 0 = off
  double poor_threshold = -1;  ///< < 0: 1/γ_i² per robot (verify::default_poor_threshold)
};

/// Per robot i (0, 1): the Gramian of robot i's estimator along a run's steps, with the applied inputs.
std::array<std::vector<verify::GramianSample>, 2> run_gramians(const Scenario& sc, std::span<const StepRecord> steps,
                                                               const GramianReportOptions& opt);
double gramian_threshold(const Scenario& sc, int robot, const GramianReportOptions& opt);

/// Writes <dir_name>/runs/run_NNN_gramian.csv of run k from its steps; returns the JSON block for its
/// summary.json entry (window, threshold, poor windows of each robot). For run 0 (`run0` not null) it
/// also records the colour range of the figure.
nlohmann::json write_run_gramian(const std::filesystem::path& dir, const std::string& dir_name, const Scenario& sc,
                                 int k, std::span<const StepRecord> steps, const GramianReportOptions& opt,
                                 RunFigureFacts* run0);
/// Trajectories of run 0 coloured by log10 λ_min of each robot's window Gramian; returns the PNGs.
std::vector<std::string> write_gramian_figures(const std::filesystem::path& dir,
                                               const std::vector<VariantResult>& variants,
                                               const GramianReportOptions& opt);

}  // namespace relsafe::cli
