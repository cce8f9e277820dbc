#pragma once
// The files of a finished sweep: sweep.csv, sweep.json, report.md and the heat maps (docs/sweep.md).
#include <filesystem>
#include <string>
#include <vector>

#include "relsafe/certify/sweep.hpp"

namespace relsafe::cli {

/// Writes the outputs of a complete sweep (records[i] is cell i's) into `dir`, each file atomically.
void write_sweep_outputs(const std::filesystem::path& dir, const certify::SweepSpec& spec,
                         const std::vector<std::string>& records, bool plots);
/// The counts per claim and verdict, and where the outputs are.
void print_sweep_summary(const std::filesystem::path& dir, const certify::SweepSpec& spec,
                         const std::vector<std::string>& records);

}  // namespace relsafe::cli
