#pragma once
// Files written by `relsafe simulate`: the per-run CSV, the per-run table, summary.json and the
// gnuplot figures. A variant's campaign streams its files as the runs finish (docs/simulate.md,
// "Memory"): the memory does not grow with the number of runs or with the steps of a run.
#include <Eigen/Geometry>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/sim/summary_json.hpp"

namespace relsafe::cli {

/// What the figures need of run 0 of a variant, gathered while its steps stream by.
struct RunFigureFacts {
  bool present = false;                       ///< run 0 has a time series
  int rows = 0;                               ///< rows of runs/run_000.csv
  Eigen::AlignedBox2d bounds;                 ///< of the robots' positions
  std::array<Vec2, 2> closest{};              ///< positions at the first closest approach
  double max_error1 = 0.0;                    ///< robot 1's largest ‖e‖
  int wrong_basin_steps = 0;                  ///< robot-steps in the wrong basin, both robots
  double gramian_lo = 0.0, gramian_hi = 0.0;  ///< smallest positive and largest λ_min of the Gramian (if recorded)
  bool swarm = false;                         ///< more than two robots: run 0 has the swarm files (runs/run_000_*.csv)
  int swarm_path_points = 0;                  ///< rows per robot of runs/run_000_paths.csv (the figure's)
  std::vector<long long> pair_min_bins;       ///< a swarm's pairs by minimum distance (pair_min_distance_hist.csv)
};

struct VariantResult {
  std::string dir_name;  ///< sub-directory of the output holding this variant's files
  Scenario scenario;
  CampaignResult campaign;
  int series = 0;                        ///< runs with a time series and a summary.json entry: the first `series`
  std::vector<nlohmann::json> run_json;  ///< summary.json entries of those runs
  RunFigureFacts run0;
};

/// Default of --series: the runs with a time series (runs/run_NNN.csv) and a summary.json entry.
inline constexpr int kDefaultSeries = 100;

struct VariantOutputOptions {
  int series = kDefaultSeries;      ///< first runs with per-run files and summary.json entries
  bool logs = false;                ///< also their UWB logs (<variant>/logs/run_NNN.uwb.csv)
  std::filesystem::path final_dir;  ///< where the output directory is renamed to (the logs' # params: line)
  /// For a run with a time series, with all its steps once it has finished (called by the worker
  /// thread, concurrently for different runs; `run0` is v.run0 for run 0, else null): a JSON block
  /// added to its summary.json entry under `extra_key`. Unset: the steps are not kept.
  std::function<nlohmann::json(int run, const std::vector<StepRecord>& steps, RunFigureFacts* run0)> extra;
  std::string extra_key;
};

/// Runs the campaign of `v.scenario` with `co` (its step_sink and on_run are set here) and streams
/// into `dir/<v.dir_name>`: runs/run_NNN.csv (and logs/run_NNN.uwb.csv with `logs`) for the first
/// `series` runs, written row by row while each run is simulated, and runs.csv with one row per run,
/// in run order. Fills v.campaign, v.series, v.run_json and v.run0.
void run_variant(const std::filesystem::path& dir, VariantResult& v, CampaignOptions co,
                 const VariantOutputOptions& opt);

/// Writes the figures; returns the PNG names produced (empty when gnuplot is unavailable).
std::vector<std::string> write_figures(const std::filesystem::path& dir, const std::vector<VariantResult>& variants);

/// gnuplot `every` clause that plots at most about 20 000 of `rows` points ("" when all fit).
std::string plot_stride(long long rows);

}  // namespace relsafe::cli
