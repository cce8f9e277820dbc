#pragma once
// `relsafe simulate`: loads a scenario, runs each variant's Monte Carlo campaign and writes the
// per-run CSV time series, summary.json and the figures into one output directory.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace relsafe::cli {

struct SimulateOptions {
  std::string scenario;
  std::string filter;                  ///< --filter FAMILY
  std::string variant;                 ///< --variant NAME
  std::optional<int> runs;             ///< --runs N
  std::optional<std::uint64_t> seed;   ///< --seed S
  std::string out = "out/simulate";    ///< --out DIR
  int threads = 0;                     ///< --threads N (0: all cores)
  std::vector<std::string> overrides;  ///< --set key=value
  bool plots = true;                   ///< --no-plots turns figures off
  bool logs = false;                   ///< --log: also write each run's UWB log (docs/replay.md)
  int series = 100;                    ///< --series N|all: runs with a time series and a summary.json entry
  int gramian_window = 0;      ///< --gramian-window N: observability Gramian over N steps (docs/observability.md)
  double gramian_poor = -1.0;  ///< --gramian-poor X: poor-window threshold on λ_min(W) (< 0: 1/γ² per robot)
  bool quiet = false;
};

/// Runs the command; returns the process exit code. Throws InputError for bad input.
int run_simulate(const SimulateOptions& opt);

}  // namespace relsafe::cli
